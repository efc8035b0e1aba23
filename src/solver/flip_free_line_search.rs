//! Flip-free line search (Smith & Schaefer 2015, "Bijective parameterization with free
//! boundaries", §3.2; paper §4.3).
//!
//! Along x(t) = x + t·d the signed area (2D) of a simplex is a quadratic in t and its volume (3D)
//! a cubic; the smallest positive root over all simplices, t_max, bounds the feasible step. The
//! search starts at min(1, 0.8·t_max), backtracks (Armijo) on the total energy, and confirms the
//! candidate with exact orientation predicates on every simplex, halving again if any is not
//! strictly positive. An accepted step therefore always leaves every simplex strictly positive;
//! when no step is accepted the positions stay where they were.

use rayon::prelude::*;

use super::parallel::{deterministic_fold, deterministic_sum};
use super::simplex::{edge_matrix, edge_matrix_of_points, Dim, Mat, SimplexDim};
use super::symmetric_dirichlet::{energy, gradient};

/// Default start of the search as a fraction of t_max (Smith & Schaefer 2015).
pub const FRACTION_OF_MAX_STEP: f64 = 0.8;
/// Armijo sufficient-decrease constant.
pub const ARMIJO_C1: f64 = 1e-4;
/// Halvings before the step is abandoned (2⁻⁴⁰ ≈ 1e-12 of the first trial).
pub const MAX_HALVINGS: usize = 40;

/// Smallest root t > 0 of c0 + c1 t + c2 t² + c3 t³ given c0 > 0, +∞ when there is none.
pub fn smallest_positive_root(c: [f64; 4]) -> f64 {
    smallest_positive_root_below(c, f64::INFINITY)
}

/// Cubic roots beyond this are not searched for by the line search (it starts at
/// min(1, 0.8·t_max), so only roots below 1.25 change its step): in 3D, t_max is reported as +∞
/// when no tetrahedron degenerates for t ≤ 4. Quadratics (2D) are solved exactly at any range.
pub const CUBIC_ROOT_LIMIT: f64 = 4.0;

/// Smallest root in (0, limit] (+∞ when none); quadratics are always solved in full.
pub fn smallest_positive_root_below(c: [f64; 4], limit: f64) -> f64 {
    if c[3] == 0.0 {
        return smallest_positive_root_quadratic(c[0], c[1], c[2]);
    }
    smallest_positive_root_cubic(c, limit)
}

/// Stable quadratic formula (no cancellation): q = −(b + sign(b)·√disc)/2, roots q/a and c/q.
/// Degrades gracefully to the linear case as a → 0 (then c/q = −c/b).
pub fn smallest_positive_root_quadratic(c0: f64, c1: f64, c2: f64) -> f64 {
    let (a, b, c) = (c2, c1, c0);
    let mut best = f64::INFINITY;
    let mut consider = |t: f64| {
        if t > 0.0 && t < best {
            best = t;
        }
    };
    if a == 0.0 {
        if b != 0.0 {
            consider(-c / b);
        }
        return best;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return best;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q != 0.0 {
        consider(c / q);
        consider(q / a);
    } else {
        // b = 0 and disc = 0 ⇒ c = 0, excluded by c0 > 0; kept for completeness.
        consider((-c / a).max(0.0).sqrt());
    }
    best
}

#[inline]
fn cubic(c: &[f64; 4], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * c[3]))
}

