//! Stage `bl-target`: the ideal shape of every layer cell — in 2D a rectangle per wall segment
//! and layer, its width following the offset front; in 3D the wall facet (or a strip's or fan's
//! virtual face) scaled by how the offset front's area grows — and its height α·γ^k (β for the
//! retention layer) (paper §3.2, eq. 1).

pub mod target_mesh_2d;
pub mod target_mesh_3d;

pub use target_mesh_2d::{TargetOptions, WidthRule};

use crate::error::StageError;
use crate::formats::Mesh;

/// The target stage on a layered mesh of either dimension ([`target_mesh_2d::compute_targets`],
/// [`target_mesh_3d::compute_targets_3d`]).
pub fn compute_targets(mesh: &Mesh, options: &TargetOptions) -> Result<Mesh, StageError> {
    match mesh.dimension {
        3 => target_mesh_3d::compute_targets_3d(mesh, options),
        _ => target_mesh_2d::compute_targets(mesh, options),
    }
}
