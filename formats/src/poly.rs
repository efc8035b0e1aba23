//! Triangle .poly reader: a planar straight-line graph with segment markers and holes.

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .poly is not implemented yet"))
}