/// Bisection on the bit patterns of non-negative doubles (monotone in the value): reaches adjacent
/// floats in at most 64 steps whatever the bracket's width. p(lo) > 0 ≥ p(hi); returns the first
/// float where p ≤ 0.
fn bisect_root(c: &[f64; 4], mut lo: f64, mut hi: f64) -> f64 {
    while hi.to_bits() - lo.to_bits() > 1 {
        let mid = f64::from_bits(lo.to_bits() + (hi.to_bits() - lo.to_bits()) / 2);
        if cubic(c, mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The cubic is monotone between its critical points (roots of 3c3 t² + 2c2 t + c1, found with
/// the stable formula); the first interval on which it changes sign holds the root, found by
/// bisection. Beyond the last critical point it has a root only if it tends to −∞; the Cauchy
/// bound 1 + max|cᵢ/c3| brackets it. Only (0, limit] is searched.
fn smallest_positive_root_cubic(c: [f64; 4], limit: f64) -> f64 {
    let (mut critical, count) = critical_points(3.0 * c[3], 2.0 * c[2], c[1]);
    let critical = &mut critical[..count];
    critical.sort_by(f64::total_cmp);
    let mut start = 0.0;
    for &t in critical.iter().filter(|&&t| t > 0.0 && t.is_finite()) {
        if t > limit {
            break;
        }
        if cubic(&c, t) <= 0.0 {
            return bisect_root(&c, start, t);
        }
        start = t;
    }
    if limit.is_finite() {
        return if cubic(&c, limit) <= 0.0 { bisect_root(&c, start, limit) } else { f64::INFINITY };
    }
    if c[3] < 0.0 {
        let bound = 1.0 + (c[0] / c[3]).abs().max((c[1] / c[3]).abs()).max((c[2] / c[3]).abs());
        let mut hi = bound.max(start);
        // Guard against rounding in the bound: enlarge until the sign is negative.
        while cubic(&c, hi) > 0.0 && hi < f64::MAX / 4.0 {
            hi *= 2.0;
        }
        if cubic(&c, hi) <= 0.0 {
            return bisect_root(&c, start, hi);
        }
    }
    f64::INFINITY
}

/// Real roots of a t² + b t + c (stable formula), any degree ≤ 2: (roots, how many).
fn critical_points(a: f64, b: f64, c: f64) -> ([f64; 2], usize) {
    if a == 0.0 {
        return if b != 0.0 { ([-c / b, 0.0], 1) } else { ([0.0; 2], 0) };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return ([0.0; 2], 0);
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return ([0.0; 2], 1);
    }
    ([q / a, c / q], 2)
}

/// t_max: the smallest positive step at which some simplex's volume vanishes along x + t·d
/// (+∞ when none does). Min-reductions are exact, hence deterministic.
pub fn max_feasible_step<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    simplices: &[usize],
) -> f64
where
    Dim<D>: SimplexDim<D>,
{
    blocking_simplex(x, direction, simplices).0
}

/// t_max and the simplex that sets it (the lowest index among ties; None when t_max = +∞).
pub fn blocking_simplex<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    simplices: &[usize],
) -> (f64, Option<usize>)
where
    Dim<D>: SimplexDim<D>,
{
    let (t, f) = simplices
        .par_chunks(D + 1)
        .enumerate()
        .map(|(f, vertices)| {
            let edges = edge_matrix(x, vertices);
            let delta = edge_matrix(direction, vertices);
            let polynomial = <Dim<D>>::determinant_polynomial(&edges, &delta);
            (smallest_positive_root_below(polynomial, CUBIC_ROOT_LIMIT), f)
        })
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| if b.0 < a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a },
        );
    (t, t.is_finite().then_some(f))
}

/// Number of simplices whose exact orientation is not strictly positive, and the first of them.
pub fn count_non_positive<const D: usize>(
    x: &[[f64; D]],
    simplices: &[usize],
) -> (usize, Option<usize>)
where
    Dim<D>: SimplexDim<D>,
{
    let is_bad = |vertices: &[usize]| {
        let mut points = [[0.0f64; D]; 4];
        for (p, &v) in points.iter_mut().zip(vertices) {
            *p = x[v];
        }
        !(<Dim<D>>::exact_orientation(&points[..D + 1]) > 0.0)
    };
    let count = simplices.par_chunks(D + 1).filter(|v| is_bad(v)).count();
    let first = if count > 0 {
        simplices.par_chunks(D + 1).position_first(|v| is_bad(v))
    } else {
        None
    };
    (count, first)
}

/// Total energy Σ a_f D_SDE(J_f) (+∞ if any weighted simplex is non-positive), deterministic.
pub fn total_energy<const D: usize>(
    x: &[[f64; D]],
    simplices: &[usize],
    rest_inverse: &[Mat<D>],
    weights: &[f64],
) -> f64
where
    Dim<D>: SimplexDim<D>,
{
    weighted_sum::<D>(simplices, weights, |f, vertices| {
        let j = edge_matrix(x, vertices) * rest_inverse[f];
        energy::<D>(&j)
    })
}

