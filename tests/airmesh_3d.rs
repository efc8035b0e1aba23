//! The 3D air mesh (bl-airmesh on a 3D layer mesh, TetGen run as a separate program) on the
//! bundled box and U-shape at coarse settings (first height 1e-3 × the bounding-box diagonal, 5
//! layers) and on a body inside a spherical cavity of another body (two air regions, one inside
//! the other): every air tet strictly positive (exact orient3d), every front and far-field
//! triangle a face of exactly one air tet, on its fluid side, every other air face shared by two
//! air tets the opposite way round, the air's volume that of the space between the far field and
//! the fronts (divergence theorem on the closed surfaces) to 1e-9, no air tet inside a body (the
//! fronts' winding number at its centroid), TetGen's added points marked as air points; and the
//! command's output read by pyvista (tests/check.py) and its errors (TetGen missing: exit 1, one
//! line; a 3D file without a front: exit 2).

mod support;
mod surfaces_3d;

use blmesh::air::{build_air, AirOptions, AirReport};
use blmesh::formats::{self, names, orient, CellType, Format, Mesh, Region};
use blmesh::geometry::vec3::{cross, dot, norm, orient as orient3d, sub};
use blmesh::initial::{build_initial_mesh, InitialOptions};
use blmesh::layered::cell_topology::TET_FACES;
use blmesh::normals::{compute_front, NormalsOptions};
use blmesh::target::{compute_targets, TargetOptions};
use std::collections::HashMap;
use surfaces_3d::{diagonal, icosphere, union, P3};

/// The walls as a boundary mesh, oriented by the shared readers' rule (SPEC.md §2).
fn wall_mesh(points: Vec<P3>, triangles: &[[usize; 3]]) -> Mesh {
    let mut mesh = Mesh::new(3);
    mesh.points = points;
    for t in triangles {
        mesh.push_cell(CellType::Triangle, t);
    }
    orient::orient_walls(&mut mesh).unwrap();
    mesh
}

/// bl-normals, bl-initial (first height `1e-3 × diagonal`, growth 1.15, 5 layers), bl-target.
fn layers(walls: &Mesh) -> Mesh {
    let (normals, _) = compute_front(walls, &NormalsOptions::default()).unwrap();
    let mut options = InitialOptions::new(1e-3 * diagonal(&walls.points), 1.15);
    options.layers = Some(5);
    let (initial, _) = build_initial_mesh(&normals, &options).unwrap();
    compute_targets(&initial, &TargetOptions::default()).unwrap()
}

fn triangles_of(mesh: &Mesh, region: Region) -> Vec<[usize; 3]> {
    let regions = mesh.regions().unwrap();
    (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(region))
        .map(|i| {
            assert_eq!(mesh.cell_types[i], CellType::Triangle);
            let c = mesh.cell(i);
            [c[0], c[1], c[2]]
        })
        .collect()
}

fn oriented(f: [usize; 3]) -> [usize; 3] {
    let r = (0..3).min_by_key(|&k| f[k]).unwrap();
    [f[r], f[(r + 1) % 3], f[(r + 2) % 3]]
}

/// The solid angle of triangle (a, b, c) seen from p over 4π (Van Oosterom and Strackee): the
/// contribution to the winding number of a closed surface whose normals point outwards.
fn winding(p: P3, [a, b, c]: [P3; 3]) -> f64 {
    let (a, b, c) = (sub(a, p), sub(b, p), sub(c, p));
    let (la, lb, lc) = (norm(a), norm(b), norm(c));
    let numerator = dot(a, cross(b, c));
    let denominator = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    2.0 * numerator.atan2(denominator) / (4.0 * std::f64::consts::PI)
}

