//! The layered-mesh model every stage after `bl-normals` reads: the wall loops and their marching
//! normals (the front), the layer parameters α, γ, N, β and the heights of each level, the layer
//! stacks (columns) of a mesh, the cell topology tables (quad, wedge, tetra and their sub-simplex
//! splits) and the editing of a mesh's cells with their per-cell arrays (formats/SPEC.md).

pub mod boundary_loops;
pub mod cell_topology;
pub mod front_2d;
pub mod layer_heights;
pub mod layer_stack;
pub mod mesh_cells;

pub use front_2d::Front;
pub use layer_heights::{first_height_from_yplus, layers_from_spacing, LayerHeights};
