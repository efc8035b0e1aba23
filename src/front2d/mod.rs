//! The 2D fronts: the stages `bl-normals` (marching normals and fans on the walls), `bl-initial`
//! (the thin, valid initial layer mesh) and `bl-target` (target widths and heights) of the paper's
//! method (Ye et al., §3 "Initial mesh and target mesh generation"), with the decisions of
//! DESIGN.md. Every stage maps a [`crate::formats::Mesh`] to a `Mesh` (SPEC.md).

// `!(x > 0.0)` is meant: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod boundary_loops;
pub mod farfield_frame;
pub mod front_intersection;
pub mod front_layout;
pub mod initial_mesh;
pub mod layer_heights;
pub mod marching_normals;
pub mod multiple_normals;
pub mod target_mesh;
pub mod vec2;
pub mod wall_resampling;

pub use front_intersection::LayerDefect;
pub use front_layout::Front;
pub use initial_mesh::{build_initial_mesh, Halving, InitialOptions, InitialReport};
pub use layer_heights::{first_height_from_yplus, layers_from_spacing, LayerHeights};
pub use marching_normals::{compute_front, FanCorner, NormalsOptions, NormalsReport};
pub use multiple_normals::FanOptions;
pub use target_mesh::{compute_targets, TargetOptions, WidthRule};

/// Why a front stage refused its input or failed: one line, no panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrontError {
    pub message: String,
    /// True when the input was valid but the algorithm could not finish (no valid initial
    /// height); false for bad input or options.
    pub failed: bool,
}

impl FrontError {
    /// Bad input or options.
    pub fn new(message: impl Into<String>) -> FrontError {
        FrontError { message: message.into(), failed: false }
    }
    /// The algorithm failed on valid input.
    pub fn failed(message: impl Into<String>) -> FrontError {
        FrontError { message: message.into(), failed: true }
    }
}

impl std::fmt::Display for FrontError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FrontError {}
