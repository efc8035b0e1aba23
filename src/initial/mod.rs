//! Stage `bl-initial`: the extremely thin initial layer mesh — N layers and the retention layer
//! along the marching normals, the total height halved until no layer cell folds and the outer
//! front intersects neither itself, another front, a wall nor the far field (paper §3.1,
//! Algorithm 1).

pub mod front_intersection_2d;
pub mod front_intersection_3d;
pub mod halving;
pub mod initial_mesh_2d;
pub mod initial_mesh_3d;
pub mod initial_options;

pub use front_intersection_2d::LayerDefect;
pub use initial_options::{Halving, InitialDefect, InitialOptions, InitialReport};

use crate::error::StageError;
use crate::formats::Mesh;

/// The initial stage on a normals-stage mesh of either dimension: 2D fronts
/// ([`initial_mesh_2d::build_initial_mesh`]) or the 3D wall surface over the marching copies
/// ([`initial_mesh_3d::build_initial_surface_mesh`]).
pub fn build_initial_mesh(front_mesh: &Mesh, options: &InitialOptions) -> Result<(Mesh, InitialReport), StageError> {
    match front_mesh.dimension {
        3 => initial_mesh_3d::build_initial_surface_mesh(front_mesh, options),
        _ => initial_mesh_2d::build_initial_mesh(front_mesh, options),
    }
}
