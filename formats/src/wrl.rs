//! VRML 1.0 reader: the boundary loops of a triangulated 2D domain.

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .wrl is not implemented yet"))
}
