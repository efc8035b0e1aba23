//! Angles of the fill: the fill's smallest corner angle, the cells with a corner below
//! 20°, and which of those the issue exempts — a small angle at a front vertex whose fluid-side
//! angle is below 40° cannot be avoided, since the fill may not add vertices on the front.
//!
//! The fluid-side angle at a vertex is the sum of the corner angles there of the fill triangles
//! around it (in 2D the fill covers the cavity side of the front). Front vertices are those of the
//! `region` front lines, or, without them, every vertex that also belongs to a layer cell.

use super::report::FillReport;
use super::skewness::{cell_shape, planar_corner_angles};
use crate::formats::{CellType, Mesh, Region};
use std::collections::{HashMap, HashSet};

/// Angle below which a fill cell counts as bad.
pub const FILL_MIN_ANGLE_DEG: f64 = 20.0;

/// Fluid-side angle below which a front vertex exempts its small fill angles.
pub const EXEMPT_FRONT_ANGLE_DEG: f64 = 40.0;

/// Fill figures, or `None` when the mesh has no fill cells.
pub fn fill_report(mesh: &Mesh) -> Option<FillReport> {
    let regions = mesh.regions()?;
    let fill: Vec<usize> = (0..mesh.cell_count())
        .filter(|&c| regions[c] == Some(Region::Fill) && mesh.cell_types[c].dimension() == mesh.dimension)
        .collect();
    if fill.is_empty() {
        return None;
    }
    let corner_angles = |c: usize| -> Vec<f64> {
        let corners: Vec<[f64; 3]> = mesh.cell(c).iter().map(|&v| mesh.points[v]).collect();
        if mesh.dimension == 2 {
            planar_corner_angles(&corners)
        } else {
            cell_shape(mesh, c).map(|s| vec![s.min_angle_deg]).unwrap_or_default()
        }
    };

    let mut report = FillReport {
        cells: fill.len(),
        min_angle_deg: f64::INFINITY,
        min_angle_at: [0.0; 3],
        below_20_deg: 0,
        below_20_deg_exempt: None,
    };
    let mut small: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut fluid_angle: HashMap<usize, f64> = HashMap::new();
    for &c in &fill {
        let angles = corner_angles(c);
        let (corner, min) =
            angles.iter().copied().enumerate().fold((0, f64::INFINITY), |b, a| if a.1 < b.1 { a } else { b });
        if min < report.min_angle_deg {
            report.min_angle_deg = min;
            // The corner's position (3D: the cell's first vertex; its face angles are not per vertex).
            report.min_angle_at = mesh.points[mesh.cell(c)[if angles.len() > 1 { corner } else { 0 }]];
        }
        if mesh.dimension == 2 && mesh.cell_types[c] == CellType::Triangle {
            for (&v, &a) in mesh.cell(c).iter().zip(&angles) {
                *fluid_angle.entry(v).or_insert(0.0) += a;
            }
        }
        if min < FILL_MIN_ANGLE_DEG {
            report.below_20_deg += 1;
            small.push((c, angles));
        }
    }
    if mesh.dimension == 2 {
        let front_lines: HashSet<usize> = (0..mesh.cell_count())
            .filter(|&c| regions[c] == Some(Region::Front) && mesh.cell_types[c] == CellType::Line)
            .flat_map(|c| mesh.cell(c).iter().copied())
            .collect();
        let front: HashSet<usize> = if front_lines.is_empty() {
            (0..mesh.cell_count())
                .filter(|&c| matches!(regions[c], Some(Region::WallLayer | Region::Retention)))
                .flat_map(|c| mesh.cell(c).iter().copied())
                .collect()
        } else {
            front_lines
        };
        let exempt = small
            .iter()
            .filter(|(c, angles)| {
                // Every corner below 20° must sit at a sharp front vertex.
                mesh.cell(*c).iter().zip(angles).filter(|(_, &a)| a < FILL_MIN_ANGLE_DEG).all(|(v, _)| {
                    front.contains(v) && fluid_angle.get(v).is_some_and(|&f| f < EXEMPT_FRONT_ANGLE_DEG)
                })
            })
            .count();
        report.below_20_deg_exempt = Some(exempt);
    }
    Some(report)
}
