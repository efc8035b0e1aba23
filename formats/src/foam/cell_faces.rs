//! The faces of every volume cell type as one table per type (SPEC.md §3a: VTK vertex orders,
//! each face's right-hand normal pointing out of the cell), and 2D cells extruded into them.

use crate::CellType;

const VTK_TETRA: u8 = 10;
const VTK_HEXAHEDRON: u8 = 12;
const VTK_WEDGE: u8 = 13;
const VTK_PYRAMID: u8 = 14;

/// The faces of a cell of VTK type `vtk_id` as cycles of its local vertex indices, outward by the
/// right-hand rule; `None` for a type that is not a volume cell. Keyed by the VTK number so that a
/// new cell type is one entry here.
fn faces_of(vtk_id: u8) -> Option<&'static [&'static [usize]]> {
    Some(match vtk_id {
        VTK_TETRA => &[&[0, 2, 1], &[0, 1, 3], &[1, 2, 3], &[0, 3, 2]],
        VTK_HEXAHEDRON => &[
            &[0, 3, 2, 1],
            &[4, 5, 6, 7],
            &[0, 1, 5, 4],
            &[1, 2, 6, 5],
            &[2, 3, 7, 6],
            &[3, 0, 4, 7],
        ],
        VTK_WEDGE => &[&[0, 2, 1], &[3, 4, 5], &[0, 1, 4, 3], &[1, 2, 5, 4], &[2, 0, 3, 5]],
        VTK_PYRAMID => &[&[0, 3, 2, 1], &[0, 1, 4], &[1, 2, 4], &[2, 3, 4], &[3, 0, 4]],
        _ => return None,
    })
}

/// A volume cell in polyMesh point numbering: its VTK type and vertices.
pub(super) struct VolumeCell {
    pub vtk_id: u8,
    pub vertices: Vec<usize>,
}

impl VolumeCell {
    /// A 3D cell as it is.
    pub fn solid(kind: CellType, vertices: Vec<usize>) -> VolumeCell {
        VolumeCell { vtk_id: kind.vtk_id(), vertices }
    }

    /// A counter-clockwise 2D cell extruded one layer: its vertices v at the front, v + `offset`
    /// at the back (+z), so a triangle becomes a wedge and a quad a hexahedron whose bottom turns
    /// counter-clockwise seen from the top, as SPEC.md §3a orders them.
    pub fn extruded(kind: CellType, front: &[usize], offset: usize) -> Option<VolumeCell> {
        let vtk_id = match kind {
            CellType::Triangle => VTK_WEDGE,
            CellType::Quad => VTK_HEXAHEDRON,
            _ => return None,
        };
        let vertices = front.iter().copied().chain(front.iter().map(|&v| v + offset)).collect();
        Some(VolumeCell { vtk_id, vertices })
    }

    /// The cell's faces in polyMesh point numbering, outward; `None` for an unknown type.
    pub fn faces(&self) -> Option<impl Iterator<Item = Vec<usize>> + '_> {
        let table = faces_of(self.vtk_id)?;
        Some(table.iter().map(|face| face.iter().map(|&k| self.vertices[k]).collect()))
    }
}
