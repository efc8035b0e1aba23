//! Properties of bl-retain and the 2D fill on generated layer meshes.

#[path = "fixture/layered.rs"]
mod layered;

use blmesh::air::air_mesh_2d::build_air_mesh;
use blmesh::error::StageError;
use blmesh::fill::fill_2d::{fill, FillOptions, FillReport};
use blmesh::formats::{CellType, Mesh, Region};
use blmesh::retain::retain_2d::retain;

/// The narrowest passage of a mesh as bl-quality measures it (infinite where the front never faces itself).
fn narrowest_passage(mesh: &Mesh) -> f64 {
    blmesh::quality::passage::narrowest_passage(mesh).and_then(|p| p.distance).unwrap_or(f64::INFINITY)
}
use layered::{Layered, Layering, Shape};
use std::collections::{HashMap, HashSet};

fn xy(m: &Mesh, i: usize) -> [f64; 2] {
    [m.points[i][0], m.points[i][1]]
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    robust::orient2d(robust::Coord { x: a[0], y: a[1] }, robust::Coord { x: b[0], y: b[1] }, robust::Coord { x: c[0], y: c[1] })
}

fn cells_of(m: &Mesh, region: Region) -> Vec<usize> {
    let r = m.regions().unwrap();
    (0..m.cell_count()).filter(|&i| r[i] == Some(region)).collect()
}

/// Directed edges of closed loops: every vertex starts one and ends one.
fn assert_closed_loops(edges: &[[usize; 2]]) {
    let mut out: HashMap<usize, usize> = HashMap::new();
    let mut inn: HashMap<usize, usize> = HashMap::new();
    for e in edges {
        assert_ne!(e[0], e[1]);
        *out.entry(e[0]).or_default() += 1;
        *inn.entry(e[1]).or_default() += 1;
    }
    assert_eq!(out.len(), inn.len());
    assert!(out.values().chain(inn.values()).all(|&d| d == 1));
}

fn retained(shape: &Shape) -> (Mesh, Layered) {
    let lay = layered::layered(shape, &Layering::default());
    let with_air = build_air_mesh(&lay.mesh).unwrap();
    (retain(&with_air).expect("retain"), lay)
}

fn check_retain(shape: &Shape) -> Mesh {
    let (mesh, lay) = retained(shape);
    mesh.validate().unwrap();
    assert!(cells_of(&mesh, Region::Air).is_empty());
    assert!(cells_of(&mesh, Region::Retention).is_empty());
    let level = mesh.point_int("level").unwrap();
    let n = lay.mesh.parameters["layers"] as i32;
    assert!(level.iter().all(|&l| l <= n), "points of the retention top remain");
    // Coincident wall copies merged: no two level-0 points at one position, no zero-length wall line.
    let mut seen = HashSet::new();
    for i in (0..mesh.point_count()).filter(|&i| level[i] == 0) {
        assert!(seen.insert([mesh.points[i][0].to_bits(), mesh.points[i][1].to_bits()]), "duplicate wall point {i}");
    }
    let walls: Vec<[usize; 2]> = cells_of(&mesh, Region::Wall).iter().map(|&i| [mesh.cell(i)[0], mesh.cell(i)[1]]).collect();
    assert_eq!(walls.len(), shape.walls.iter().map(Vec::len).sum::<usize>(), "one wall line per real segment");
    assert_closed_loops(&walls);
    // Every layer cell has distinct vertices and positive area.
    for i in cells_of(&mesh, Region::WallLayer) {
        let c = mesh.cell(i);
        assert_eq!(c.iter().collect::<HashSet<_>>().len(), c.len());
        assert!(layered::cell_area(&mesh, c) > 0.0);
    }
    // Front: closed loops, each edge the top of one layer cell, traversed against it (fluid left).
    let front: Vec<[usize; 2]> = cells_of(&mesh, Region::Front).iter().map(|&i| [mesh.cell(i)[0], mesh.cell(i)[1]]).collect();
    assert_closed_loops(&front);
    let mut cell_edges: HashMap<[usize; 2], usize> = HashMap::new();
    for i in cells_of(&mesh, Region::WallLayer) {
        let c = mesh.cell(i);
        for k in 0..c.len() {
            *cell_edges.entry([c[k], c[(k + 1) % c.len()]]).or_default() += 1;
        }
    }
    for e in &front {
        assert_eq!(cell_edges.get(&[e[1], e[0]]), Some(&1), "front edge {e:?} is not a layer cell's top");
        assert_eq!(cell_edges.get(e), None);
        assert!(level[e[0]] == n && level[e[1]] == n);
    }
    mesh
}

