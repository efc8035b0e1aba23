//! SLIM local step (Rabinovich et al. 2017, "Scalable Locally Injective Mappings"; paper §4.2.3):
//! per simplex, the closest rotation R and the proxy weights W² = M at the current Jacobian, and
//! from them the simplex's share of the global quadratic
//!   a ‖W (X G − R)‖²_F,  X = [x_0 … x_D] (D × (D + 1)), G = gradient operator ((D + 1) × D),
//! whose Hessian (halved) is the Kronecker product a·(G Gᵀ) ⊗ M — entry ((i, r), (j, s)) is
//! a·K_ij·M_rs with K = G Gᵀ — and whose negative half-gradient at the current X is
//!   −a [M (J − R) Gᵀ]_{r,i}.
//! Each simplex is independent: computed in parallel, written to its own slots (deterministic).

use rayon::prelude::*;

use super::simplex::{edge_matrix, gradient_operator, Dim, Mat, SimplexDim};
use super::symmetric_dirichlet::slim_proxy;
use super::SolverError;

/// Per-simplex terms of the global system, in flat arrays (simplex-major).
#[derive(Debug, Clone, Default)]
pub struct LocalTerms {
    /// a·K = a·G Gᵀ, (D + 1)² entries per simplex, row-major.
    pub stiffness: Vec<f64>,
    /// M = W², D² entries per simplex, row-major.
    pub weight_squared: Vec<f64>,
    /// −a [M (J − R) Gᵀ]_{r,i} at index i·D + r, (D + 1)·D entries per simplex.
    pub rhs: Vec<f64>,
}

impl LocalTerms {
    pub fn resize<const D: usize>(&mut self, n_simplices: usize) {
        self.stiffness.resize(n_simplices * (D + 1) * (D + 1), 0.0);
        self.weight_squared.resize(n_simplices * D * D, 0.0);
        self.rhs.resize(n_simplices * (D + 1) * D, 0.0);
    }
}

/// Runs the local step for every simplex at positions `x`. `simplices` is flat (D + 1 indices
/// per simplex). Fails with the lowest-numbered simplex whose Jacobian is degenerate.
pub fn slim_local_step<const D: usize>(
    x: &[[f64; D]],
    simplices: &[usize],
    rest_inverse: &[Mat<D>],
    weights: &[f64],
    terms: &mut LocalTerms,
) -> Result<(), SolverError>
where
    Dim<D>: SimplexDim<D>,
{
    let n = weights.len();
    terms.resize::<D>(n);
    let failed = terms
        .stiffness
        .par_chunks_mut((D + 1) * (D + 1))
        .zip(terms.weight_squared.par_chunks_mut(D * D))
        .zip(terms.rhs.par_chunks_mut((D + 1) * D))
        .enumerate()
        .filter_map(|(f, ((stiffness, weight_squared), rhs))| {
            let ok = local_terms_of_simplex::<D>(
                x,
                &simplices[f * (D + 1)..(f + 1) * (D + 1)],
                &rest_inverse[f],
                weights[f],
                stiffness,
                weight_squared,
                rhs,
            );
            (!ok).then_some(f)
        })
        .min();
    match failed {
        Some(simplex) => Err(SolverError::DegenerateJacobian { simplex }),
        None => Ok(()),
    }
}

/// Fills one simplex's terms; false when its Jacobian is degenerate.
#[inline]
fn local_terms_of_simplex<const D: usize>(
    x: &[[f64; D]],
    vertices: &[usize],
    rest_inverse: &Mat<D>,
    weight: f64,
    stiffness: &mut [f64],
    weight_squared: &mut [f64],
    rhs: &mut [f64],
) -> bool
where
    Dim<D>: SimplexDim<D>,
{
    if weight == 0.0 {
        stiffness.fill(0.0);
        weight_squared.fill(0.0);
        rhs.fill(0.0);
        return true;
    }
    let jacobian = edge_matrix(x, vertices) * rest_inverse;
    let Some(proxy) = slim_proxy::<D>(&jacobian) else {
        return false;
    };
    // G has D + 1 rows; a fixed-size buffer of the largest supported size avoids allocation.
    let mut g = [[0.0f64; D]; 4];
    gradient_operator(rest_inverse, &mut g[..D + 1]);
    for i in 0..=D {
        for j in 0..=D {
            let mut k = 0.0;
            for c in 0..D {
                k += g[i][c] * g[j][c];
            }
            stiffness[i * (D + 1) + j] = weight * k;
        }
    }
    let m = proxy.weight_squared;
    for r in 0..D {
        for s in 0..D {
            weight_squared[r * D + s] = m[(r, s)];
        }
    }
    let q = m * (jacobian - proxy.rotation);
    for i in 0..=D {
        for r in 0..D {
            let mut value = 0.0;
            for c in 0..D {
                value += q[(r, c)] * g[i][c];
            }
            rhs[i * D + r] = -weight * value;
        }
    }
    true
}
