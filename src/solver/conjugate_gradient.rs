//! Preconditioned conjugate gradient (Hestenes & Stiefel 1952; Saad, "Iterative Methods for Sparse
//! Linear Systems", 2003, Algorithm 9.1) on the SPD block system A d = b of the global step
//! ([`super::block_system`]), for systems too large to factorise (3D layers).
//!
//! From a start d_0, with r_0 = b − A d_0, z_0 = P⁻¹ r_0, p_0 = z_0:
//!   α_k = (r_k·z_k) / (p_k·A p_k),  d_{k+1} = d_k + α_k p_k,  r_{k+1} = r_k − α_k A p_k,
//!   z_{k+1} = P⁻¹ r_{k+1},  β_k = (r_{k+1}·z_{k+1}) / (r_k·z_k),  p_{k+1} = z_{k+1} + β_k p_k,
//! until ‖r_k‖ ≤ τ‖b‖ (τ = the relative tolerance) or the iteration limit.
//!
//! Why a loose τ suffices: the global step only needs a descent direction of the energy, since the
//! flip-free line search follows. Every CG iterate lowers the quadratic model
//! q(d) = ½ dᵀA d − bᵀd (CG minimises it over growing Krylov spaces), and b is the negative
//! gradient of the energy at the current positions (SLIM's proxy matches the energy's gradient
//! there), so q(d) < 0 = q(0) gives bᵀd > ½ dᵀA d > 0: a descent direction.
//!
//! Warm start: d_0 = the previous iteration's solution (successive SLIM directions are close); it
//! is replaced by d_0 = 0 when q(d_0) ≥ 0, which keeps the descent argument (q(d_0) is read off
//! the first residual: q(d_0) = −½ d_0·(b + r_0), no extra product).
//!
//! Breakdown (p·A p ≤ 0 or r·z ≤ 0, which exact arithmetic on an SPD system with an SPD
//! preconditioner excludes) stops at the last iterate, which still lowers q.
//!
//! Deterministic: every dot product is a fixed-chunk sum ([`super::parallel`]), so the result does
//! not depend on the thread count.

use rayon::prelude::*;

use super::block_system::BlockSystem;
use super::parallel::{deterministic_sum, CHUNK};

/// z = P⁻¹ r for an SPD approximation P of the system matrix.
pub trait Preconditioner<const D: usize>: Sync {
    fn apply(&self, r: &[[f64; D]], z: &mut [[f64; D]]);
}

/// Stopping rule of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgSettings {
    /// τ: stop at ‖r‖ ≤ τ‖b‖.
    pub relative_tolerance: f64,
    pub max_iterations: usize,
}

/// What one solve did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CgOutcome {
    pub iterations: usize,
    /// ‖r‖/‖b‖ at the returned solution (0 when b = 0).
    pub relative_residual: f64,
    /// The start was the previous solution (false: it was 0).
    pub warm_started: bool,
}

/// The work vectors of the solve (kept between iterations to avoid reallocation).
#[derive(Debug, Default)]
pub struct CgWorkspace<const D: usize> {
    r: Vec<[f64; D]>,
    z: Vec<[f64; D]>,
    p: Vec<[f64; D]>,
    q: Vec<[f64; D]>,
}

fn dot<const D: usize>(a: &[[f64; D]], b: &[[f64; D]]) -> f64 {
    deterministic_sum(a.len(), |k| (0..D).map(|r| a[k][r] * b[k][r]).sum::<f64>())
}