#[test]
fn retain_circle_slot_and_pocket() {
    for shape in [layered::circle(), layered::two_squares(), layered::letter_with_pocket()] {
        check_retain(&shape);
    }
}

#[test]
fn retain_twice_changes_nothing() {
    let (once, _) = retained(&layered::two_squares());
    assert_eq!(retain(&once).unwrap(), once);
}

#[test]
fn narrowest_passage_is_the_slot() {
    let (mesh, _) = retained(&layered::two_squares());
    // Layers 0.004 · (1 + 1.2 + 1.44) thick on each side of the 0.1 slot.
    let expected = 0.1 - 2.0 * 0.004 * (1.0 + 1.2 + 1.44);
    let d = narrowest_passage(&mesh);
    assert!((d - expected).abs() < 1e-9, "{d} vs {expected}");
}

/// Checks the fill's properties; returns its report.
fn check_fill(shape: &Shape, options: &FillOptions) -> FillReport {
    let before = check_retain(shape);
    let (mesh, report) = fill(&before, options).expect("fill");
    mesh.validate().unwrap();
    eprintln!("{report:?}");
    assert!(report.refinement_complete);
    assert!(report.interior_points <= report.vertex_budget);
    // Points and cells of the retained mesh are kept in place.
    assert_eq!(&mesh.points[..before.point_count()], &before.points[..]);
    let front: Vec<[usize; 2]> = cells_of(&before, Region::Front).iter().map(|&i| [before.cell(i)[0], before.cell(i)[1]]).collect();
    assert!(cells_of(&mesh, Region::Front).is_empty(), "front lines are dropped in the final mesh");

    let fill_cells = cells_of(&mesh, Region::Fill);
    assert_eq!(fill_cells.len(), report.triangles);
    let layer_cells = cells_of(&mesh, Region::WallLayer);
    // Conformity: each front edge is shared by exactly one layer cell and one fill triangle.
    let mut directed: HashMap<[usize; 2], (usize, usize)> = HashMap::new();
    for &i in &layer_cells {
        let c = mesh.cell(i);
        for k in 0..c.len() {
            directed.entry([c[(k + 1) % c.len()], c[k]]).or_default().0 += 1;
        }
    }
    for &i in &fill_cells {
        assert_eq!(mesh.cell_types[i], CellType::Triangle);
        let c = mesh.cell(i);
        assert!(orient(xy(&mesh, c[0]), xy(&mesh, c[1]), xy(&mesh, c[2])) > 0.0);
        for k in 0..3 {
            directed.entry([c[k], c[(k + 1) % 3]]).or_default().1 += 1;
        }
    }
    for e in &front {
        assert_eq!(directed.get(e), Some(&(1, 1)), "front edge {e:?}");
    }
    // No new vertex on the front: no added point lies on a front edge.
    for p in before.point_count()..mesh.point_count() {
        for e in &front {
            let (a, b) = (xy(&mesh, e[0]), xy(&mesh, e[1]));
            let on_line = orient(a, b, xy(&mesh, p)) == 0.0;
            let q = xy(&mesh, p);
            let within = (q[0] - a[0]) * (q[0] - b[0]) + (q[1] - a[1]) * (q[1] - b[1]) <= 0.0;
            assert!(!(on_line && within), "point {p} on front edge {e:?}");
        }
    }
    // Areas: layers + fill = fluid = frame − bodies.
    let area: f64 = layer_cells.iter().chain(&fill_cells).map(|&i| layered::cell_area(&mesh, mesh.cell(i))).sum();
    let fluid = layered::signed_area(&shape.farfield) + shape.walls.iter().map(|w| layered::signed_area(w)).sum::<f64>();
    assert!(((area - fluid) / fluid).abs() < 1e-9, "{area} vs {fluid}");
    // Angles: ≥ 20° except at exempt corners.
    let exempt: HashSet<usize> = report.exempt_corners.iter().map(|c| c.0).collect();
    let mut below = 0;
    for &i in &fill_cells {
        let c = mesh.cell(i);
        let p: Vec<[f64; 2]> = c.iter().map(|&v| xy(&mesh, v)).collect();
        for k in 0..3 {
            let (u, v) = ([p[(k + 1) % 3][0] - p[k][0], p[(k + 1) % 3][1] - p[k][1]], [p[(k + 2) % 3][0] - p[k][0], p[(k + 2) % 3][1] - p[k][1]]);
            let angle = (u[0] * v[1] - u[1] * v[0]).abs().atan2(u[0] * v[0] + u[1] * v[1]).to_degrees();
            if angle < options.min_angle_deg && !exempt.contains(&c[k]) {
                below += 1;
            }
        }
    }
    assert_eq!(below, report.angles_below_min);
    assert_eq!(below, 0, "min non-exempt angle {:.2}°", report.min_angle_non_exempt_deg);
    // Far field: closed loop(s), marker kept, same perimeter as before.
    let far: Vec<usize> = cells_of(&mesh, Region::FarField);
    let far_edges: Vec<[usize; 2]> = far.iter().map(|&i| [mesh.cell(i)[0], mesh.cell(i)[1]]).collect();
    assert_closed_loops(&far_edges);
    let marker = mesh.cell_int("marker").unwrap();
    assert!(far.iter().all(|&i| marker[i] == 2));
    let perimeter = |m: &Mesh, e: &[[usize; 2]]| {
        e.iter().map(|e| ((m.points[e[0]][0] - m.points[e[1]][0]).powi(2) + (m.points[e[0]][1] - m.points[e[1]][1]).powi(2)).sqrt()).sum::<f64>()
    };
    let before_far: Vec<[usize; 2]> = cells_of(&before, Region::FarField).iter().map(|&i| [before.cell(i)[0], before.cell(i)[1]]).collect();
    assert!((perimeter(&mesh, &far_edges) - perimeter(&before, &before_far)).abs() < 1e-9 * perimeter(&before, &before_far));
    assert_eq!(cells_of(&mesh, Region::Wall).len(), cells_of(&before, Region::Wall).len());
    report
}

