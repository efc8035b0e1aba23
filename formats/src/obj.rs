//! Wavefront OBJ reader (tobj).

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .obj is not implemented yet"))
}