/// Solves A d = b (A and b of `system`) from the start `d` (the previous solution, or zeros),
/// overwriting `d`.
pub fn conjugate_gradient<const D: usize, P: Preconditioner<D>>(
    system: &BlockSystem<D>,
    preconditioner: &P,
    settings: CgSettings,
    d: &mut [[f64; D]],
    work: &mut CgWorkspace<D>,
) -> CgOutcome {
    let n = system.n_rows();
    let b = system.rhs();
    for v in [&mut work.r, &mut work.z, &mut work.p, &mut work.q] {
        v.resize(n, [0.0; D]);
    }
    let b_norm = dot(b, b).sqrt();
    if n == 0 || b_norm == 0.0 || !b_norm.is_finite() {
        d.fill([0.0; D]);
        return CgOutcome::default();
    }
    // r = b − A d; q(d) = −½ d·(b + r) ≥ 0 → start from 0
    system.multiply(d, &mut work.r);
    work.r.par_iter_mut().zip(b.par_iter()).for_each(|(r, b)| {
        for k in 0..D {
            r[k] = b[k] - r[k];
        }
    });
    let model = -0.5 * deterministic_sum(n, |k| (0..D).map(|r| d[k][r] * (b[k][r] + work.r[k][r])).sum::<f64>());
    let mut warm_started = true;
    if !(model < 0.0) {
        warm_started = false;
        d.fill([0.0; D]);
        work.r.copy_from_slice(b);
    }
    let mut residual = dot(&work.r, &work.r).sqrt();
    let target = settings.relative_tolerance * b_norm;
    let mut iterations = 0;
    if residual > target {
        preconditioner.apply(&work.r, &mut work.z);
        work.p.copy_from_slice(&work.z);
        let mut rz = dot(&work.r, &work.z);
        while iterations < settings.max_iterations && rz > 0.0 && rz.is_finite() {
            system.multiply(&work.p, &mut work.q);
            let pq = dot(&work.p, &work.q);
            if !(pq > 0.0) || !pq.is_finite() {
                break;
            }
            let alpha = rz / pq;
            let (p, q) = (&work.p, &work.q);
            d.par_chunks_mut(CHUNK)
                .zip(work.r.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(chunk, (d, r))| {
                    let first = chunk * CHUNK;
                    for (k, (d, r)) in d.iter_mut().zip(r.iter_mut()).enumerate() {
                        for c in 0..D {
                            d[c] += alpha * p[first + k][c];
                            r[c] -= alpha * q[first + k][c];
                        }
                    }
                });
            iterations += 1;
            residual = dot(&work.r, &work.r).sqrt();
            if residual <= target {
                break;
            }
            preconditioner.apply(&work.r, &mut work.z);
            let rz_next = dot(&work.r, &work.z);
            let beta = rz_next / rz;
            rz = rz_next;
            work.p.par_iter_mut().zip(work.z.par_iter()).for_each(|(p, z)| {
                for c in 0..D {
                    p[c] = z[c] + beta * p[c];
                }
            });
        }
    }
    CgOutcome { iterations, relative_residual: residual / b_norm, warm_started }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::global_step::GlobalSystem;
    use crate::solver::line_preconditioner::LinePreconditioner;
    use crate::solver::slim_local_step::slim_local_step;
    use crate::solver::rigid_mapping::rest_inverse_from_points;

    /// A 2-layer prism strip over 3 × 2 triangles in 3D, bottom fixed, perturbed rest shapes: a
    /// small SPD system with the layered pattern.
    fn small_problem() -> (Vec<[f64; 3]>, Vec<usize>, Vec<crate::solver::Mat<3>>, Vec<f64>, Vec<bool>, Vec<Vec<usize>>) {
        let (nx, ny, layers) = (4usize, 3usize, 3usize);
        let id = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
        let mut x = Vec::new();
        for k in 0..=layers {
            for j in 0..ny {
                for i in 0..nx {
                    let wobble = 0.03 * ((i * 7 + j * 3 + k * 5) % 5) as f64;
                    x.push([i as f64 + wobble, j as f64 - wobble, 0.1 * k as f64 + 0.2 * wobble]);
                }
            }
        }
        let mut tets = Vec::new();
        let mut rest = Vec::new();
        for k in 0..layers {
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    for [a, b, c] in [[(i, j), (i + 1, j), (i + 1, j + 1)], [(i, j), (i + 1, j + 1), (i, j + 1)]] {
                        let bottom = [id(a.0, a.1, k), id(b.0, b.1, k), id(c.0, c.1, k)];
                        let top = bottom.map(|v| v + nx * ny);
                        for t in [[bottom[0], bottom[1], bottom[2], top[0]], [bottom[1], bottom[2], top[0], top[1]], [bottom[2], top[0], top[1], top[2]]] {
                            let p = t.map(|v| x[v]);
                            let t = if <crate::solver::Dim<3> as crate::solver::SimplexDim<3>>::exact_orientation(&p) > 0.0 { t } else { [t[1], t[0], t[2], t[3]] };
                            let target: Vec<[f64; 3]> = t.iter().map(|&v| [x[v][0], x[v][1], x[v][2] * 3.0]).collect();
                            tets.extend_from_slice(&t);
                            rest.push(rest_inverse_from_points(&target).unwrap());
                        }
                    }
                }
            }
        }
        let weights = vec![1.0; rest.len()];
        let fixed: Vec<bool> = (0..x.len()).map(|v| v < nx * ny).collect();
        let lines: Vec<Vec<usize>> = (0..nx * ny).map(|c| (0..=layers).map(|k| c + k * nx * ny).collect()).collect();
        (x, tets, rest, weights, fixed, lines)
    }

    #[test]
    fn pcg_reaches_the_tolerance_and_matches_the_direct_solve() {
        let (x, tets, rest, weights, fixed, lines) = small_problem();
        let mut terms = Default::default();
        slim_local_step::<3>(&x, &tets, &rest, &weights, &mut terms).unwrap();
        let mut direct = GlobalSystem::<3>::new(&tets, &fixed).unwrap();
        direct.assemble(&terms, 1e-8);
        direct.factorize().unwrap();
        let mut exact = vec![[0.0; 3]; x.len()];
        direct.solve(&mut exact).unwrap();
        let scale = exact.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
        assert!(scale > 0.0);

        for with_lines in [false, true] {
            let mut system = BlockSystem::<3>::new(&tets, &fixed, if with_lines { &lines } else { &[] }).unwrap();
            system.assemble(&terms, 1e-8);
            let preconditioner = if with_lines {
                LinePreconditioner::lines(&system)
            } else {
                LinePreconditioner::block_jacobi(&system)
            };
            for tolerance in [1e-4, 1e-10] {
                let settings = CgSettings { relative_tolerance: tolerance, max_iterations: 1000 };
                let mut d = vec![[0.0; 3]; system.n_rows()];
                let outcome = conjugate_gradient(&system, &preconditioner, settings, &mut d, &mut CgWorkspace::default());
                assert!(outcome.relative_residual <= tolerance, "{outcome:?}");
                // the residual is the true one
                let mut ad = vec![[0.0; 3]; d.len()];
                system.multiply(&d, &mut ad);
                let (mut r2, mut b2) = (0.0, 0.0);
                for (a, b) in ad.iter().zip(system.rhs()) {
                    for c in 0..3 {
                        r2 += (b[c] - a[c]).powi(2);
                        b2 += b[c] * b[c];
                    }
                }
                assert!((r2 / b2).sqrt() <= tolerance * (1.0 + 1e-6));
                let mut direction = vec![[0.0; 3]; x.len()];
                system.scatter(&d, &mut direction);
                let error = direction.iter().flatten().zip(exact.iter().flatten()).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
                if tolerance == 1e-10 {
                    assert!(error <= 1e-7 * scale, "lines {with_lines}: error {error:e} of {scale:e}");
                }
                // warm start from the solution: no iteration needed
                let again = conjugate_gradient(&system, &preconditioner, settings, &mut d, &mut CgWorkspace::default());
                assert!(again.warm_started && again.iterations <= 1, "{again:?}");
            }
        }
    }

    #[test]
    fn a_warm_start_that_raises_the_model_is_replaced_by_zero() {
        let (x, tets, rest, weights, fixed, _) = small_problem();
        let mut terms = Default::default();
        slim_local_step::<3>(&x, &tets, &rest, &weights, &mut terms).unwrap();
        let mut system = BlockSystem::<3>::new(&tets, &fixed, &[]).unwrap();
        system.assemble(&terms, 1e-8);
        let preconditioner = LinePreconditioner::block_jacobi(&system);
        // minus the right-hand side, scaled: q(d) = ½dᵀAd + bᵀb·s > 0
        let mut d: Vec<[f64; 3]> = system.rhs().iter().map(|b| b.map(|v| -100.0 * v)).collect();
        let settings = CgSettings { relative_tolerance: 1e-6, max_iterations: 500 };
        let outcome = conjugate_gradient(&system, &preconditioner, settings, &mut d, &mut CgWorkspace::default());
        assert!(!outcome.warm_started);
        assert!(outcome.relative_residual <= 1e-6);
    }
}