/// Every property of the module doc on `mesh` (the output of `build_air` on `input`); returns
/// the number of air tets and of added points. `winding_stride` checks every k-th tet's centroid.
fn assert_air(name: &str, input: &Mesh, mesh: &Mesh, winding_stride: usize) -> (usize, usize) {
    mesh.validate().unwrap();
    let regions = mesh.regions().unwrap();
    let air: Vec<[usize; 4]> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air))
        .map(|i| {
            assert_eq!(mesh.cell_types[i], CellType::Tetra, "{name}: air cell {i}");
            let c = mesh.cell(i);
            [c[0], c[1], c[2], c[3]]
        })
        .collect();
    let p = &mesh.points;
    // the input's cells and points come first, unchanged
    assert_eq!(mesh.points[..input.point_count()], input.points[..], "{name}");
    assert_eq!(mesh.cell_count(), input.cell_count() + air.len(), "{name}");
    for i in 0..input.cell_count() {
        assert_eq!(mesh.cell(i), input.cell(i), "{name}: cell {i}");
    }
    let (layer, source, marker) = (mesh.cell_int(names::LAYER).unwrap(), mesh.cell_int(names::SOURCE).unwrap(), mesh.cell_int(names::MARKER).unwrap());
    for i in input.cell_count()..mesh.cell_count() {
        assert_eq!((layer[i], source[i], marker[i]), (-1, -1, 0), "{name}: air cell {i}'s tags");
    }
    // every air tet strictly positive, exactly
    for t in &air {
        assert!(orient3d(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) > 0.0, "{name}: air tet {t:?} not positive");
    }
    // faces: each outward face once; boundary triangles are faces of one air tet on their fluid
    // side (its outward face the triangle reversed); every other face is shared the opposite way
    let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
    for t in &air {
        for f in TET_FACES {
            *faces.entry(oriented(f.map(|k| t[k]))).or_default() += 1;
        }
    }
    let front = triangles_of(mesh, Region::Front);
    let far = triangles_of(mesh, Region::FarField);
    let mut boundary: HashMap<[usize; 3], ()> = HashMap::new();
    for &f in front.iter().chain(&far) {
        assert_eq!(faces.get(&oriented([f[0], f[2], f[1]])), Some(&1), "{name}: {f:?} has no air tet on its fluid side");
        assert_eq!(faces.get(&oriented(f)), None, "{name}: {f:?} has air behind it");
        boundary.insert(oriented([f[0], f[2], f[1]]), ());
    }
    for (f, &count) in &faces {
        assert_eq!(count, 1, "{name}: face {f:?} of {count} air tets");
        if !boundary.contains_key(f) {
            assert_eq!(faces.get(&oriented([f[0], f[2], f[1]])), Some(&1), "{name}: air face {f:?} is open");
        }
    }
    // volume: the air tets' against the space between the far field and the fronts
    let o = p[far[0][0]];
    let tets: f64 = air
        .iter()
        .map(|t| {
            let [a, b, c, d] = t.map(|v| sub(p[v], o));
            dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0
        })
        .sum();
    let enclosed: f64 = -front
        .iter()
        .chain(&far)
        .map(|t| {
            let [a, b, c] = t.map(|v| sub(p[v], o));
            dot(a, cross(b, c)) / 6.0
        })
        .sum::<f64>();
    assert!(((tets - enclosed) / enclosed).abs() < 1e-9, "{name}: air volume {tets} against {enclosed}");
    // no air tet inside a body: the fronts' winding number (normals out of the bodies) is 0 at
    // every (sampled) air tet's centroid, 1 inside a body and its layers
    let front_corners: Vec<[P3; 3]> = front.iter().map(|t| t.map(|v| p[v])).collect();
    for t in air.iter().step_by(winding_stride) {
        let c: P3 = std::array::from_fn(|d| t.iter().map(|&v| p[v][d]).sum::<f64>() / 4.0);
        let w: f64 = front_corners.iter().map(|&f| winding(c, f)).sum();
        assert!(w.abs() < 0.5, "{name}: air tet {t:?} inside a body (winding number {w:.3})");
    }
    // added points: after the input's, air points (column, level -1), used by air tets only
    let added = mesh.point_count() - input.point_count();
    let (column, level) = (mesh.point_int(names::COLUMN).unwrap(), mesh.point_int(names::LEVEL).unwrap());
    let wall_vertex = mesh.point_int(names::WALL_VERTEX).unwrap();
    let normal = mesh.point_float(names::NORMAL).unwrap();
    let mut used_by_air = vec![false; mesh.point_count()];
    for t in &air {
        for &v in t {
            used_by_air[v] = true;
        }
    }
    for v in input.point_count()..mesh.point_count() {
        assert_eq!((column[v], level[v], wall_vertex[v]), (-1, -1, 0), "{name}: added point {v}");
        assert_eq!(normal[3 * v..3 * v + 3], [0.0; 3], "{name}: added point {v}");
        assert!(used_by_air[v], "{name}: added point {v} unused");
    }
    // the front's normals point away from the layers: along the wall facet's below it
    let wall_by_source: HashMap<i32, [usize; 3]> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Wall) && mesh.cell_types[i] == CellType::Triangle)
        .map(|i| (source[i], [mesh.cell(i)[0], mesh.cell(i)[1], mesh.cell(i)[2]]))
        .collect();
    assert!(!wall_by_source.is_empty());
    let normal_of = |t: [usize; 3]| cross(sub(p[t[1]], p[t[0]]), sub(p[t[2]], p[t[0]]));
    let front_sources: Vec<i32> =
        (0..mesh.cell_count()).filter(|&i| regions[i] == Some(Region::Front)).map(|i| source[i]).collect();
    for (f, s) in front.iter().zip(&front_sources) {
        if let Some(&w) = wall_by_source.get(s) {
            let n = normal_of(w);
            if norm(n) > 0.0 {
                assert!(dot(normal_of(*f), n) > 0.0, "{name}: front triangle {f:?} faces the wall");
            }
        }
    }
    eprintln!("{name}: {} air tets, {added} added points, {} front and {} far-field triangles", air.len(), front.len(), far.len());
    (air.len(), added)
}

