//! 3D benchmark of the rigid-mapping solver (not a test): a stack of thin prisms over a wavy
//! triangulated square (each prism split into its 18 tetrahedra = 3 per diagonal choice), bottom
//! fixed, targets 100 × the initial heights. Prints the per-iteration split and the ratio of a
//! whole iteration to one numeric factorisation + solve.
//!
//! cargo run --release --example bench_solver_3d [-- ITERATIONS [N [LAYERS [SOLVER]]]]
//! (SOLVER: auto (default), direct or pcg)

use std::time::Instant;

use blmesh::solver::rigid_mapping::rest_inverse_from_points;
use blmesh::solver::{Dim, LinearSolver, RigidMappingProblem, SimplexDim, SolverOptions};

/// The 18 tetrahedra of a prism (bottom 0, 1, 2 counter-clockwise from above; top 3, 4, 5),
/// oriented positively on the reference prism.
fn prism_tets() -> Vec<[usize; 4]> {
    let orders = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]];
    let reference = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
    let mut tets = Vec::new();
    for [i, j, k] in orders {
        for mut t in [[i, j, k, i + 3], [j, k, i + 3, j + 3], [k, i + 3, j + 3, k + 3]] {
            if <Dim<3>>::exact_orientation(&t.map(|v| reference[v])) < 0.0 {
                t.swap(0, 1);
            }
            tets.push(t);
        }
    }
    tets
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let iterations: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(15);
    let n: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(20);
    let layers: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(10);
    let linear_solver = match args.get(4).map(String::as_str) {
        Some("direct") => LinearSolver::Direct,
        Some("pcg") => LinearSolver::ConjugateGradient,
        _ => LinearSolver::Automatic,
    };
    let options = SolverOptions { linear_solver, ..SolverOptions::default() };
    let (w, h0) = (1.0 / n as f64, 0.0005);
    let height = |i: usize, j: usize| 0.05 * ((i as f64 * w * 6.0).sin() + (j as f64 * w * 4.0).cos());
    let base_id = |i: usize, j: usize| j * (n + 1) + i;
    let n_base = (n + 1) * (n + 1);
    let mut base_triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (base_id(i, j), base_id(i + 1, j), base_id(i + 1, j + 1), base_id(i, j + 1));
            base_triangles.push([a, b, c]);
            base_triangles.push([a, c, d]);
        }
    }
    let mut x = Vec::new();
    for k in 0..=layers {
        for j in 0..=n {
            for i in 0..=n {
                x.push([i as f64 * w, j as f64 * w, height(i, j) + k as f64 * h0]);
            }
        }
    }
    let split = prism_tets();
    let mut tets = Vec::new();
    let mut rest = Vec::new();
    for k in 0..layers {
        let target_h = 100.0 * h0 * 1.1f64.powi(k as i32);
        for tri in &base_triangles {
            let prism: Vec<usize> = tri.iter().map(|&v| v + k * n_base).chain(tri.iter().map(|&v| v + (k + 1) * n_base)).collect();
            let target: Vec<[f64; 3]> = tri
                .iter()
                .map(|&v| [x[v][0], x[v][1], 0.0])
                .chain(tri.iter().map(|&v| [x[v][0], x[v][1], target_h]))
                .collect();
            for t in &split {
                tets.push(t.map(|l| prism[l]));
                rest.push(rest_inverse_from_points(&t.map(|l| target[l])).expect("rest"));
            }
        }
    }
    let fixed: Vec<bool> = (0..x.len()).map(|v| v < n_base).collect();
    let lines: Vec<Vec<usize>> = (0..n_base).map(|v| (0..=layers).map(|k| v + k * n_base).collect()).collect();
    let clock = Instant::now();
    let mut problem =
        RigidMappingProblem::<3>::with_vertex_lines(&tets, rest, vec![1.0; tets.len()], fixed, &lines, options).expect("problem");
    let symbolic = clock.elapsed().as_secs_f64();
    let (nnz, factor_nnz) = problem.system_nnz();
    println!(
        "prism stack: {} vertices, {} tets, {} unknowns, nnz(A) {nnz} (lower), nnz(L) {factor_nnz}; pattern + symbolic {symbolic:.3} s; {}",
        x.len(),
        tets.len(),
        problem.n_unknowns(),
        if problem.solves_directly() { "direct" } else { "pcg" }
    );
    let mut sums = [0.0f64; 7];
    let mut mins = [f64::INFINITY; 7];
    for it in 0..iterations {
        let r = problem.iterate(&mut x).expect("iteration");
        let t = r.timings;
        // factorisation + solve, or preconditioner + CG
        let (factor, solve) = (t.factorization + t.preconditioner, t.solve + t.conjugate_gradient);
        let phases = [t.setup, t.local_step, t.assembly, factor, solve, t.line_search + t.statistics, t.total];
        println!(
            "{it:>3} E {:.5e} step {:.4} t_max {:>8.3} min ratio {:.2e} | local {:.4} assembly {:.4} factor {:.4} solve {:.4} line search {:.4} | total {:.4} ratio {:.2}",
            r.energy_after, r.step, r.max_step.min(999.0), r.worst.min_volume_ratio, t.local_step, t.assembly, factor, solve,
            t.line_search + t.statistics, t.total, t.total / (factor + solve)
        );
        for ((s, m), v) in sums.iter_mut().zip(mins.iter_mut()).zip(phases) {
            *s += v;
            *m = m.min(v);
        }
    }
    let k = iterations.max(1) as f64;
    println!(
        "mean: local {:.4} assembly {:.4} factorization {:.4} solve {:.4} line search {:.4} | iteration {:.4} s = {:.2} × (factorization + solve)",
        sums[1] / k, sums[2] / k, sums[3] / k, sums[4] / k, sums[5] / k, sums[6] / k, sums[6] / (sums[3] + sums[4])
    );
    let best: f64 = mins[..6].iter().sum();
    println!("min:  local {:.4} assembly {:.4} factorization {:.4} solve {:.4} line search {:.4} | sum {best:.4} s = {:.2} × (factorization + solve)",
        mins[1], mins[2], mins[3], mins[4], mins[5], best / (mins[3] + mins[4]));
    let top = (0..n_base).map(|v| x[layers * n_base + v][2] - x[v][2]).sum::<f64>() / n_base as f64;
    let target: f64 = (0..layers).map(|k| 100.0 * h0 * 1.1f64.powi(k as i32)).sum();
    println!("stack height / target: {:.3}; non-positive tets: {}", top / target, problem.count_non_positive(&x).0);
}
