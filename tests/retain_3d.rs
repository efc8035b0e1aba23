//! bl-retain on 3D layered meshes (formats/SPEC.md §3b, "bl-retain output"): bl-target's output
//! over the bundled box, U-shape and spot, an icosphere, and a wing with a sharp trailing edge (a
//! ridge strip whose ends meet the tip caps), with 5 layers and a first height 1e-3 × the
//! diagonal. bl-target's output stands in for an iterated mesh (the same layout without air).
//! Checked here independently of the stage: the layer cells kept with their corners' positions
//! and volumes, positivity by exact orient3d (hexahedra by their Bézier certificate), the front
//! and the wall closed and oriented, each front face the top of exactly one layer cell.

mod support;
mod surfaces_3d;

use blmesh::formats::{names, orient, CellType, Mesh, Region};
use blmesh::geometry::test_shapes::icosphere;
use blmesh::initial::{build_initial_mesh, InitialOptions};
use blmesh::layered::cell_topology::{faces, PYRAMID_SPLIT_TETS, WEDGE_SPLIT_TETS};
use blmesh::normals::{compute_front, NormalsOptions};
use blmesh::quality::hexahedron_jacobian::hexahedron_is_inverted;
use blmesh::retain::retain;
use blmesh::target::{compute_targets, TargetOptions};
use robust::{orient3d, Coord3D};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::f64::consts::PI;
use support::run;
use surfaces_3d::{diagonal, P3};

const LAYERS: usize = 5;

/// det(b − a, c − a, d − a) by Shewchuk's exact predicate (robust's sign is the opposite).
fn orient(a: P3, b: P3, c: P3, d: P3) -> f64 {
    let k = |p: P3| Coord3D { x: p[0], y: p[1], z: p[2] };
    -orient3d(k(a), k(b), k(c), k(d))
}

fn six_volume(a: P3, b: P3, c: P3, d: P3) -> f64 {
    let (u, v, w) = (surfaces_3d::sub(b, a), surfaces_3d::sub(c, a), surfaces_3d::sub(d, a));
    surfaces_3d::dot(u, surfaces_3d::cross(v, w))
}

/// A layer cell's volume: a wedge by its first split's 3 tets, a tet itself, a pyramid by its
/// split along the diagonal 0–2, a hexahedron by the
/// 6 tets around its diagonal 0–6 (the same rule before and after the retain).
fn volume(kind: CellType, p: &[P3]) -> f64 {
    let tets: &[[usize; 4]] = match kind {
        CellType::Wedge => &WEDGE_SPLIT_TETS[..3],
        CellType::Tetra => &[[0, 1, 2, 3]],
        CellType::Pyramid => &PYRAMID_SPLIT_TETS[..2],
        CellType::Hexahedron => &[[0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6], [0, 5, 1, 6]],
        other => panic!("no layer cell: {other:?}"),
    };
    tets.iter().map(|t| six_volume(p[t[0]], p[t[1]], p[t[2]], p[t[3]])).sum::<f64>() / 6.0
}

fn positive(kind: CellType, p: &[P3]) -> bool {
    match kind {
        CellType::Wedge => WEDGE_SPLIT_TETS.iter().all(|t| orient(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) > 0.0),
        CellType::Tetra => orient(p[0], p[1], p[2], p[3]) > 0.0,
        CellType::Pyramid => PYRAMID_SPLIT_TETS.iter().all(|t| orient(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) > 0.0),
        CellType::Hexahedron => !hexahedron_is_inverted(&std::array::from_fn(|k| p[k])),
        _ => false,
    }
}

