//! blmesh: full-layer boundary-layer meshes by rigid mapping (Ye et al., "Robust generation of
//! quadrilateral/prismatic boundary layer meshes based on rigid mapping").
//!
//! This crate holds the algorithms, one folder per stage named as its binary (`normals`,
//! `initial`, `target`, `air`, `iterate`, `retain`, `fill`, `quality`), beside what the stages
//! share: the layered-mesh model (`layered`), the room in front of the walls (`room`), the
//! triangulators (`mesher`), the rigid-mapping solver (`solver`) and plane/space geometry
//! (`geometry`). File formats live in `blmesh-formats`, command-line parsing in `bin/`.

// `!(x > 0.0)` is meant: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use blmesh_formats as formats;

pub mod air;
pub mod error;
pub mod fill;
pub mod geometry;
pub mod initial;
pub mod iterate;
pub mod layered;
pub mod mesher;
pub mod normals;
pub mod quality;
pub mod retain;
pub mod room;
pub mod solver;
pub mod target;