fn air(name: &str, input: &Mesh) -> (Mesh, AirReport) {
    build_air(input, &AirOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn box_and_ushape_air_fills_the_space_between_front_and_far_field() {
    for (name, stride) in [("box.gltf", 1), ("ushape.stl", 16)] {
        let s = surfaces_3d::surface(name);
        let input = layers(&wall_mesh(s.points, &s.triangles));
        let (mesh, report) = air(name, &input);
        let (tets, added) = assert_air(name, &input, &mesh, stride);
        let AirReport::Tetrahedra { count, added_points, quality } = report else { panic!("{name}: a 3D report") };
        assert_eq!((count, added_points), (tets, added));
        assert!(quality.min_volume > 0.0 && quality.min_shape > 0.0 && quality.min_dihedral_deg > 0.0);
        eprintln!("{name}: {report}");
        if name == "box.gltf" {
            // a second run replaces the air mesh (and its points) by the same one
            let (again, _) = air(name, &mesh);
            assert_eq!(again, mesh, "{name}: bl-airmesh on its own output");
        }
    }
}

#[test]
fn a_body_in_a_cavity_and_two_bodies_get_air_around_each_and_none_inside() {
    // a shell (outer sphere 3, cavity 2) with a sphere of radius 1 inside: air outside the shell
    // and in the cavity around the inner body, two air regions that do not touch
    let (p, t) = union(vec![icosphere([0.0; 3], 3.0, 2), icosphere([0.0; 3], 2.0, 2), icosphere([0.0; 3], 1.0, 1)]);
    let input = layers(&wall_mesh(p, &t));
    let (mesh, _) = air("body in a cavity", &input);
    assert_air("body in a cavity", &input, &mesh, 1);
    // the cavity's air: tets with a centroid inside radius 2, none between 2 and 3 (the shell)
    let regions = mesh.regions().unwrap();
    let radii: Vec<f64> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air))
        .map(|i| {
            let c: P3 = std::array::from_fn(|d| mesh.cell(i).iter().map(|&v| mesh.points[v][d]).sum::<f64>() / 4.0);
            norm(c)
        })
        .collect();
    assert!(radii.iter().any(|&r| r < 2.0) && radii.iter().any(|&r| r > 3.0));
    assert!(radii.iter().all(|&r| r > 1.0 && !(2.0..3.0).contains(&r)), "no air inside the inner body or the shell");
    let (p, t) = union(vec![icosphere([-1.05, 0.0, 0.0], 1.0, 2), icosphere([1.05, 0.0, 0.0], 1.0, 2)]);
    let input = layers(&wall_mesh(p, &t));
    let (mesh, _) = air("two spheres 0.1 apart", &input);
    assert_air("two spheres 0.1 apart", &input, &mesh, 1);
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("blmesh-airmesh-3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_command_reports_a_missing_tetgen_and_a_file_without_a_front() {
    let bin = env!("CARGO_BIN_EXE_bl-airmesh");
    let s = surfaces_3d::surface("box.gltf");
    let walls = wall_mesh(s.points, &s.triangles);
    let input = layers(&walls);
    let target = tmp("target.vtu");
    std::fs::write(&target, formats::write(&input, Format::Vtu).unwrap()).unwrap();
    let out = tmp("air.vtu");
    let (t, o) = (target.to_str().unwrap(), out.to_str().unwrap());
    let ok = support::run(bin, &[t, "-o", o]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let log = String::from_utf8_lossy(&ok.stderr);
    assert!(log.contains("air tetrahedra") && log.contains("added points") && log.contains("dihedral"), "{log}");
    // pyvista reads it and finds no inverted cell (tests/check.py)
    support::check_stage_file(&out, "airmesh");
    std::fs::remove_file(&out).unwrap();

    let missing = support::run(bin, &[t, "--tetgen", "/nonexistent", "-o", o]);
    let message = String::from_utf8_lossy(&missing.stderr);
    assert_eq!(missing.status.code(), Some(1), "{message}");
    assert_eq!(message.trim_end().lines().count(), 1, "{message}");
    assert!(message.contains("/nonexistent") && message.contains("apt-get install tetgen"), "{message}");
    assert!(!out.exists(), "no partial output");

    let (normals, _) = compute_front(&walls, &NormalsOptions::default()).unwrap();
    let front_less = tmp("normals.vtu");
    std::fs::write(&front_less, formats::write(&normals, Format::Vtu).unwrap()).unwrap();
    let refused = support::run(bin, &[front_less.to_str().unwrap(), "-o", o]);
    let message = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{message}");
    assert_eq!(message.trim_end().lines().count(), 1, "{message}");
    assert!(message.contains("normals.vtu") && message.contains("no front triangles"), "{message}");
    assert!(!out.exists(), "no partial output");
    let _ = std::fs::remove_dir_all(front_less.parent().unwrap());
}
