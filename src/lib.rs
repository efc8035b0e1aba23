//! blmesh: full-layer boundary-layer meshes by rigid mapping (Ye et al., "Robust generation of
//! quadrilateral/prismatic boundary layer meshes based on rigid mapping").
//!
//! This crate holds the algorithms; file formats live in `blmesh-formats`, command-line parsing in
//! `bin/`.

pub use blmesh_formats as formats;

pub mod adaptive_height;
pub mod layer_stack;
pub mod quality;
pub mod solver;
pub mod front2d;
pub mod air_mesh_2d;
pub mod cdt_2d;
pub mod column_splitting;
pub mod mesh_cells;
pub mod layer_iteration;
pub mod retain;
pub mod fill_2d;
pub mod refine_2d;
pub mod size_field_2d;
pub mod wall_clearance;
pub mod available_height;
pub mod medial_room;
pub mod room_cap;
pub mod fill_exchange;
