//! Stage `bl-initial`: the extremely thin initial layer mesh — N layers and the retention layer
//! along the marching normals, the total height halved until no layer cell folds and the outer
//! front intersects neither itself, another front, a wall nor the far field (paper §3.1,
//! Algorithm 1).

pub mod front_intersection_2d;
pub mod front_intersection_3d;
pub mod halving;
pub mod initial_mesh_2d;
pub mod initial_mesh_3d;

pub use front_intersection_2d::LayerDefect;
pub use initial_mesh_2d::{build_initial_mesh, Halving, InitialOptions, InitialReport};
