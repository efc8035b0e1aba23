//! Corner angles and equiangle skewness of a cell.
//!
//! skew = max((θmax − θe)/(180 − θe), (θe − θmin)/θe), θe = 60° for a triangle, 90° for a quad
//! (docs/DESIGN.md, "Quality measures"; the equiangle skewness of Fluent/Gambit). Tets, wedges,
//! pyramids and hexahedra take the worst over their faces (triangle faces θe = 60°, quad faces
//! θe = 90°).
//!
//! In 2D the corner angles are the polygon's interior angles measured counter-clockwise in the
//! xy-plane, in [0°, 360°): a reflex corner of a dart-shaped quad or any corner of a clockwise
//! cell exceeds 180°, and its skewness is clamped to 1. In 3D the face angles are unsigned, in
//! [0°, 180°] (a face of a solid has no preferred side).

use crate::layered::cell_topology::{
    HEXAHEDRON_QUAD_FACES, PYRAMID_QUAD_FACES, PYRAMID_TRIANGLE_FACES, TET_FACES, WEDGE_QUAD_FACES,
    WEDGE_TRIANGLE_FACES,
};
use crate::geometry::vec3::{angle_between_deg, sub, P3};
use crate::formats::{CellType, Mesh};

/// Shape of one cell: its skewness and the extreme corner angles of the cell (3D: of its faces).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellShape {
    pub skewness: f64,
    pub min_angle_deg: f64,
    pub max_angle_deg: f64,
}

/// Interior angles (degrees, [0, 360)) of a polygon taken counter-clockwise in the xy-plane.
pub fn planar_corner_angles(corners: &[P3]) -> Vec<f64> {
    let n = corners.len();
    (0..n)
        .map(|k| {
            let v = corners[k];
            let prev = sub(corners[(k + n - 1) % n], v);
            let next = sub(corners[(k + 1) % n], v);
            // Counter-clockwise from the outgoing edge to the incoming one.
            let cross = next[0] * prev[1] - next[1] * prev[0];
            let dot = next[0] * prev[0] + next[1] * prev[1];
            let a = cross.atan2(dot).to_degrees();
            if a < 0.0 {
                a + 360.0
            } else {
                a
            }
        })
        .collect()
}

/// Unsigned corner angles (degrees, [0, 180]) of a polygon in space.
pub fn spatial_corner_angles(corners: &[P3]) -> Vec<f64> {
    let n = corners.len();
    (0..n)
        .map(|k| {
            let v = corners[k];
            angle_between_deg(sub(corners[(k + n - 1) % n], v), sub(corners[(k + 1) % n], v))
        })
        .collect()
}

/// Equiangle skewness of a face with these corner angles and ideal angle `ideal_deg`, clamped
/// to [0, 1].
pub fn equiangle_skewness(angles_deg: &[f64], ideal_deg: f64) -> f64 {
    let max = angles_deg.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = angles_deg.iter().copied().fold(f64::INFINITY, f64::min);
    let skew = ((max - ideal_deg) / (180.0 - ideal_deg)).max((ideal_deg - min) / ideal_deg);
    if skew.is_nan() {
        1.0
    } else {
        skew.clamp(0.0, 1.0)
    }
}

fn ideal_angle(corners: usize) -> f64 {
    if corners == 3 {
        60.0
    } else {
        90.0
    }
}

/// Worst skewness and extreme angles over some faces.
fn over_faces<'a>(faces: impl Iterator<Item = (Vec<f64>, usize)> + 'a) -> CellShape {
    let mut shape =
        CellShape { skewness: 0.0, min_angle_deg: f64::INFINITY, max_angle_deg: f64::NEG_INFINITY };
    for (angles, corners) in faces {
        shape.skewness = shape.skewness.max(equiangle_skewness(&angles, ideal_angle(corners)));
        for a in angles {
            shape.min_angle_deg = shape.min_angle_deg.min(a);
            shape.max_angle_deg = shape.max_angle_deg.max(a);
        }
    }
    shape
}

/// Shape of cell `i`, or `None` for cells of lower dimension than the mesh (boundary cells).
pub fn cell_shape(mesh: &Mesh, i: usize) -> Option<CellShape> {
    let kind = mesh.cell_types[i];
    if kind.dimension() != mesh.dimension {
        return None;
    }
    let corners: Vec<P3> = mesh.cell(i).iter().map(|&v| mesh.points[v]).collect();
    let face = |idx: &[usize]| {
        let pts: Vec<P3> = idx.iter().map(|&k| corners[k]).collect();
        (spatial_corner_angles(&pts), idx.len())
    };
    Some(match kind {
        CellType::Triangle | CellType::Quad => {
            over_faces(std::iter::once((planar_corner_angles(&corners), corners.len())))
        }
        CellType::Tetra => over_faces(TET_FACES.iter().map(|f| face(f))),
        CellType::Wedge => over_faces(
            WEDGE_TRIANGLE_FACES.iter().map(|f| face(f)).chain(WEDGE_QUAD_FACES.iter().map(|f| face(f))),
        ),
        CellType::Pyramid => over_faces(
            PYRAMID_TRIANGLE_FACES.iter().map(|f| face(f)).chain(PYRAMID_QUAD_FACES.iter().map(|f| face(f))),
        ),
        CellType::Hexahedron => over_faces(HEXAHEDRON_QUAD_FACES.iter().map(|f| face(f))),
        CellType::Line => return None,
    })
}
