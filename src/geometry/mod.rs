//! Plane and space geometry shared by every stage: vector helpers, segments and loops, and the one
//! spatial index for proximity queries. Nothing here knows about layers or files.

pub mod vec2;
pub mod triangle_intersection_3d;
pub mod vec3;
