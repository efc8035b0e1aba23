//! STL reader, ASCII and binary.

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .stl is not implemented yet"))
}
