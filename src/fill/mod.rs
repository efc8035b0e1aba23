//! Stage `bl-fill`: the isotropic mesh of the cavity between the layers and the far field, sized by
//! the front edges (paper §5.2), or its exchange with an external mesher: triangles in 2D
//! ([`fill_2d`], [`fill_exchange`]), TetGen's tetrahedra and one pyramid per front quad in 3D
//! ([`fill_3d`]).

pub mod fill_2d;
pub mod fill_3d;
pub mod fill_exchange;

use crate::error::StageError;
use crate::formats::Mesh;

/// The options of both dimensions; each fill reads its own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageOptions {
    pub plane: fill_2d::FillOptions,
    pub space: fill_3d::Fill3dOptions,
}

/// What the fill of either dimension did.
#[derive(Clone, Debug, PartialEq)]
pub enum FillSummary {
    Plane(fill_2d::FillReport),
    Space(fill_3d::Fill3dReport),
}

/// The fill stage on a retained mesh of either dimension.
pub fn fill(mesh: &Mesh, options: &StageOptions) -> Result<(Mesh, FillSummary), StageError> {
    match mesh.dimension {
        3 => fill_3d::fill_3d(mesh, &options.space).map(|(m, r)| (m, FillSummary::Space(r))),
        _ => fill_2d::fill(mesh, &options.plane).map(|(m, r)| (m, FillSummary::Plane(r))),
    }
}
