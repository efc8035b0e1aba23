//! Benchmark of the rigid-mapping solver (not a test): a layered annulus around a wavy wall (600 wall
//! segments, 29 + 1 layers of quads split into 4 corner triangles, initial heights 1/100 of the
//! targets: first height 0.01, growth 1.15) and a graded air mesh (spade CDT) out to a far-field
//! circle, like bl-iterate's problem. Prints the per-iteration split and the ratio of a whole
//! iteration to one numeric factorisation + solve of the same system (issue 4: ≤ 1.5×).
//!
//! cargo run --release --example bench_solver [-- ITERATIONS [SEGMENTS [AMPLITUDE [FREQUENCY]]]]
//! (the wall is r(θ) = 5 (1 + AMPLITUDE sin(FREQUENCY θ)); defaults 30 600 0.1 5: concave parts
//! where the fronts must compress, so the target is not reachable everywhere).

use std::f64::consts::PI;
use std::time::Instant;

use blmesh::solver::rigid_mapping::rest_inverse_from_points;
use blmesh::solver::{RigidMappingProblem, SolverOptions};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

struct Annulus {
    x: Vec<[f64; 2]>,
    triangles: Vec<[usize; 3]>,
    rest: Vec<[[f64; 2]; 3]>,
    fixed: Vec<bool>,
    n_layer_triangles: usize,
    front_level: usize,
    wall_radius: f64,
    target_total: f64,
}

