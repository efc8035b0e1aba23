//! OpenFOAM polyMesh writer ("OpenFOAM User Guide", section "Mesh description"; the files as
//! OpenFOAM v1912 writes them in ascii): `points`, `faces`, `owner`, `neighbour` and `boundary`,
//! plus a case skeleton (`system/controlDict`, `fvSchemes`, `fvSolution`) so that `checkMesh`
//! runs at once.
//!
//! A 2D mesh becomes one cell thick: every point p at z = 0 and a copy at z = thickness, each
//! quad a hexahedron and each triangle a prism, the front (z = 0) and back faces in one `empty`
//! patch. 3D meshes are written as they are. The face rules OpenFOAM requires: each face's
//! right-hand normal points from its owner to its neighbour (out of the domain on patches),
//! owner < neighbour, the internal faces first sorted by owner and then neighbour (upper-triangular
//! order), then each patch's faces contiguous (SPEC.md §5a gives the patches and their types).
//!
//! [`PolyMesh`] is the mesh as OpenFOAM sees it; [`poly_mesh_files`] encodes it and
//! [`case_skeleton`] gives the system files. Writing the directory is the caller's business.

mod cell_faces;
mod dictionaries;
mod poly_mesh;

pub use dictionaries::case_skeleton;
pub use poly_mesh::{PatchType, PolyMesh};

use crate::{FormatError, Mesh};

/// One file of an OpenFOAM case: its name inside its directory and its bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CaseFile {
    pub name: &'static str,
    pub bytes: Vec<u8>,
}

/// The five files of `constant/polyMesh` for `mesh`.
pub fn poly_mesh_files(mesh: &Mesh) -> Result<Vec<CaseFile>, FormatError> {
    Ok(dictionaries::poly_mesh_files(&PolyMesh::from_mesh(mesh)?))
}
