//! The 3D marching directions on the bundled surfaces: the exact most normal against a
//! brute-force search over the sphere of directions.

mod surfaces_3d;

use blmesh::normals::most_normal_3d::vertex_most_normals;
use std::time::Instant;
use surfaces_3d::{cross, dot, face_normal, surface, unit, P3};

/// `count` nearly uniform directions (the Fibonacci sphere).
fn fibonacci_sphere(count: usize) -> Vec<P3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            [r * a.cos(), r * a.sin(), z]
        })
        .collect()
}

fn margin(n: P3, faces: &[P3]) -> f64 {
    faces.iter().map(|&f| dot(n, f)).fold(f64::INFINITY, f64::min)
}

/// The best margin found by sampling: the directions of `samples` within 90° of the first face,
/// then, from each of the best three, three zooms of a 61 × 61 grid of tangent offsets around the
/// best point so far, of spacing δ/10, δ/100 and δ/1000 (δ the samples' spacing, ≈ 0.035 rad for
/// 10,000) over ±30 steps. The margin is 1-Lipschitz in the direction, so the last grid is within
/// ~3.5e-5 of the maximum it surrounds.
fn sampled_best_margin(faces: &[P3], samples: &[P3]) -> f64 {
    let spacing = (4.0 * std::f64::consts::PI / samples.len() as f64).sqrt();
    let mut ranked: Vec<(f64, P3)> =
        samples.iter().filter(|&&s| dot(s, faces[0]) > 0.0).map(|&s| (margin(s, faces), s)).collect();
    let keep = ranked.len().min(3);
    ranked.select_nth_unstable_by(keep - 1, |a, b| b.0.total_cmp(&a.0));
    let mut best = f64::NEG_INFINITY;
    for &(start_margin, start) in &ranked[..keep] {
        let (mut at, mut value) = (start, start_margin);
        let mut radius = 3.0 * spacing;
        for _zoom in 0..3 {
            let helper = if at[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
            let u = unit(cross(at, helper));
            let v = cross(at, u);
            let centre = at;
            for i in -30..=30 {
                for j in -30..=30 {
                    let (a, b) = (radius * i as f64 / 30.0, radius * j as f64 / 30.0);
                    let trial = unit(std::array::from_fn(|d| centre[d] + a * u[d] + b * v[d]));
                    let m = margin(trial, faces);
                    if m > value {
                        (at, value) = (trial, m);
                    }
                }
            }
            radius /= 10.0;
        }
        best = best.max(value);
    }
    best
}

#[test]
fn most_normal_beats_a_fine_sampling_of_the_sphere_on_every_vertex() {
    let samples = fibonacci_sphere(10_000);
    for name in ["spot.obj", "ushape.stl"] {
        let s = surface(name);
        let start = Instant::now();
        let exact = vertex_most_normals(&s.points, &s.triangles).unwrap();
        let elapsed = start.elapsed();
        eprintln!("{name}: most normals of {} vertices in {elapsed:?}", s.points.len());
        let mut around = vec![Vec::new(); s.points.len()];
        for &t in &s.triangles {
            let n = face_normal(&s.points, t);
            for v in t {
                around[v].push(n);
            }
        }
        let mut worst_gap: f64 = 0.0;
        for (v, faces) in around.iter().enumerate() {
            let m = exact[v].expect("every vertex is used");
            assert!((dot(m.normal, m.normal) - 1.0).abs() < 1e-14);
            assert!((m.margin - margin(m.normal, faces)).abs() < 1e-15, "{name} vertex {v}: margin not the normal's");
            let sampled = sampled_best_margin(faces, &samples);
            // Rounding in the two evaluations of the same maximum is a few 1e-16.
            assert!(m.margin >= sampled - 1e-12, "{name} vertex {v}: exact {} < sampled {sampled}", m.margin);
            assert!(m.margin - sampled < 1e-4, "{name} vertex {v}: exact {} far above sampled {sampled}", m.margin);
            worst_gap = worst_gap.max(m.margin - sampled);
        }
        eprintln!("{name}: largest exact − sampled margin {worst_gap:.2e}");
    }
}

#[test]
fn box_corners_look_along_the_diagonals() {
    let s = surface("box.gltf");
    let exact = vertex_most_normals(&s.points, &s.triangles).unwrap();
    let centre: P3 = std::array::from_fn(|d| s.points.iter().map(|p| p[d]).sum::<f64>() / s.points.len() as f64);
    let t = 1.0 / 3f64.sqrt();
    for (v, p) in s.points.iter().enumerate() {
        let m = exact[v].unwrap();
        let expected: P3 = std::array::from_fn(|d| t * (p[d] - centre[d]).signum());
        assert!((0..3).all(|d| (m.normal[d] - expected[d]).abs() < 1e-12), "corner {p:?}: {:?}", m.normal);
        assert!((m.margin - t).abs() < 1e-12);
    }
}

// ---------------------------------------------------------------- sides, strips and fans

use blmesh::normals::surface_sides_3d::{surface_normals, CopyRole, SurfaceNormals, VertexKind};
use blmesh::normals::FanOptions;
use std::collections::HashMap;
use surfaces_3d::degrees_between;

fn sides_of(name: &str) -> (surfaces_3d::Surface, SurfaceNormals) {
    let s = surface(name);
    let start = Instant::now();
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    let count = |kind| normals.vertex_kinds.iter().filter(|&&k| k == kind).count();
    eprintln!(
        "{name}: sides in {:?}: {} vertices ({} smooth, {} ridge ends, {} ridge, {} corners), {} copies, {} ridges, {} strip cells, {} fan triangles",
        start.elapsed(),
        s.points.len(),
        count(VertexKind::Smooth),
        count(VertexKind::RidgeEnd),
        count(VertexKind::Ridge),
        count(VertexKind::Corner),
        normals.copies.len(),
        normals.ridges.len(),
        normals.strips.iter().map(|s| s.cells.len()).sum::<usize>(),
        normals.fans.iter().map(|f| f.triangles.len()).sum::<usize>(),
    );
    (s, normals)
}

/// Every directed edge of the front over the copies once, and its reverse once.
fn assert_front_closed(name: &str, normals: &SurfaceNormals) {
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    for face in normals.front_faces() {
        for k in 0..face.len() {
            *directed.entry((face[k], face[(k + 1) % face.len()])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "{name}: copy edge {a}→{b} used {n} times");
        assert_eq!(directed.get(&(b, a)), Some(&1), "{name}: copy edge {a}→{b} has no opposite");
    }
}

/// Properties every case must have: the front over the copies is closed, every side's copy sees
/// its faces, neighbouring directions of a strip or fan are at most fan_step apart, fan
/// triangles are positive on the sphere, copies belong to their vertex.
fn assert_structure(name: &str, s: &surfaces_3d::Surface, normals: &SurfaceNormals) {
    let step = FanOptions::default().fan_step.to_degrees() + 1e-9;
    assert_front_closed(name, normals);
    for (t, copies) in normals.triangle_copies.iter().enumerate() {
        let n = face_normal(&s.points, s.triangles[t]);
        for (k, &c) in copies.iter().enumerate() {
            let copy = normals.copies[c];
            assert_eq!(copy.vertex, s.triangles[t][k]);
            assert!(dot(copy.normal, n) > 0.0, "{name}: triangle {t} is not seen by its copy");
        }
    }
    for strip in &normals.strips {
        for chain in [&strip.chain_start, &strip.chain_end] {
            for pair in chain.windows(2) {
                let angle = degrees_between(normals.copies[pair[0]].normal, normals.copies[pair[1]].normal);
                assert!(angle <= step, "{name}: strip copies {angle}° apart");
            }
        }
    }
    for fan in &normals.fans {
        for t in &fan.triangles {
            let [a, b, c] = t.map(|i| normals.copies[i].normal);
            assert!(dot(a, cross(b, c)) > 0.0, "{name}: fan triangle not positive on the sphere");
            // Ring edges and spokes are within one step; a band's diagonal is the third edge.
            let mut sides = [degrees_between(a, b), degrees_between(b, c), degrees_between(c, a)];
            sides.sort_by(f64::total_cmp);
            assert!(sides[1] <= step && sides[2] <= 1.2 * step, "{name}: fan triangle with sides {sides:?}°");
        }
    }
    for v in 0..s.points.len() {
        assert!(normals.copies_of(v).iter().all(|c| c.vertex == v));
    }
}

#[test]
fn every_case_has_a_closed_front_over_its_copies() {
    for name in surfaces_3d::CASES {
        let (s, normals) = sides_of(name);
        assert_structure(name, &s, &normals);
    }
}

#[test]
fn box_corners_fan_and_ridges_strip() {
    let (s, normals) = sides_of("box.gltf");
    for v in 0..s.points.len() {
        assert_eq!(normals.vertex_kinds[v], VertexKind::Corner);
        let directions = normals.copies_of(v);
        assert!(directions.len() >= 3, "corner {v}: {} directions", directions.len());
        assert_eq!(directions.iter().filter(|c| matches!(c.role, CopyRole::Side(_))).count(), 3);
    }
    assert_eq!(normals.fans.len(), 8);
    assert_eq!(normals.ridges.len(), 12);
    assert_eq!(normals.strips.len(), 12);
    let mut edges: Vec<[usize; 2]> = normals.strips.iter().map(|s| s.edge).collect();
    edges.sort();
    edges.dedup();
    assert_eq!(edges.len(), 12);
    for strip in &normals.strips {
        // 90° with 45° steps: one intermediate direction, two quads.
        assert_eq!(normals.ridges[strip.ridge].intermediate, 1);
        assert_eq!(strip.cells.len(), 2);
    }
    // The wall triangles march along their own face normal.
    for (t, copies) in normals.triangle_copies.iter().enumerate() {
        let n = face_normal(&s.points, s.triangles[t]);
        for &c in copies {
            assert!(degrees_between(normals.copies[c].normal, n) < 1.0);
        }
    }
}

#[test]
fn ushape_concave_ridges_get_no_fan_and_flat_faces_keep_their_normal() {
    let (s, normals) = sides_of("ushape.stl");
    let concave: Vec<[usize; 2]> = normals.ridge_edges.iter().filter(|r| !r.convex).map(|r| r.edge).collect();
    let convex = normals.ridge_edges.len() - concave.len();
    eprintln!("ushape.stl: {} concave and {convex} convex ridge edges", concave.len());
    assert!(!concave.is_empty() && convex > 0);
    let strip_edges: Vec<[usize; 2]> = normals.strips.iter().map(|s| s.edge).collect();
    let fan_vertices: Vec<usize> = normals.fans.iter().map(|f| f.vertex).collect();
    for edge in &concave {
        assert!(!strip_edges.contains(edge), "concave edge {edge:?} has a strip");
        for v in *edge {
            assert!(!fan_vertices.contains(&v), "vertex {v} on a concave ridge has a fan");
            assert_ne!(normals.vertex_kinds[v], VertexKind::Corner);
        }
    }
    // Where the concave ridge meets the convex outline on the front and back faces: two sides.
    let meeting = concave
        .iter()
        .flatten()
        .filter(|&&v| normals.vertex_kinds[v] == VertexKind::Ridge)
        .count();
    assert!(meeting > 0, "no vertex where a concave ridge meets a convex one");
    // A vertex whose faces are coplanar keeps one direction, the face normal.
    let mut flat = 0;
    for v in 0..s.points.len() {
        let faces: Vec<P3> = s.triangles.iter().filter(|t| t.contains(&v)).map(|&t| face_normal(&s.points, t)).collect();
        if faces.iter().all(|&n| degrees_between(n, faces[0]) < 1e-6) {
            flat += 1;
            let copies = normals.copies_of(v);
            assert_eq!(copies.len(), 1, "flat vertex {v} has {} directions", copies.len());
            assert!(degrees_between(copies[0].normal, faces[0]) < 1e-6);
        }
    }
    assert!(flat > 100, "only {flat} flat vertices");
}

/// A bipyramid over a regular n-gon in z = 0 with apexes `top` and `bottom`, outward.
fn bipyramid(n: usize, top: P3, bottom: P3) -> surfaces_3d::Surface {
    let mut points: Vec<P3> = (0..n)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / n as f64;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    points.push(top);
    points.push(bottom);
    let mut triangles = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n]);
        triangles.push([j, i, n + 1]);
    }
    surfaces_3d::Surface { points, triangles }
}