/// dE/dt at t = 0 along d: Σ a_f ⟨∂D/∂J (J_f), Δ_f T_f⁻¹⟩ (for the Armijo test).
pub fn directional_derivative<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    simplices: &[usize],
    rest_inverse: &[Mat<D>],
    weights: &[f64],
) -> f64
where
    Dim<D>: SimplexDim<D>,
{
    weighted_sum::<D>(simplices, weights, |f, vertices| {
        let j = edge_matrix(x, vertices) * rest_inverse[f];
        let dj = edge_matrix(direction, vertices) * rest_inverse[f];
        gradient::<D>(&j).dot(&dj)
    })
}

/// Σ_f a_f · term(f, vertices of f) over the simplices of nonzero weight a_f, summed in a fixed
/// order whatever the number of threads.
fn weighted_sum<const D: usize>(
    simplices: &[usize],
    weights: &[f64],
    term: impl Fn(usize, &[usize]) -> f64 + Sync,
) -> f64 {
    deterministic_sum(weights.len(), |f| {
        let a = weights[f];
        if a == 0.0 {
            return 0.0;
        }
        a * term(f, &simplices[f * (D + 1)..(f + 1) * (D + 1)])
    })
}

/// The positions of simplex `vertices` at x + t·d, exactly as [`apply_step`] writes them.
#[inline]
fn stepped_points<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    step: f64,
    vertices: &[usize],
) -> [[f64; D]; 4] {
    let mut points = [[0.0f64; D]; 4];
    for (p, &v) in points.iter_mut().zip(vertices) {
        for r in 0..D {
            p[r] = x[v][r] + step * direction[v][r];
        }
    }
    points
}

/// x ← x + t·d (the same floating-point operations as [`stepped_points`]).
fn apply_step<const D: usize>(x: &mut [[f64; D]], direction: &[[f64; D]], step: f64) {
    x.par_iter_mut().zip(direction.par_iter()).for_each(|(p, d)| {
        for r in 0..D {
            p[r] += step * d[r];
        }
    });
}

/// The worst simplex of a set of positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstSimplex {
    /// Simplex with the smallest det J = current volume / rest volume.
    pub min_volume_ratio_simplex: usize,
    pub min_volume_ratio: f64,
    /// Simplex with the largest weighted energy a_f D_SDE(J_f).
    pub max_energy_simplex: usize,
    pub max_energy: f64,
}

impl WorstSimplex {
    pub const NONE: WorstSimplex = WorstSimplex {
        min_volume_ratio_simplex: usize::MAX,
        min_volume_ratio: f64::INFINITY,
        max_energy_simplex: usize::MAX,
        max_energy: f64::NEG_INFINITY,
    };

    /// Includes simplex `f` with volume ratio `ratio` and weighted energy `energy`; ties go to
    /// the lower index, so the result does not depend on the order of inclusion.
    #[inline]
    pub fn include(mut self, f: usize, ratio: f64, energy: f64) -> Self {
        if ratio < self.min_volume_ratio || (ratio == self.min_volume_ratio && f < self.min_volume_ratio_simplex) {
            self.min_volume_ratio = ratio;
            self.min_volume_ratio_simplex = f;
        }
        if energy > self.max_energy || (energy == self.max_energy && f < self.max_energy_simplex) {
            self.max_energy = energy;
            self.max_energy_simplex = f;
        }
        self
    }

    pub fn merge(self, other: WorstSimplex) -> Self {
        self.include(other.min_volume_ratio_simplex, other.min_volume_ratio, f64::NEG_INFINITY)
            .include(other.max_energy_simplex, f64::INFINITY, other.max_energy)
    }
}

