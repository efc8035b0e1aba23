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