#[test]
fn a_ridge_that_fades_out_and_changes_angle_keeps_one_count() {
    // The top apex leans over the rim: the rim's turn runs from 44° to 95°, so with fan_angle
    // 60° the rim is sharp on one side only (12 of its 16 edges) and fades out at both ends.
    let s = bipyramid(16, [0.8, 0.0, 0.4], [0.0, 0.0, -3.0]);
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    assert_structure("leaning bipyramid", &s, &normals);
    let ends = normals.vertex_kinds.iter().filter(|&&k| k == VertexKind::RidgeEnd).count();
    assert_eq!(ends, 2, "{:?}", normals.vertex_kinds);
    assert_eq!(normals.ridges.len(), 1);
    let ridge = &normals.ridges[0];
    assert!(!ridge.closed, "{ridge:?}");
    assert_eq!(ridge.vertices.len(), 13);
    // The largest side-to-side angle is the rim's sharpest turn, 95°: two intermediates.
    assert!((ridge.largest_angle.to_degrees() - 95.0).abs() < 1.0, "{ridge:?}");
    assert_eq!(ridge.intermediate, 2);
    // Every split vertex of the ridge has the ridge's count of intermediates.
    for &v in &ridge.vertices[1..ridge.vertices.len() - 1] {
        assert_eq!(normals.copies_of(v).len(), 2 + ridge.intermediate);
    }
    let triangles_at_ends = normals
        .strips
        .iter()
        .flat_map(|s| &s.cells)
        .filter(|c| matches!(c, blmesh::normals::surface_sides_3d::VirtualCell::Triangle(_)))
        .count();
    assert_eq!(triangles_at_ends, 2 * (ridge.intermediate + 1));

    // Upright, the rim is one closed ridge of 16 ridge vertices.
    let s = bipyramid(16, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]);
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    assert_structure("bipyramid", &s, &normals);
    assert_eq!(normals.ridges.len(), 1);
    assert!(normals.ridges[0].closed);
    assert_eq!(normals.vertex_kinds.iter().filter(|&&k| k == VertexKind::Ridge).count(), 16);

    // A regular tetrahedron: four corners.
    let s = surfaces_3d::Surface {
        points: vec![[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]],
        triangles: vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    };
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    assert_structure("tetrahedron", &s, &normals);
    assert!(normals.vertex_kinds.iter().all(|&k| k == VertexKind::Corner));
    assert_eq!(normals.fans.len(), 4);
}

