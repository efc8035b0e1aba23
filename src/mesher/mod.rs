//! The triangulators the stages share: the constrained Delaunay triangulation of a planar
//! straight-line graph, its Delaunay refinement that never splits a front edge, and the size
//! field that drives it.

pub mod cdt_2d;
pub mod refine_2d;
pub mod size_field_2d;
