//! Gmsh MSH 4.1 ASCII writer with physical groups.

use crate::{FormatError, Mesh};

pub fn write(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let _ = mesh;
    Err(FormatError::new("writing .msh is not implemented yet"))
}
