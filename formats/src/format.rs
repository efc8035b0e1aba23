//! File formats by name and extension, and the dispatch from bytes to a [`Mesh`] and back.

use crate::{FormatError, Mesh};
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// VTK XML unstructured grid: the intermediate format (SPEC.md).
    Vtu,
    /// VTK legacy: the intermediate format in the legacy encoding.
    Vtk,
    /// VRML 1.0 triangulated 2D domain (walls = its boundary loops).
    Wrl,
    /// Triangle's planar straight-line graph.
    Poly,
    /// Airfoil coordinates, Selig or Lednicer.
    Dat,
    Stl,
    Obj,
    Gltf,
    Glb,
    /// Gmsh MSH 4.1 ASCII (write only).
    Msh,
    /// Gmsh MSH 2.2 ASCII (write only; by name, `msh2`).
    Msh2,
    /// An OpenFOAM case directory (`constant/polyMesh`, write only; see [`crate::foam`]).
    Foam,
    /// SU2 native (write only).
    Su2,
}

impl Format {
    pub fn from_name(name: &str) -> Option<Format> {
        Some(match name.to_ascii_lowercase().as_str() {
            "vtu" => Format::Vtu,
            "vtk" => Format::Vtk,
            "wrl" | "vrml" => Format::Wrl,
            "poly" => Format::Poly,
            "dat" => Format::Dat,
            "stl" => Format::Stl,
            "obj" => Format::Obj,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            "msh" => Format::Msh,
            "msh2" => Format::Msh2,
            "foam" => Format::Foam,
            "su2" => Format::Su2,
            _ => return None,
        })
    }
    /// The format of a path by its extension; a directory named `polyMesh` is [`Format::Foam`].
    pub fn from_path(path: &Path) -> Option<Format> {
        if path.file_name().is_some_and(|name| name == "polyMesh") {
            return Some(Format::Foam);
        }
        path.extension().and_then(|e| e.to_str()).and_then(Format::from_name)
    }
    pub fn name(self) -> &'static str {
        match self {
            Format::Vtu => "vtu",
            Format::Vtk => "vtk",
            Format::Wrl => "wrl",
            Format::Poly => "poly",
            Format::Dat => "dat",
            Format::Stl => "stl",
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Msh => "msh",
            Format::Msh2 => "msh2",
            Format::Foam => "foam",
            Format::Su2 => "su2",
        }
    }
}

/// Parses `bytes` as `format`. Wall inputs come back as boundary cells (lines in 2D, triangles in
/// 3D) with `region`, `marker` and `source`, not yet oriented (see [`crate::orient`]).
pub fn read(bytes: &[u8], format: Format) -> Result<Mesh, FormatError> {
    match format {
        Format::Vtu => crate::vtk::read_xml(bytes),
        Format::Vtk => crate::vtk::read_legacy(bytes),
        Format::Wrl => crate::wrl::read(bytes),
        Format::Poly => crate::poly::read(bytes),
        Format::Dat => crate::dat::read(bytes),
        Format::Stl => crate::stl::read(bytes),
        Format::Obj => crate::obj::read(bytes),
        Format::Gltf | Format::Glb => crate::gltf::read(bytes),
        Format::Msh | Format::Msh2 | Format::Foam | Format::Su2 => Err(FormatError::new(format!(".{} is an output format only", format.name()))),
    }
}

/// Encodes `mesh` as `format`, one file. [`Format::Foam`] is a directory of files:
/// [`crate::foam::poly_mesh_files`].
pub fn write(mesh: &Mesh, format: Format) -> Result<Vec<u8>, FormatError> {
    match format {
        Format::Vtu => crate::vtk::write_xml(mesh),
        Format::Vtk => crate::vtk::write_legacy(mesh),
        Format::Msh => crate::msh::write(mesh),
        Format::Msh2 => crate::msh::write_version_2(mesh),
        Format::Foam => Err(FormatError::new("an OpenFOAM case is a directory, not one file")),
        Format::Su2 => crate::su2::write(mesh),
        _ => Err(FormatError::new(format!(".{} is an input format only", format.name()))),
    }
}
