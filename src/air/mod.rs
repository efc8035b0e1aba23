//! Stage `bl-airmesh`: the air mesh, simplices between the outer front of the layers and the far
//! field, whose positivity keeps the layers from running into each other (paper §2 item 3, §4.2.4).
//! [`build_air`] is the one place that chooses the 2D (triangles, no new point) or the 3D
//! (TetGen's tetrahedra, points added inside the air) air mesh by the mesh's dimension.

pub mod air_mesh_2d;
pub mod air_mesh_3d;

use crate::error::StageError;
use crate::formats::{CellType, Mesh, Region};
use crate::mesher::tetgen::TetgenOptions;
use std::fmt;

/// How to make the air mesh (the 2D one has no options).
#[derive(Clone, Debug, PartialEq)]
pub struct AirOptions {
    /// TetGen's program and switches (3D); `quality` is the radius-edge bound of the air tets.
    pub tetgen: TetgenOptions,
}

impl Default for AirOptions {
    fn default() -> Self {
        AirOptions { tetgen: TetgenOptions { quality: Some(air_mesh_3d::RADIUS_EDGE), ..TetgenOptions::default() } }
    }
}

/// What the air mesh came out as, for the stage's log line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AirReport {
    Triangles { count: usize, quality: air_mesh_2d::AirQuality },
    Tetrahedra { count: usize, added_points: usize, quality: air_mesh_3d::AirQuality3d },
}

impl fmt::Display for AirReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AirReport::Triangles { count, quality } => write!(
                f,
                "{count} air triangles, smallest angle {:.3}°, smallest shape quality {:.3e}",
                quality.min_angle_deg, quality.min_shape
            ),
            AirReport::Tetrahedra { count, added_points, quality } => write!(
                f,
                "{count} air tetrahedra, {added_points} added points, smallest dihedral angle {:.3}°, smallest shape quality {:.3e}",
                quality.min_dihedral_deg, quality.min_shape
            ),
        }
    }
}

/// The air cells (region 3) of `mesh` with their corners.
fn air_cells(mesh: &Mesh, kind: CellType) -> Vec<&[usize]> {
    let regions = mesh.regions().unwrap_or_default();
    (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air) && mesh.cell_types[i] == kind)
        .map(|i| mesh.cell(i))
        .collect()
}

/// The layer mesh with a fresh air mesh, by its dimension, and what it came out as.
pub fn build_air(layers: &Mesh, options: &AirOptions) -> Result<(Mesh, AirReport), StageError> {
    if layers.dimension == 3 {
        let (mesh, added_points) = air_mesh_3d::build_air_mesh_3d(layers, &options.tetgen)?;
        let tets: Vec<[usize; 4]> =
            air_cells(&mesh, CellType::Tetra).into_iter().map(|c| [c[0], c[1], c[2], c[3]]).collect();
        let report = AirReport::Tetrahedra {
            count: tets.len(),
            added_points,
            quality: air_mesh_3d::air_quality_3d(&mesh.points, &tets),
        };
        return Ok((mesh, report));
    }
    let mesh = air_mesh_2d::build_air_mesh(layers)?;
    let triangles: Vec<[usize; 3]> =
        air_cells(&mesh, CellType::Triangle).into_iter().map(|c| [c[0], c[1], c[2]]).collect();
    let report = AirReport::Triangles { count: triangles.len(), quality: air_mesh_2d::air_quality(&mesh.points, &triangles) };
    Ok((mesh, report))
}