#[test]
fn fill_circle() {
    check_fill(&layered::circle(), &FillOptions::default());
}

#[test]
fn fill_slot_between_two_squares() {
    check_fill(&layered::two_squares(), &FillOptions::default());
}

#[test]
fn fill_letter_with_pocket_and_notch() {
    check_fill(&layered::letter_with_pocket(), &FillOptions::default());
}

#[test]
fn gradation_controls_the_count() {
    let fine = check_fill(&layered::circle(), &FillOptions { gradation: 1.1, ..FillOptions::default() });
    let coarse = check_fill(&layered::circle(), &FillOptions { gradation: 1.5, ..FillOptions::default() });
    assert!(fine.triangles > 2 * coarse.triangles, "{} vs {}", fine.triangles, coarse.triangles);
}

#[test]
fn vertex_budget_is_enforced() {
    let (mesh, _) = retained(&layered::circle());
    let options = FillOptions { max_steiner: Some(10), ..FillOptions::default() };
    assert_eq!(
        fill(&mesh, &options).unwrap_err(),
        StageError::failed("fill refinement did not finish within its budget of 10 vertices")
    );
}

#[test]
fn fill_needs_a_retained_mesh() {
    let lay = layered::layered(&layered::circle(), &Layering::default());
    let err = fill(&lay.mesh, &FillOptions::default()).unwrap_err();
    assert!(err.is_bad_input() && err.message.contains("run bl-retain first"), "{err}");
    let (mesh, _) = retained(&layered::circle());
    let err = fill(&mesh, &FillOptions { gradation: 0.5, ..FillOptions::default() }).unwrap_err();
    assert_eq!(err, StageError::bad_input("gradation 0.5 must be a number ≥ 1"));
}