/// Total energy at x + t·d (+∞ if a weighted simplex is non-positive) and the worst simplex
/// there, in one deterministic pass.
pub fn energy_along<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    step: f64,
    simplices: &[usize],
    rest_inverse: &[Mat<D>],
    weights: &[f64],
) -> (f64, WorstSimplex)
where
    Dim<D>: SimplexDim<D>,
{
    deterministic_fold(
        weights.len(),
        || (0.0, WorstSimplex::NONE),
        |(sum, worst), f| {
            let points = stepped_points(x, direction, step, &simplices[f * (D + 1)..(f + 1) * (D + 1)]);
            let j = edge_matrix_of_points(&points[..D + 1]) * rest_inverse[f];
            let a = weights[f];
            let e = if a == 0.0 { 0.0 } else { a * energy::<D>(&j) };
            (sum + e, worst.include(f, <Dim<D>>::determinant(&j), e))
        },
        |(s1, w1), (s2, w2)| (s1 + s2, w1.merge(w2)),
    )
}

/// Exact count of non-positive simplices at x + t·d.
fn count_non_positive_along<const D: usize>(
    x: &[[f64; D]],
    direction: &[[f64; D]],
    step: f64,
    simplices: &[usize],
) -> usize
where
    Dim<D>: SimplexDim<D>,
{
    simplices
        .par_chunks(D + 1)
        .filter(|vertices| {
            let points = stepped_points(x, direction, step, vertices);
            !(<Dim<D>>::exact_orientation(&points[..D + 1]) > 0.0)
        })
        .count()
}

/// What the line search did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSearchOutcome {
    /// Accepted step (0 when none was accepted and x is unchanged).
    pub step: f64,
    /// Smallest positive root over all simplices (+∞ when the direction inverts nothing).
    pub max_step: f64,
    /// The simplex whose root is t_max.
    pub max_step_simplex: Option<usize>,
    /// Total energy at the accepted positions.
    pub energy: f64,
    /// Directional derivative at t = 0.
    pub slope: f64,
    /// Halvings performed (energy or exact-orientation rejections).
    pub halvings: usize,
    /// Candidates rejected by the exact orientation check although their energy was finite.
    pub exact_rejections: usize,
    /// Non-positive simplices (exact) at the accepted positions: 0 by construction, counted by
    /// the check that accepted them (the positions are bit-identical to the ones checked).
    pub non_positive: usize,
    /// The worst simplex at the accepted positions (None when no step was accepted).
    pub worst: Option<WorstSimplex>,
}

/// Finds a step along `direction`, moves `x` there, and returns what happened. `energy_at_x` is
/// the total energy at `x`; the search starts at min(1, `max_step_fraction`·t_max).
pub fn flip_free_line_search<const D: usize>(
    x: &mut [[f64; D]],
    direction: &[[f64; D]],
    simplices: &[usize],
    rest_inverse: &[Mat<D>],
    weights: &[f64],
    energy_at_x: f64,
    max_step_fraction: f64,
) -> LineSearchOutcome
where
    Dim<D>: SimplexDim<D>,
{
    let ((max_step, max_step_simplex), slope) = rayon::join(
        || blocking_simplex(x, direction, simplices),
        || directional_derivative(x, direction, simplices, rest_inverse, weights),
    );
    let mut step = if max_step.is_finite() { (max_step_fraction * max_step).min(1.0) } else { 1.0 };
    let mut outcome = LineSearchOutcome {
        step: 0.0,
        max_step,
        max_step_simplex,
        energy: energy_at_x,
        slope,
        halvings: 0,
        exact_rejections: 0,
        non_positive: 0,
        worst: None,
    };
    for _ in 0..=MAX_HALVINGS {
        let (trial_energy, worst) = energy_along(x, direction, step, simplices, rest_inverse, weights);
        let sufficient = if slope < 0.0 {
            trial_energy <= energy_at_x + ARMIJO_C1 * step * slope
        } else {
            trial_energy <= energy_at_x
        };
        if trial_energy.is_finite() && sufficient {
            let bad = count_non_positive_along(x, direction, step, simplices);
            if bad == 0 {
                apply_step(x, direction, step);
                outcome.step = step;
                outcome.energy = trial_energy;
                outcome.worst = Some(worst);
                return outcome;
            }
            outcome.exact_rejections += 1;
        }
        step *= 0.5;
        outcome.halvings += 1;
    }
    outcome
}
