//! Airfoil coordinate reader (.dat): Selig or Lednicer.

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .dat is not implemented yet"))
}
