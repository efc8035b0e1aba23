//! Stage `bl-retain`: drop the air mesh and the retention layer, leaving the regular layers and the
//! cavity boundary for the fill (paper §5.1); split the layer columns that face a passage narrower
//! than their front edge, so the fill keeps its angles there (2D only).

pub mod column_splitting;
pub mod retain_2d;
pub mod retain_3d;

use crate::error::StageError;
use crate::formats::Mesh;

/// The retain stage on an iterated mesh of either dimension: 2D quads and fan triangles
/// ([`retain_2d::retain`]) or 3D prisms, hexahedra and tets ([`retain_3d::retain_3d`]).
pub fn retain(mesh: &Mesh) -> Result<Mesh, StageError> {
    match mesh.dimension {
        3 => retain_3d::retain_3d(mesh).map(|(retained, _)| retained),
        _ => retain_2d::retain(mesh),
    }
}
