//! Stage `bl-normals`: the marching normal of every wall vertex, and the fans of extra normals
//! (virtual segments) at sharp convex corners — paper §3.1 ("the marching normal") and §3.3
//! ("multiple normals configuration"). A far-field frame is made here when the input has none, so
//! every later stage sees the same outer boundary.

pub mod farfield_frame_2d;
pub mod marching_normals_2d;
pub mod most_normal_3d;
pub mod multiple_normals_2d;
pub mod surface_sides_3d;
pub mod wall_resampling_2d;

pub use marching_normals_2d::{compute_front, FanCorner, NormalsOptions, NormalsReport};
pub use multiple_normals_2d::{FanOptions, DEFAULT_FAN_ANGLE_DEG, DEFAULT_FAN_STEP_DEG};
