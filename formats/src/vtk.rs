//! The intermediate format: VTK XML `.vtu` and legacy `.vtk` through vtkio (SPEC.md).

use crate::{FormatError, Mesh};

pub fn read_xml(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .vtu is not implemented yet"))
}
pub fn read_legacy(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let _ = bytes;
    Err(FormatError::new("reading .vtk is not implemented yet"))
}
pub fn write_xml(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let _ = mesh;
    Err(FormatError::new("writing .vtu is not implemented yet"))
}
pub fn write_legacy(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let _ = mesh;
    Err(FormatError::new("writing .vtk is not implemented yet"))
}