#[test]
fn bad_surfaces_are_refused_with_a_reason() {
    let points = vec![[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];
    let tetrahedron = vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
    let refuse = |points: &[P3], triangles: &[[usize; 3]], reason: &str| {
        let error = surface_normals(points, triangles, &FanOptions::default()).unwrap_err();
        assert!(error.is_bad_input() && error.message.contains(reason), "{}", error.message);
    };
    refuse(&points, &tetrahedron[..3], "open");
    refuse(&points, &[[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 2, 3]], "consistently oriented");
    refuse(&points, &[[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 7]], "does not exist");
    let flat = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    refuse(&flat, &tetrahedron, "zero area");
    // Two tetrahedra touching at one vertex.
    let mut touching = points.clone();
    touching.extend(points[1..].iter().map(|p| [2.0 - p[0], 2.0 - p[1], 2.0 - p[2]]));
    let mut two = tetrahedron.clone();
    two.extend(tetrahedron.iter().map(|t| t.map(|v| if v == 0 { 0 } else { v + 3 })));
    refuse(&touching, &two, "non-manifold vertex");
    let error = surface_normals(&points, &tetrahedron, &FanOptions { fan_angle: 1.0, fan_step: 0.0 }).unwrap_err();
    assert!(error.message.contains("fan_step"));
}
