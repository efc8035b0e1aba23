//! The height each wall segment has room for, and the height its layers reached (issue 4):
//! A = min(V_ideal, ½·clearance − retention height), clearance = distance from the segment's
//! midpoint along its normal to the nearest other wall or the far field ([`crate::wall_clearance`]).
//! Reached = distance from the segment's midpoint to the midpoint of the top edge of its last
//! regular layer (N − 1).

use crate::adaptive_height::LayerSpec;
use crate::formats::{names, CellType, Mesh, Region};
use crate::layer_stack::layer_stacks;
use crate::wall_clearance::wall_clearance;

/// One real (non-virtual) wall segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentRoom {
    pub source: usize,
    pub clearance: f64,
    /// A, the available height.
    pub available: f64,
    /// Height reached by the regular layers.
    pub reached: f64,
}

/// Room and reached height of every real wall segment of a layered 2D mesh.
pub fn segment_rooms(mesh: &Mesh) -> Result<Vec<SegmentRoom>, String> {
    let spec = LayerSpec::from_parameters(mesh)?;
    let stacks = layer_stacks(mesh)?;
    let layers = spec.layers;
    let ideal = spec.ideal_total_height();
    let retention_height = spec.retention * spec.first_height * spec.growth.powi(layers as i32 - 1);
    let points: Vec<[f64; 2]> = mesh.points.iter().map(|p| [p[0], p[1]]).collect();
    let region = mesh.cell_int(names::REGION).ok_or("no 'region' cell array")?;
    let boundary: Vec<[usize; 2]> = (0..mesh.cell_count())
        .filter(|&c| mesh.cell_types[c] == CellType::Line)
        .filter(|&c| {
            [Region::Wall, Region::FarField, Region::Boundary].iter().any(|r| r.code() == region[c])
        })
        .map(|c| [mesh.cell(c)[0], mesh.cell(c)[1]])
        .filter(|s| points[s[0]] != points[s[1]])
        .collect();
    let real: Vec<&crate::layer_stack::Stack> =
        stacks.stacks.iter().filter(|s| !s.is_virtual(mesh)).collect();
    let walls: Vec<[usize; 2]> = real.iter().map(|s| s.wall_and_top(mesh, 0).0).collect();
    let clearance = wall_clearance(&points, &walls, &boundary);
    let mid = |a: usize, b: usize| [0.5 * (points[a][0] + points[b][0]), 0.5 * (points[a][1] + points[b][1])];
    Ok(real
        .iter()
        .zip(&walls)
        .zip(&clearance)
        .map(|((stack, wall), &clearance)| {
            // the last regular layer (N - 1), whether or not the retention layer is still there
            let (_, top) = stack.wall_and_top(mesh, (layers - 1).min(stack.cells.len() - 1));
            let (m0, m1) = (mid(wall[0], wall[1]), mid(top[0], top[1]));
            SegmentRoom {
                source: stack.source,
                clearance,
                available: ideal.min(0.5 * clearance - retention_height),
                reached: ((m1[0] - m0[0]).powi(2) + (m1[1] - m0[1]).powi(2)).sqrt(),
            }
        })
        .collect())
}
