//! The triangulators the stages share: the constrained Delaunay triangulation of a planar
//! straight-line graph, its Delaunay refinement that never splits a front edge, the size field
//! that drives it, and the constrained tetrahedralisation by the external TetGen program.

pub mod cdt_2d;
pub mod refine_2d;
pub mod size_field_2d;
pub mod tetgen;
