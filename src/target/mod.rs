//! Stage `bl-target`: the ideal shape of every layer cell — a rectangle per wall segment and layer
//! in 2D, its width following the offset front and its height α·γ^k (β for the retention layer)
//! (paper §3.2, eq. 1).

pub mod target_mesh_2d;

pub use target_mesh_2d::{compute_targets, TargetOptions, WidthRule};
