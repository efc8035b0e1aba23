//! Stage `bl-iterate`: local/global iterations of the rigid-mapping solver from the initial mesh
//! towards the target, with the air mesh rebuilt when its quality drops and the target heights
//! adapted each iteration (paper §4, eq. 2), capped at each column's room.

pub mod adaptive_height;
pub mod layer_iteration_2d;
pub mod room_cap;