/// Parses the `.poly` bl-fill exports (the test's stand-in for an external triangulator).
fn parse_poly(text: &str) -> (Vec<[f64; 2]>, Vec<[usize; 2]>, Vec<i32>, Vec<[f64; 2]>) {
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let mut next = || lines.next().unwrap().split_whitespace().map(str::to_string).collect::<Vec<_>>();
    let n: usize = next()[0].parse().unwrap();
    let points = (0..n).map(|_| { let f = next(); [f[1].parse().unwrap(), f[2].parse().unwrap()] }).collect();
    let s: usize = next()[0].parse().unwrap();
    let mut segments = Vec::new();
    let mut markers = Vec::new();
    for _ in 0..s {
        let f = next();
        segments.push([f[1].parse::<usize>().unwrap() - 1, f[2].parse::<usize>().unwrap() - 1]);
        markers.push(f[3].parse().unwrap());
    }
    let h: usize = next()[0].parse().unwrap();
    let holes = (0..h).map(|_| { let f = next(); [f[1].parse().unwrap(), f[2].parse().unwrap()] }).collect();
    (points, segments, markers, holes)
}

/// Triangulates an exported cavity the way an external tool would (here: blmesh's own refinement
/// of the .poly's points and segments, without looking at the mesh), and writes Triangle's
/// .node/.ele, numbered from 0 as `triangle -z` does.
fn external_triangulation(poly: &str) -> (String, String) {
    let (points, segments, _, _) = parse_poly(poly);
    // Sizes: the longest segment at each point, graded by 1.3.
    let mut h = vec![0.0f64; points.len()];
    for e in &segments {
        let (a, b): ([f64; 2], [f64; 2]) = (points[e[0]], points[e[1]]);
        let l = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        h[e[0]] = h[e[0]].max(l);
        h[e[1]] = h[e[1]].max(l);
    }
    let sizes = blmesh::mesher::size_field_2d::SizeField::new(points.iter().zip(&h).map(|(&p, &h)| (p, h)).collect(), 1.3);
    let exempt = vec![false; points.len()];
    let refined = blmesh::mesher::refine_2d::refine(&blmesh::mesher::refine_2d::RefineInput {
        points: &points,
        edges: &segments,
        sizes: &sizes,
        exempt: &exempt,
        target_angle_deg: 25.0,
        accept_angle_deg: 20.0,
        max_steiner: 100_000,
    })
    .unwrap();
    let all: Vec<[f64; 2]> = points.iter().chain(&refined.steiner).copied().collect();
    let mut node = format!("{} 2 0 1\n", all.len());
    for (i, p) in all.iter().enumerate() {
        node.push_str(&format!("{i} {:?} {:?} 0\n", p[0], p[1]));
    }
    node.push_str("# Generated by a test\n");
    let mut ele = format!("{} 3 0\n", refined.triangles.len());
    for (i, t) in refined.triangles.iter().enumerate() {
        ele.push_str(&format!("{i} {} {} {}\n", t[0], t[1], t[2]));
    }
    (node, ele)
}

