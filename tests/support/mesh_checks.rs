//! Checks of a final 2D mesh shared by the end-to-end tests: conformity and the fluid area.

use blmesh::formats::{CellType, Mesh, Region};
use std::collections::HashMap;

/// Fluid area: far-field box minus the bodies plus the holes (signed loop areas of the walls
/// oriented with the fluid on their left).
pub fn fluid_area(oriented_walls: &Mesh) -> f64 {
    oriented_walls
        .cells()
        .filter(|(k, _)| *k == CellType::Line)
        .map(|(_, c)| {
            let (a, b) = (oriented_walls.points[c[0]], oriented_walls.points[c[1]]);
            0.5 * (a[0] * b[1] - a[1] * b[0])
        })
        .sum()
}

fn signed_area(points: &[[f64; 3]], cell: &[usize]) -> f64 {
    let n = cell.len();
    (0..n)
        .map(|k| {
            let (a, b) = (points[cell[k]], points[cell[(k + 1) % n]]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        * 0.5
}

/// Conformity of a final 2D mesh: every edge of a triangle/quad is used by two cells, boundary
/// edges (wall and far-field lines) by one. Returns the summed cell area.
pub fn check_conforming(mesh: &Mesh) -> Result<f64, String> {
    let key = |a: usize, b: usize| (a.min(b), a.max(b));
    let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
    let mut boundary: HashMap<(usize, usize), usize> = HashMap::new();
    let regions = mesh.regions().ok_or("the mesh has no region array")?;
    let mut area = 0.0;
    for (c, (kind, cell)) in mesh.cells().enumerate() {
        match kind {
            CellType::Triangle | CellType::Quad => {
                area += signed_area(&mesh.points, cell);
                for k in 0..cell.len() {
                    *edges.entry(key(cell[k], cell[(k + 1) % cell.len()])).or_default() += 1;
                }
            }
            CellType::Line if matches!(regions[c], Some(Region::Wall | Region::FarField | Region::Boundary)) => {
                *boundary.entry(key(cell[0], cell[1])).or_default() += 1;
            }
            _ => {}
        }
    }
    for (e, n) in &edges {
        let expected = if boundary.contains_key(e) { 1 } else { 2 };
        if *n != expected {
            return Err(format!("edge {e:?} is used by {n} cells (expected {expected})"));
        }
    }
    if let Some(e) = boundary.keys().find(|e| !edges.contains_key(e) && e.0 != e.1) {
        return Err(format!("boundary edge {e:?} has no cell"));
    }
    Ok(area)
}