fn build(segments: usize, amplitude: f64, frequency: f64) -> Annulus {
    let (radius, first_height, growth, layers, shrink) = (5.0, 0.01, 1.15f64, 29usize, 0.01);
    let far_radius = 20.0 * radius;
    // Target heights: N regular layers + the retention layer (as tall as the last one).
    let mut heights: Vec<f64> = (0..layers).map(|k| first_height * growth.powi(k as i32)).collect();
    heights.push(*heights.last().unwrap());
    let levels = heights.len() + 1;
    let mut target_offset = vec![0.0];
    for h in &heights {
        target_offset.push(target_offset.last().unwrap() + h);
    }
    // Wall: r(θ) = R (1 + amplitude·sin(frequency·θ)), counter-clockwise.
    let wall: Vec<[f64; 2]> = (0..segments)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / segments as f64;
            let r = radius * (1.0 + amplitude * (frequency * a).sin());
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let next = |i: usize| (i + 1) % segments;
    let prev = |i: usize| (i + segments - 1) % segments;
    let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
    let length = |a: [f64; 2]| a[0].hypot(a[1]);
    // Outward normal of edge i (from i to i + 1) of a counter-clockwise loop: the edge turned right.
    let edge_normal = |i: usize| {
        let e = sub(wall[next(i)], wall[i]);
        let l = length(e);
        [e[1] / l, -e[0] / l]
    };
    let vertex_normal: Vec<[f64; 2]> = (0..segments)
        .map(|i| {
            let (a, b) = (edge_normal(prev(i)), edge_normal(i));
            let n = [a[0] + b[0], a[1] + b[1]];
            let l = length(n);
            [n[0] / l, n[1] / l]
        })
        .collect();
    // Turning angle at each vertex, positive where convex.
    let turning: Vec<f64> = (0..segments)
        .map(|i| {
            let (a, b) = (sub(wall[i], wall[prev(i)]), sub(wall[next(i)], wall[i]));
            (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1])
        })
        .collect();
    let id = |i: usize, k: usize| k * segments + (i % segments);
    let mut x = Vec::new();
    for k in 0..levels {
        for i in 0..segments {
            let h = shrink * target_offset[k];
            x.push([wall[i][0] + h * vertex_normal[i][0], wall[i][1] + h * vertex_normal[i][1]]);
        }
    }
    let mut triangles = Vec::new();
    let mut rest = Vec::new();
    let split = [[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]];
    for k in 0..levels - 1 {
        for i in 0..segments {
            // Target trapezoid: the wall segment offset by the target height,
            // W(h) = W⁰ + h (θ_i + θ_j)/2 (DESIGN.md Decisions), kept ≥ 0.1 W⁰.
            let w0 = length(sub(wall[next(i)], wall[i]));
            let width = |h: f64| (w0 + h * 0.5 * (turning[i] + turning[next(i)])).max(0.1 * w0);
            let (wb, wt, ht) = (width(target_offset[k]), width(target_offset[k + 1]), heights[k]);
            let corners = [[-wb / 2.0, 0.0], [wb / 2.0, 0.0], [wt / 2.0, ht], [-wt / 2.0, ht]];
            // Counter-clockwise: along the wall backwards (i + 1 → i), then outward.
            let quad = [id(i + 1, k), id(i, k), id(i, k + 1), id(i + 1, k + 1)];
            for s in split {
                triangles.push([quad[s[0]], quad[s[1]], quad[s[2]]]);
                rest.push([corners[s[0]], corners[s[1]], corners[s[2]]]);
            }
        }
    }
    let n_layer_triangles = triangles.len();
    let mut fixed: Vec<bool> = (0..x.len()).map(|v| v < segments).collect();

    // Air: graded rings of Steiner points between the outer front and the far field.
    let front: Vec<usize> = (0..segments).map(|i| id(i, levels - 1)).collect();
    let front_radius = front.iter().map(|&v| length(x[v])).fold(f64::INFINITY, f64::min);
    let front_points: Vec<[f64; 2]> = front.iter().map(|&v| x[v]).collect();
    let inside_front = |c: [f64; 2]| {
        // Crossing-number test against the front polygon.
        let mut inside = false;
        for i in 0..segments {
            let (a, b) = (front_points[i], front_points[(i + 1) % segments]);
            if (a[1] > c[1]) != (b[1] > c[1]) && c[0] < a[0] + (c[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
                inside = !inside;
            }
        }
        inside
    };
    let mut air_points: Vec<Point2<f64>> = front.iter().map(|&v| Point2::new(x[v][0], x[v][1])).collect();
    let front_spacing = 2.0 * PI * front_radius / segments as f64;
    let size = |r: f64| front_spacing + 0.25 * (r - front_radius);
    let mut r = front_radius + 0.87 * size(front_radius);
    let mut ring = 0;
    while r + 0.5 * size(r) < far_radius {
        let n = ((2.0 * PI * r / size(r)).round() as usize).max(16);
        let offset = if ring % 2 == 0 { 0.5 } else { 0.0 };
        for j in 0..n {
            let a = 2.0 * PI * (j as f64 + offset) / n as f64;
            let p = [r * a.cos(), r * a.sin()];
            let clearance = front_points.iter().map(|&q| length(sub(p, q))).fold(f64::INFINITY, f64::min);
            if !inside_front(p) && clearance > 0.6 * size(r) {
                air_points.push(Point2::new(p[0], p[1]));
            }
        }
        r += 0.87 * size(r);
        ring += 1;
    }
    let far_count = ((2.0 * PI * far_radius / size(far_radius)).round() as usize).max(16);
    let far_start = air_points.len();
    for j in 0..far_count {
        let a = 2.0 * PI * j as f64 / far_count as f64;
        air_points.push(Point2::new(far_radius * a.cos(), far_radius * a.sin()));
    }
    let mut edges: Vec<[usize; 2]> = (0..segments).map(|i| [i, (i + 1) % segments]).collect();
    edges.extend((0..far_count).map(|j| [far_start + j, far_start + (j + 1) % far_count]));
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(air_points.clone(), edges)
        .expect("air CDT");
    // Air point p → mesh vertex (front points are the layer mesh's outer front).
    let mut vertex_of: Vec<usize> = front.clone();
    for (p, point) in air_points.iter().enumerate().skip(segments) {
        vertex_of.push(x.len());
        x.push([point.x, point.y]);
        fixed.push(p >= far_start);
    }
    let mut air = Vec::new();
    for face in cdt.inner_faces() {
        let v = face.vertices().map(|h| vertex_of[h.fix().index()]);
        let c = [(x[v[0]][0] + x[v[1]][0] + x[v[2]][0]) / 3.0, (x[v[0]][1] + x[v[1]][1] + x[v[2]][1]) / 3.0];
        if !inside_front(c) {
            air.push(v);
        }
    }
    for v in air {
        let p = v.map(|w| x[w]);
        triangles.push(v);
        rest.push(p); // reset to the current shape every iteration anyway
    }
    Annulus { x, triangles, rest, fixed, n_layer_triangles, front_level: levels - 1, wall_radius: radius, target_total: target_offset[levels - 1] }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let iterations: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(30);
    let segments: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(600);
    let amplitude: f64 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(0.1);
    let frequency: f64 = args.get(4).and_then(|a| a.parse().ok()).unwrap_or(5.0);
    let eta = 1e-3;
    let clock = Instant::now();
    let mut mesh = build(segments, amplitude, frequency);
    let n = mesh.triangles.len();
    let n_air = n - mesh.n_layer_triangles;
    let air: Vec<usize> = (mesh.n_layer_triangles..n).collect();
    let rest: Vec<_> = mesh.rest.iter().map(|p| rest_inverse_from_points(p).expect("rest shape")).collect();
    let build_time = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let mut problem =
        RigidMappingProblem::<2>::new(&mesh.triangles, rest, vec![1.0; n], mesh.fixed.clone(), SolverOptions::default())
            .expect("problem");
    let symbolic_time = clock.elapsed().as_secs_f64();
    let (nnz, factor_nnz) = problem.system_nnz();
    println!(
        "annulus: {} vertices, {} triangles ({} layer, {} air), {} unknowns, nnz(A) {} (lower), nnz(L) {}",
        mesh.x.len(),
        n,
        mesh.n_layer_triangles,
        n_air,
        problem.n_unknowns(),
        nnz,
        factor_nnz
    );
    println!("mesh build {build_time:.3} s, pattern + symbolic Cholesky {symbolic_time:.3} s, threads {}", rayon::current_num_threads());
    println!(
        "{:>4} {:>12} {:>8} {:>8} {:>9} | {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} | {:>7} {:>6}",
        "it", "energy", "step", "t_max", "min ratio", "driver", "setup", "local", "assem", "factor", "solve", "lsearch", "total", "ratio"
    );
    let mut sums = [0.0f64; 9];
    let mut mins = [f64::INFINITY; 9];
    let mut x = mesh.x.clone();
    for it in 0..iterations {
        let driver_clock = Instant::now();
        // bl-iterate's per-iteration updates: air rest shape = current shape, air weight relative
        // to the layer energy (DESIGN.md Decisions).
        problem.reset_rest_shapes_to_current(&air, &x).expect("air rest shapes");
        let layer_energy = problem.energy_of(&x, 0..mesh.n_layer_triangles);
        let air_weight = eta * layer_energy / n_air as f64;
        for &f in &air {
            problem.set_weight(f, air_weight).expect("weight");
        }
        let driver = driver_clock.elapsed().as_secs_f64();
        let report = problem.iterate(&mut x).expect("iteration");
        let t = report.timings;
        let whole = driver + t.total;
        let ratio = whole / (t.factorization + t.solve);
        println!(
            "{it:>4} {:>12.5e} {:>8.4} {:>8.3} {:>9.2e} | {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4} | {:>7.4} {:>6.2}",
            report.energy_after,
            report.step,
            report.max_step.min(99.0),
            report.worst.min_volume_ratio,
            driver,
            t.setup,
            t.local_step,
            t.assembly,
            t.factorization,
            t.solve,
            t.line_search + t.statistics,
            whole,
            ratio
        );
        for ((s, m), v) in sums.iter_mut().zip(mins.iter_mut()).zip([driver, t.setup, t.local_step, t.assembly, t.factorization, t.solve, t.line_search + t.statistics, whole, ratio]) {
            *s += v;
            *m = m.min(v);
        }
    }
    // On a shared machine the minimum of each phase over the iterations is the least disturbed
    // measurement; their sum is a lower bound of an undisturbed iteration.
    let best_whole: f64 = mins[..7].iter().sum();
    println!(
        "min:  driver {:.4} setup {:.4} local {:.4} assembly {:.4} factorization {:.4} solve {:.4} line search {:.4} | sum {:.4} s, sum / (factorization + solve) = {:.2}",
        mins[0], mins[1], mins[2], mins[3], mins[4], mins[5], mins[6], best_whole, best_whole / (mins[4] + mins[5])
    );
    mesh.x = x;
    let k = iterations.max(1) as f64;
    println!(
        "mean: driver {:.4} setup {:.4} local {:.4} assembly {:.4} factorization {:.4} solve {:.4} line search {:.4} | iteration {:.4} s, iteration / (factorization + solve) = {:.2}",
        sums[0] / k, sums[1] / k, sums[2] / k, sums[3] / k, sums[4] / k, sums[5] / k, sums[6] / k, sums[7] / k,
        (sums[7] / k) / ((sums[4] + sums[5]) / k)
    );
    // Column heights reached (outer front radius − wall radius) relative to the target.
    let ratios: Vec<f64> = (0..segments)
        .map(|i| {
            let p = mesh.x[mesh.front_level * segments + i];
            (p[0].hypot(p[1]) - mesh.wall_radius) / mesh.target_total
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / segments as f64;
    let min = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    println!("total height / target: mean {mean:.3}, min {min:.3} (non-positive triangles: {})", problem.count_non_positive(&mesh.x).0);
}
