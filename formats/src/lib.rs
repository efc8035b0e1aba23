//! blmesh's mesh data model ([`mesh::Mesh`]), its intermediate format (VTK, see `SPEC.md`) and
//! every reader of walls and writer of results. Algorithms live in the `blmesh` crate; this crate
//! only turns bytes into meshes and back.

pub mod error;
pub mod foam;
pub mod format;
pub mod loops;
pub mod mesh;
pub mod orient;
pub mod segment_crossing;
pub mod spatial_index;
pub mod tetgen_io;
pub mod triangle_io;

mod crossings;
mod dat;
mod gltf;
mod msh;
mod obj;
mod poly;
mod solver_mesh;
mod stl;
mod su2;
mod surface;
mod surface_crossings;
mod vtk;
mod walls;
mod wrl;

pub use error::FormatError;
pub use format::{read, write, Format};
pub use mesh::{names, parameter, Array, CellType, Mesh, Region};