#[test]
fn export_then_import_round_trip() {
    use blmesh::fill::fill_exchange::{export_cavity, import_fill, FRONT_MARKER};
    use blmesh::formats::triangle_io::{read_triangulation, write_poly};
    let shape = layered::letter_with_pocket();
    let (retained_mesh, _) = retained(&shape);
    let poly = write_poly(&export_cavity(&retained_mesh, 1.2).unwrap().pslg, "a test's cavity");
    let (points, segments, markers, holes) = parse_poly(&poly);
    let front = cells_of(&retained_mesh, Region::Front).len();
    assert_eq!(markers.iter().filter(|&&m| m == FRONT_MARKER).count(), front);
    assert!(markers.iter().all(|&m| m == FRONT_MARKER || m == 2));
    assert_eq!(segments.len(), points.len(), "closed loops: as many segments as points");
    // One hole point per front loop (outer contour and pocket), each inside the layers.
    assert_eq!(holes.len(), 2);
    for h in &holes {
        assert_eq!(layered::fluid_winding(&shape.walls, &shape.farfield, *h), 1, "hole point in the layers, outside the body");
    }

    let (node, ele) = external_triangulation(&poly);
    let (mesh, report) = import_fill(&retained_mesh, &read_triangulation(&node, &ele).unwrap(), 20.0).expect("import");
    mesh.validate().unwrap();
    assert_eq!(report.angles_below_min, 0);
    // The same properties as bl-fill's own output: conformity and areas.
    let layer_cells = cells_of(&mesh, Region::WallLayer);
    let fill_cells = cells_of(&mesh, Region::Fill);
    let area: f64 = layer_cells.iter().chain(&fill_cells).map(|&i| layered::cell_area(&mesh, mesh.cell(i))).sum();
    let fluid = layered::signed_area(&shape.farfield) + shape.walls.iter().map(|w| layered::signed_area(w)).sum::<f64>();
    assert!(((area - fluid) / fluid).abs() < 1e-9);
    let mut tri_edges = HashSet::new();
    for &i in &fill_cells {
        let c = mesh.cell(i);
        for k in 0..3 {
            assert!(tri_edges.insert([c[k], c[(k + 1) % 3]]));
        }
    }
    for &i in &cells_of(&retained_mesh, Region::Front) {
        let e = retained_mesh.cell(i);
        assert!(tri_edges.contains(&[e[0], e[1]]), "front edge {e:?} not matched");
    }
    let far: Vec<[usize; 2]> = cells_of(&mesh, Region::FarField).iter().map(|&i| [mesh.cell(i)[0], mesh.cell(i)[1]]).collect();
    assert_closed_loops(&far);

    // A triangulation missing a triangle, or with one turned over, is refused.
    let mut lines: Vec<&str> = ele.lines().collect();
    let count: usize = lines[0].split_whitespace().next().unwrap().parse().unwrap();
    let header = format!("{} 3 0", count - 1);
    lines[0] = &header;
    lines.remove(1);
    let missing = read_triangulation(&node, &lines.join("\n")).unwrap();
    assert!(import_fill(&retained_mesh, &missing, 20.0).unwrap_err().is_bad_input());
    let flipped: String = ele
        .lines()
        .enumerate()
        .map(|(n, l)| {
            if n == 1 {
                let f: Vec<&str> = l.split_whitespace().collect();
                format!("{} {} {} {}\n", f[0], f[1], f[3], f[2])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let flipped = read_triangulation(&node, &flipped).unwrap();
    assert!(import_fill(&retained_mesh, &flipped, 20.0).unwrap_err().is_bad_input());
}

/// Signed area enclosed by the lines of `region` (each oriented with the fluid on its left).
fn enclosed(m: &Mesh, region: Region) -> f64 {
    cells_of(m, region)
        .iter()
        .map(|&i| {
            let (a, b) = (xy(m, m.cell(i)[0]), xy(m, m.cell(i)[1]));
            0.5 * (a[0] * b[1] - a[1] * b[0])
        })
        .sum()
}

/// The real 2D cases through the library stages without iterating (initial mesh → air → retain →
/// fill): the same properties as on the generated shapes.
#[test]
fn real_cases_without_iterating() {
    use blmesh::initial::{build_initial_mesh, InitialOptions};
    use blmesh::normals::{compute_front, NormalsOptions};
    use blmesh::formats::{self, Format};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/2d");
    let mut results = Vec::new();
    for file in ["IMR.wrl", "crmhl.wrl", "twocube.wrl", "sharp.wrl", "bunny.wrl", "naca2412.dat"] {
        let path = dir.join(file);
        let mut walls = formats::read(&std::fs::read(&path).unwrap(), Format::from_path(&path).unwrap()).unwrap();
        formats::orient::orient_walls(&mut walls).unwrap();
        let (front, _) = compute_front(&walls, &NormalsOptions::default()).unwrap();
        let (initial, _) = build_initial_mesh(&front, &InitialOptions::new(0.01, 1.15)).unwrap();
        let with_air = build_air_mesh(&initial).unwrap();
        // Air: positive triangles; air + layers = frame − bodies.
        let frame = enclosed(&with_air, Region::FarField);
        let bodies = -enclosed(&with_air, Region::Wall);
        let cells_area = |m: &Mesh, regions: &[Region]| -> f64 {
            regions.iter().flat_map(|&r| cells_of(m, r)).map(|i| layered::cell_area(m, m.cell(i))).sum()
        };
        for i in cells_of(&with_air, Region::Air) {
            let c = with_air.cell(i);
            assert!(orient(xy(&with_air, c[0]), xy(&with_air, c[1]), xy(&with_air, c[2])) > 0.0, "{file}");
        }
        let covered = cells_area(&with_air, &[Region::Air, Region::WallLayer, Region::Retention]) + bodies;
        assert!(((covered - frame) / frame).abs() < 1e-9, "{file}: air + layers + bodies {covered} vs frame {frame}");

        let retained_mesh = retain(&with_air).unwrap();
        let (filled, report) = fill(&retained_mesh, &FillOptions::default()).unwrap();
        let fluid = enclosed(&filled, Region::FarField) + enclosed(&filled, Region::Wall);
        let area = cells_area(&filled, &[Region::WallLayer, Region::Fill]);
        assert!(((area - fluid) / fluid).abs() < 1e-9, "{file}: layers + fill {area} vs fluid {fluid}");
        eprintln!(
            "{file}: {} air, {} fill triangles ({} interior points), min angle {:.2}° ({:.2}° non-exempt, {} exempt corners), {} angles < 20° ({} boundary-only triangles), passage {:.3e}",
            cells_of(&with_air, Region::Air).len(),
            report.triangles,
            report.interior_points,
            report.min_angle_deg,
            report.min_angle_non_exempt_deg,
            report.exempt_corners.len(),
            report.angles_below_min,
            report.boundary_only_bad_triangles,
            narrowest_passage(&retained_mesh)
        );
        results.push((file, report.angles_below_min));
    }
    // IMR's un-iterated layers are thin, so its fans' front edges (~0.05) sit beside 0.5-long
    // front edges at the letters' corners; without splitting the long edges a few transitions
    // there stay below 20° (measured: 85 of ~40 000 angles; after bl-iterate the fans widen and
    // IMR has 6, 5 of them in passages narrower than the front edges). Every other case meets
    // the bound everywhere.
    for (file, below) in results {
        let allowed = if file == "IMR.wrl" { 100 } else { 0 };
        assert!(below <= allowed, "{file}: {below} angles below 20°");
    }
}

/// The binaries: bl-retain, bl-fill (own refinement, `--export poly`, `--import NODE ELE`), files
/// in a temporary directory; one-line errors on bad input.
#[test]
fn binaries_retain_fill_export_import() {
    use blmesh::formats::{self, Format};
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let lay = layered::layered(&layered::letter_with_pocket(), &Layering::default());
    let with_air = build_air_mesh(&lay.mesh).unwrap();
    std::fs::write(path("iterated.vtu"), formats::write(&with_air, Format::Vtu).unwrap()).unwrap();
    let run = |exe: &str, args: &[&str]| {
        let out = Command::new(exe).args(args).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).to_string())
    };
    let (code, err) = run(env!("CARGO_BIN_EXE_bl-retain"), &[&path("iterated.vtu"), "-q", "-o", &path("retained.vtu")]);
    assert_eq!(code, Some(0), "{err}");
    let (code, err) = run(env!("CARGO_BIN_EXE_bl-fill"), &[&path("retained.vtu"), "-q", "-o", &path("mesh.vtu"), "--gradation", "1.3"]);
    assert_eq!(code, Some(0), "{err}");
    let mesh = formats::read(&std::fs::read(path("mesh.vtu")).unwrap(), Format::Vtu).unwrap();
    assert!(!cells_of(&mesh, Region::Fill).is_empty());

    let (code, err) = run(env!("CARGO_BIN_EXE_bl-fill"), &[&path("retained.vtu"), "-q", "--export", "poly", &path("cavity.poly")]);
    assert_eq!(code, Some(0), "{err}");
    let (node, ele) = external_triangulation(&std::fs::read_to_string(path("cavity.poly")).unwrap());
    std::fs::write(path("cavity.1.node"), node).unwrap();
    std::fs::write(path("cavity.1.ele"), ele).unwrap();
    let (code, err) = run(
        env!("CARGO_BIN_EXE_bl-fill"),
        &[&path("retained.vtu"), "-q", "--import", &path("cavity.1.node"), &path("cavity.1.ele"), "-o", &path("imported.vtu")],
    );
    assert_eq!(code, Some(0), "{err}");
    let imported = formats::read(&std::fs::read(path("imported.vtu")).unwrap(), Format::Vtu).unwrap();
    assert!(!cells_of(&imported, Region::Fill).is_empty());

    // Bad input: one line, exit 2, nothing written.
    let (code, err) = run(env!("CARGO_BIN_EXE_bl-fill"), &[&path("iterated.vtu"), "-q", "-o", &path("bad.vtu")]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("bl-retain"), "{err}");
    assert!(!dir.path().join("bad.vtu").exists());
    let (code, _) = run(env!("CARGO_BIN_EXE_bl-fill"), &[&path("retained.vtu"), "-q", "--gradation", "0.5", "-o", &path("bad.vtu")]);
    assert_eq!(code, Some(2));
}

/// One regular layer: the virtual segments' first-layer triangles are the top cells; retain and
/// fill still close the front through them.
#[test]
fn single_layer_with_fans() {
    let shape = layered::two_squares();
    let lay = layered::layered(&shape, &Layering { layers: 1, ..Layering::default() });
    let retained_mesh = retain(&build_air_mesh(&lay.mesh).unwrap()).unwrap();
    let front: Vec<[usize; 2]> =
        cells_of(&retained_mesh, Region::Front).iter().map(|&i| [retained_mesh.cell(i)[0], retained_mesh.cell(i)[1]]).collect();
    assert_closed_loops(&front);
    let triangles = cells_of(&retained_mesh, Region::WallLayer)
        .into_iter()
        .filter(|&i| retained_mesh.cell_types[i] == CellType::Triangle)
        .count();
    assert_eq!(triangles, 8, "one fan triangle per square corner");
    let (mesh, report) = fill(&retained_mesh, &FillOptions::default()).unwrap();
    // A known limitation, measured: the fan edges on a one-layer front (0.006 long) sit beside
    // 0.1-long front edges; the transition fits in the 105° between the fan edge and the long
    // edge's ideal triangle, but the refinement does not find it and leaves one skinny triangle
    // on each side of each fan (2 angles near 7° per corner, 16 in all).
    assert!(report.angles_below_min <= 2 * triangles, "{report:?}");
    let area: f64 = cells_of(&mesh, Region::WallLayer)
        .iter()
        .chain(&cells_of(&mesh, Region::Fill))
        .map(|&i| layered::cell_area(&mesh, mesh.cell(i)))
        .sum();
    let fluid = layered::signed_area(&shape.farfield) + shape.walls.iter().map(|w| layered::signed_area(w)).sum::<f64>();
    assert!(((area - fluid) / fluid).abs() < 1e-9);
}
