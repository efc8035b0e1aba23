//! The rigid-mapping solver (paper §4): minimise Σ_f a_f · D_SDE(J_f) over the free vertices, with
//! J_f = Ds_f · T_f⁻¹, subject to every simplex keeping a strictly positive signed area/volume,
//! by SLIM local/global iterations with a flip-free line search.
//!
//! Generic over the simplex: triangles (`D = 2`) and tetrahedra (`D = 3`). The problem knows
//! nothing about files or layers: vertices, simplices (D + 1 vertex indices), a rest shape and a
//! weight per simplex, and a fixed-vertex mask.
//!
//! One algorithm per file:
//! - [`simplex`]: dimension-specific geometry (edge matrices, polar rotation, volume polynomial,
//!   exact orientation);
//! - [`symmetric_dirichlet`]: the energy, its gradient and the SLIM proxy weights;
//! - [`slim_local_step`]: per-simplex rotations, weights and local systems (rayon);
//! - [`global_step`]: fixed-pattern assembly and the faer sparse Cholesky (symbolic once);
//! - [`block_system`]: the same system in D × D blocks, with its symmetric product, for PCG;
//! - [`conjugate_gradient`]: preconditioned CG, warm-started, to a loose relative residual;
//! - [`line_preconditioner`]: block-tridiagonal solves along the layer columns (block Jacobi
//!   elsewhere), PCG's preconditioner;
//! - [`flip_free_line_search`]: largest feasible step (Smith & Schaefer 2015), Armijo
//!   backtracking, exact confirmation;
//! - [`rigid_mapping`]: the iteration driver and the convergence test.

pub mod block_system;
pub mod conjugate_gradient;
pub mod flip_free_line_search;
pub mod global_step;
pub mod line_preconditioner;
pub mod parallel;
pub mod rigid_mapping;
pub mod simplex;
pub mod slim_local_step;
pub mod symmetric_dirichlet;

pub use rigid_mapping::{
    ConvergenceMonitor, IterationReport, IterationTimings, LinearSolver, Preconditioning,
    RigidMappingProblem, SolverOptions, WorstSimplex,
};
pub use simplex::{Dim, Mat, SimplexDim};

use std::fmt;

/// Everything that can go wrong in the solver. Bad input is reported, never a panic.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverError {
    /// Inconsistent or out-of-range input (one-line explanation).
    InvalidInput(String),
    /// A rest shape with non-positive or non-finite volume.
    DegenerateRestShape { simplex: usize },
    /// The positions handed to `iterate` already contain non-positive simplices.
    NonPositiveInput { first_simplex: usize, count: usize },
    /// The SVD/polar decomposition of a Jacobian broke down (det J ≤ 0 in floating point).
    DegenerateJacobian { simplex: usize },
    /// The sparse Cholesky factorisation failed (the system is not numerically SPD).
    Factorization(String),
    /// The conjugate gradient produced a non-finite solution.
    ConjugateGradient(String),
    /// The guarantee was violated: simplices with non-positive volume after an accepted step.
    /// Must never happen; reported instead of returning a mesh.
    PositivityViolated { count: usize },
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolverError::InvalidInput(message) => write!(f, "invalid solver input: {message}"),
            SolverError::DegenerateRestShape { simplex } => {
                write!(f, "rest shape of simplex {simplex} has non-positive or non-finite volume")
            }
            SolverError::NonPositiveInput { first_simplex, count } => write!(
                f,
                "{count} simplices have non-positive volume in the input positions (first: {first_simplex})"
            ),
            SolverError::DegenerateJacobian { simplex } => {
                write!(f, "the Jacobian of simplex {simplex} is degenerate")
            }
            SolverError::Factorization(message) => {
                write!(f, "sparse Cholesky factorisation failed: {message}")
            }
            SolverError::ConjugateGradient(message) => {
                write!(f, "conjugate gradient failed: {message}")
            }
            SolverError::PositivityViolated { count } => write!(
                f,
                "positivity guarantee violated: {count} simplices non-positive after an accepted step"
            ),
        }
    }
}

impl std::error::Error for SolverError {}