/// bl-normals, bl-initial (`LAYERS` layers, first height 1e-3 × diagonal, growth 1.15) and
/// bl-target through the library.
fn target_mesh(name: &str, points: Vec<P3>, triangles: &[[usize; 3]]) -> Mesh {
    let mut walls = Mesh::new(3);
    let first_height = 1e-3 * diagonal(&points);
    walls.points = points;
    for t in triangles {
        walls.push_cell(CellType::Triangle, t);
    }
    orient::orient_walls(&mut walls).unwrap();
    let (normals, _) = compute_front(&walls, &NormalsOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut options = InitialOptions::new(first_height, 1.15);
    options.layers = Some(LAYERS);
    let (initial, _) = build_initial_mesh(&normals, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    compute_targets(&initial, &TargetOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn cells_of(mesh: &Mesh, region: Region) -> Vec<usize> {
    let r = mesh.cell_int(names::REGION).unwrap();
    (0..mesh.cell_count()).filter(|&i| r[i] == region.code()).collect()
}

/// Every directed edge of the faces is used once, and its reverse once.
fn assert_closed(what: &str, faces: &[Vec<usize>]) {
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    for f in faces {
        for k in 0..f.len() {
            *directed.entry((f[k], f[(k + 1) % f.len()])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!((n, directed.get(&(b, a)).copied()), (1, Some(1)), "{what}: edge {a}–{b}");
    }
}

fn same_cycle(a: &[usize], b: &[usize]) -> bool {
    a.len() == b.len() && (0..a.len()).any(|k| (0..a.len()).all(|i| a[(i + k) % a.len()] == b[i]))
}

/// The retain's properties on one case; returns (front triangles, front quads).
fn check_retain(name: &str, before: &Mesh, input_triangles: usize) -> (usize, usize) {
    let after = retain(before).unwrap_or_else(|e| panic!("{name}: {e}"));
    after.validate().unwrap();
    let level_before = before.point_int(names::LEVEL).unwrap();
    let level = after.point_int(names::LEVEL).unwrap();
    let (layer, source) = (after.cell_int(names::LAYER).unwrap(), after.cell_int(names::SOURCE).unwrap());
    let (layer_b, source_b) = (before.cell_int(names::LAYER).unwrap(), before.cell_int(names::SOURCE).unwrap());
    let region_b = before.cell_int(names::REGION).unwrap();
    let n = LAYERS as i32;

    // Nothing but layers 0..N−1, wall facets, front and far field is left; no point unused.
    let regions: BTreeSet<i32> = after.cell_int(names::REGION).unwrap().iter().copied().collect();
    assert_eq!(regions, [1, 5, 6, 7].into_iter().collect(), "{name}");
    let mut used = vec![false; after.point_count()];
    after.connectivity.iter().for_each(|&v| used[v] = true);
    assert!(used.iter().all(|&u| u), "{name}: an unused point");

    // Every layer cell of layers 0..N−1 kept, with the same corner positions, positive, and the
    // total layer volume unchanged.
    let key = |mesh: &Mesh, i: usize| -> (i32, i32, CellType, Vec<[u64; 3]>) {
        let (l, s) = (mesh.cell_int(names::LAYER).unwrap()[i], mesh.cell_int(names::SOURCE).unwrap()[i]);
        (s, l, mesh.cell_types[i], mesh.cell(i).iter().map(|&v| mesh.points[v].map(f64::to_bits)).collect())
    };
    let layer_cells_before: Vec<usize> = cells_of(before, Region::WallLayer);
    let layer_cells: Vec<usize> = cells_of(&after, Region::WallLayer);
    assert!(layer_cells_before.iter().all(|&i| layer_b[i] < n) && cells_of(before, Region::Retention).iter().all(|&i| layer_b[i] == n));
    let mut expected: Vec<_> = layer_cells_before.iter().map(|&i| key(before, i)).collect();
    let mut got: Vec<_> = layer_cells.iter().map(|&i| key(&after, i)).collect();
    expected.sort();
    got.sort();
    assert!(expected == got, "{name}: the layer cells changed");
    let mut columns: BTreeMap<i32, BTreeSet<i32>> = BTreeMap::new();
    for &i in &layer_cells {
        columns.entry(source[i]).or_default().insert(layer[i]);
    }
    assert!(columns.values().all(|l| *l == (0..n).collect()), "{name}: a column lost a layer");
    let corners = |mesh: &Mesh, i: usize| mesh.cell(i).iter().map(|&v| mesh.points[v]).collect::<Vec<_>>();
    let mut inverted = 0;
    let (mut v_before, mut v_after) = (0.0, 0.0);
    for &i in &layer_cells {
        inverted += usize::from(!positive(after.cell_types[i], &corners(&after, i)));
        v_after += volume(after.cell_types[i], &corners(&after, i));
    }
    for &i in &layer_cells_before {
        v_before += volume(before.cell_types[i], &corners(before, i));
    }
    assert_eq!(inverted, 0, "{name}");
    assert!((v_before - v_after).abs() <= 1e-12 * v_before, "{name}: layer volume {v_before} → {v_after}");

    // The wall: one point per wall vertex, the input's facets, closed and oriented.
    let walls = cells_of(&after, Region::Wall);
    assert_eq!(walls.len(), input_triangles, "{name}: the real facets");
    let wall_faces: Vec<Vec<usize>> = walls.iter().map(|&i| after.cell(i).to_vec()).collect();
    assert!(wall_faces.iter().all(|f| f.len() == 3));
    assert_closed(&format!("{name}: wall"), &wall_faces);
    let wall_points: BTreeSet<usize> = wall_faces.iter().flatten().copied().collect();
    let positions: BTreeSet<[u64; 3]> = wall_points.iter().map(|&v| after.points[v].map(f64::to_bits)).collect();
    assert_eq!(positions.len(), wall_points.len(), "{name}: coincident wall copies left");
    let level0_before = level_before.iter().filter(|&&l| l == 0).count();
    assert!(level.iter().filter(|&&l| l == 0).count() == wall_points.len() && wall_points.len() <= level0_before);
    // No layer cell's level-0 corner is off the merged wall.
    for &i in &layer_cells {
        assert!(after.cell(i).iter().all(|&v| level[v] != 0 || wall_points.contains(&v)), "{name}: cell {i}");
    }

    // The front: at level N, closed and oriented, each face the outward top face of one layer
    // cell, its normal away from that cell.
    let front = cells_of(&after, Region::Front);
    let front_faces: Vec<Vec<usize>> = front.iter().map(|&i| after.cell(i).to_vec()).collect();
    assert!(front_faces.iter().flatten().all(|&v| level[v] == n), "{name}: front off level N");
    assert_closed(&format!("{name}: front"), &front_faces);
    let mut owners: HashMap<Vec<usize>, Vec<(usize, Vec<usize>)>> = HashMap::new();
    for &i in &layer_cells {
        let c = after.cell(i);
        for f in faces(after.cell_types[i]) {
            let face: Vec<usize> = f.iter().map(|&k| c[k]).collect();
            let mut sorted = face.clone();
            sorted.sort();
            owners.entry(sorted).or_default().push((i, face));
        }
    }
    for (&f, face) in front.iter().zip(&front_faces) {
        let mut sorted = face.clone();
        sorted.sort();
        let cells = &owners[&sorted];
        assert_eq!(cells.len(), 1, "{name}: front face {f} is a face of {} layer cells", cells.len());
        let (cell, outward) = &cells[0];
        assert!(same_cycle(face, outward), "{name}: front face {f} is not oriented outward");
        assert_eq!(layer[*cell], n - 1, "{name}");
        assert_eq!(source[f], source[*cell], "{name}: front face {f}'s source");
        let p = |v: usize| after.points[v];
        for &v in after.cell(*cell).iter().filter(|v| !face.contains(v)) {
            // Both diagonal triangles of a quad: the layer cell lies below each.
            let diagonals: &[[usize; 3]] = if face.len() == 4 { &[[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]] } else { &[[0, 1, 2]] };
            for t in diagonals {
                assert!(orient(p(face[t[0]]), p(face[t[1]]), p(face[t[2]]), p(v)) < 0.0, "{name}: front face {f} faces the layers");
            }
        }
    }

    // The far field travels unchanged.
    let far = |mesh: &Mesh| cells_of(mesh, Region::FarField).iter().map(|&i| corners(mesh, i)).collect::<Vec<_>>();
    assert!(far(before) == far(&after), "{name}: far field changed");
    assert_eq!(cells_of(before, Region::FarField).len(), region_b.iter().filter(|&&r| r == 7).count());
    let _ = source_b;

    let quads = front.iter().filter(|&&i| after.cell_types[i] == CellType::Quad).count();
    (front.len() - quads, quads)
}

#[test]
fn bundled_surfaces_keep_their_layers_and_close_their_fronts() {
    for name in surfaces_3d::CASES {
        let s = surfaces_3d::surface(name);
        let before = target_mesh(name, s.points.clone(), &s.triangles);
        let hexahedra_on_top = before.cell_types.iter().zip(before.cell_int(names::LAYER).unwrap()).filter(|&(&k, &l)| k == CellType::Hexahedron && l == LAYERS as i32 - 1).count();
        let (triangles, quads) = check_retain(name, &before, s.triangles.len());
        assert_eq!(quads, hexahedra_on_top, "{name}: one front quad per strip hexahedron");
        assert!(triangles >= s.triangles.len(), "{name}");
        if name == "box.gltf" {
            // 12 ridges and 8 corners: the strips' quads on top, fans and facets as triangles.
            assert!(quads >= 12, "box: {quads} front quads");
        }
    }
}

#[test]
fn a_sphere_and_a_sharp_trailing_edge() {
    let (p, t) = icosphere([0.0; 3], 1.0, 2);
    let before = target_mesh("sphere", p, &t);
    assert_eq!(check_retain("sphere", &before, t.len()), (t.len(), 0), "a smooth sphere: one front triangle per facet");

    // NACA 0012 prism (closed trailing edge, about 16° included): a convex ridge along the span,
    // its strip ending at the corners with the end caps.
    let n = 16;
    let thickness = |x: f64| 5.0 * 0.12 * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) - 0.1036 * x.powi(4));
    let x = |i: usize| 0.5 * (1.0 - (PI * i as f64 / n as f64).cos());
    let mut profile = vec![[0.0, 0.0]];
    profile.extend((1..n).map(|i| [x(i), -thickness(x(i))]));
    profile.push([1.0, 0.0]);
    profile.extend((1..n).rev().map(|i| [x(i), thickness(x(i))]));
    let m = profile.len();
    let mut points: Vec<P3> = profile.iter().map(|p| [p[0], p[1], 0.0]).collect();
    points.extend(profile.iter().map(|p| [p[0], p[1], 0.5]));
    points.extend([[0.4, 0.0, 0.0], [0.4, 0.0, 0.5]]);
    let mut triangles = Vec::new();
    for i in 0..m {
        let j = (i + 1) % m;
        triangles.extend([[i, j, m + j], [i, m + j, m + i], [2 * m, j, i], [2 * m + 1, m + i, m + j]]);
    }
    let before = target_mesh("wing", points, &triangles);
    let (_, quads) = check_retain("wing", &before, triangles.len());
    let corner_tets = (0..before.cell_count()).filter(|&i| before.cell_types[i] == CellType::Tetra).count();
    assert!(corner_tets > 0, "the caps' corners with the trailing edge are fans (first-layer tets)");
    assert!(quads > 0, "the trailing edge is a strip of hexahedra");
}

/// Fading ridges (tests/fronts_3d.rs): the pyramids and tets cut at each fade-out's end column
/// are kept in every layer, and each such column's facets and fade-out triangles are topped by
/// their tets' level-N triangles.
#[test]
fn fading_ridges_keep_their_cut_cells() {
    for (name, (p, t)) in [("creased sphere", surfaces_3d::creased_sphere()), ("sharpened ellipsoid", surfaces_3d::sharpened_ellipsoid())] {
        let before = target_mesh(name, p, &t);
        let layer = before.cell_int(names::LAYER).unwrap();
        let pyramids = (0..before.cell_count()).filter(|&i| before.cell_types[i] == CellType::Pyramid && layer[i] < LAYERS as i32).count();
        assert!(pyramids > 0, "{name}");
        let (triangles, quads) = check_retain(name, &before, t.len());
        assert!(triangles >= t.len() && quads > 0, "{name}: {triangles} front triangles, {quads} quads");
        let after = retain(&before).unwrap();
        let kept = after.cell_types.iter().filter(|&&k| k == CellType::Pyramid).count();
        assert_eq!(kept, pyramids, "{name}: the pyramids of layers 0..N−1");
    }
}

#[test]
fn the_binary_retains_a_3d_file_and_refuses_column_splitting() {
    let dir = std::env::temp_dir().join(format!("blmesh-retain3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = surfaces_3d::surface("box.gltf");
    let before = target_mesh("box", s.points.clone(), &s.triangles);
    let input = dir.join("target.vtu");
    std::fs::write(&input, blmesh::formats::write(&before, blmesh::formats::Format::Vtu).unwrap()).unwrap();
    let output = dir.join("retained.vtu");
    let (i, o) = (input.to_str().unwrap(), output.to_str().unwrap());
    let out = run(env!("CARGO_BIN_EXE_bl-retain"), &[i, "-q", "-o", o]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read = blmesh::formats::read(&std::fs::read(&output).unwrap(), blmesh::formats::Format::Vtu).unwrap();
    assert_eq!(read, retain(&before).unwrap());

    let refused = dir.join("refused.vtu");
    let out = run(env!("CARGO_BIN_EXE_bl-retain"), &[i, "--split-ratio", "2", "-o", refused.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.lines().count() == 1 && err.contains("2D only"), "{err}");
    assert!(!refused.exists());
    std::fs::remove_dir_all(&dir).ok();
}
