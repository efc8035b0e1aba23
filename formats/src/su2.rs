//! SU2 native mesh writer with markers.

use crate::{FormatError, Mesh};

pub fn write(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let _ = mesh;
    Err(FormatError::new("writing .su2 is not implemented yet"))
}
