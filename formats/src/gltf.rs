//! glTF 2.0 reader (.gltf with embedded or data-URI buffers, .glb).

use crate::{FormatError, Mesh};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .gltf is not implemented yet"))
}
