//! How closely the regular layer cells match the targets bl-target (and bl-iterate's eq. 2)
//! stored on them: each cell's height over its `target_height`, and in 2D each quad's bottom and
//! top edge lengths over its `target_width` pair — the shape the rigid-mapping energy pulls the
//! cells towards (docs/DESIGN.md, "Target width" and "Layer heights and eq. 2").
//!
//! A cell's height is the distance between the centroids of its bottom and top
//! ([`layer_cell_bottom`], [`layer_cell_top`]: quad edges (0, 1) and (3, 2); wedge faces (0, 1, 2)
//! and (3, 4, 5)). Virtual segments' first-layer triangles and targets that are not positive are
//! left out. In 3D, where the strips' and fans' first cells (a wedge lying on its side, a tet;
//! SPEC.md §3b) have no bottom facing the wall, a cell's height is taken between the centroids of
//! its points at its lowest and at its highest `level` — for a facet's wedge or a strip's
//! hexahedron the same two faces.
//!
//! `target_scale` (3D, SPEC.md §1 and §3b): a real facet's target cell is the facet scaled by
//! s_bottom at its bottom and s_top at its top, so each regular wedge of a real facet is measured
//! by the linear scale √(area / facet area) of its bottom and top triangles over those. The
//! strips' and fans' scale targets (a rectangle, the triangle of unit directions) are not measured.

use crate::geometry::vec3::{centroid, cross, distance, norm, sub, P3};
use super::report::RatioSummary;
use super::stats::{median_sorted, sorted};
use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::{layer_cell_bottom, layer_cell_top};
use std::collections::HashMap;

fn summary(values: &[f64]) -> Option<RatioSummary> {
    let s = sorted(values);
    Some(RatioSummary { min: *s.first()?, median: median_sorted(&s)?, max: *s.last()? })
}

/// (height ratio, width ratio) summaries over the regular layer cells, each `None` without its
/// array or without a cell to measure.
pub fn target_ratios(mesh: &Mesh) -> (Option<RatioSummary>, Option<RatioSummary>) {
    let Some(region) = mesh.cell_int(names::REGION) else { return (None, None) };
    let height_target = mesh.cell_float(names::TARGET_HEIGHT);
    let width_target = mesh
        .cell_float(names::TARGET_WIDTH)
        .filter(|_| mesh.cell_data.get(names::TARGET_WIDTH).is_some_and(|a| a.components() == 2));
    let mut heights = Vec::new();
    let mut widths = Vec::new();
    let point = |v: usize| mesh.points[v];
    let level = mesh.point_int(names::LEVEL).filter(|_| mesh.dimension == 3);
    for c in 0..mesh.cell_count() {
        if region[c] != Region::WallLayer.code() {
            continue;
        }
        let v = mesh.cell(c);
        let kind = mesh.cell_types[c];
        if let Some(level) = level {
            if let (Some(h), Some(t)) = (height_by_level(mesh, c, level), height_target.map(|t| t[c])) {
                if t > 0.0 && t.is_finite() {
                    heights.push(h / t);
                }
            }
            continue;
        }
        if kind == CellType::Triangle {
            continue; // a fan segment's first-layer triangle
        }
        let (Some(bottom), Some(top)) = (layer_cell_bottom(kind), layer_cell_top(kind)) else { continue };
        let corners = |side: &[usize]| -> Vec<P3> { side.iter().map(|&k| point(v[k])).collect() };
        let (bottom, top) = (corners(bottom), corners(top));
        if let Some(h) = height_target.map(|t| t[c]).filter(|&t| t > 0.0 && t.is_finite()) {
            heights.push(distance(centroid(&bottom), centroid(&top)) / h);
        }
        if let (Some(w), CellType::Quad) = (width_target, mesh.cell_types[c]) {
            for (length, target) in
                [(distance(bottom[0], bottom[1]), w[2 * c]), (distance(top[0], top[1]), w[2 * c + 1])]
            {
                if target > 0.0 && target.is_finite() {
                    widths.push(length / target);
                }
            }
        }
    }
    (summary(&heights), summary(&widths))
}

/// Distance between the centroids of a cell's points at its lowest and at its highest `level`
/// (`None` when they are one level or a point has no level).
fn height_by_level(mesh: &Mesh, c: usize, level: &[i32]) -> Option<f64> {
    let cell = mesh.cell(c);
    if cell.iter().any(|&v| level[v] < 0) {
        return None;
    }
    let lowest = cell.iter().map(|&v| level[v]).min()?;
    let highest = cell.iter().map(|&v| level[v]).max()?;
    if lowest == highest {
        return None;
    }
    let at = |l: i32| -> Vec<P3> { cell.iter().filter(|&&v| level[v] == l).map(|&v| mesh.points[v]).collect() };
    Some(distance(centroid(&at(lowest)), centroid(&at(highest))))
}

fn triangle_area(t: [P3; 3]) -> f64 {
    0.5 * norm(cross(sub(t[1], t[0]), sub(t[2], t[0])))
}

/// Summary of √(area / facet area) / s over the bottoms and tops of the regular wedges of the
/// real facets `facets` (source → its corners), `None` without the array or a wedge to measure.
pub fn target_scale_ratio(mesh: &Mesh, facets: &HashMap<i32, [P3; 3]>) -> Option<RatioSummary> {
    let region = mesh.cell_int(names::REGION)?;
    let source = mesh.cell_int(names::SOURCE)?;
    let scale = mesh.cell_float(names::TARGET_SCALE).filter(|_| mesh.cell_data.get(names::TARGET_SCALE).is_some_and(|a| a.components() == 2))?;
    let mut ratios = Vec::new();
    for c in 0..mesh.cell_count() {
        if region[c] != Region::WallLayer.code() || mesh.cell_types[c] != CellType::Wedge {
            continue;
        }
        let Some(&facet) = facets.get(&source[c]) else { continue };
        let facet_area = triangle_area(facet);
        if !(facet_area > 0.0) {
            continue;
        }
        let v = mesh.cell(c);
        let (Some(bottom), Some(top)) = (layer_cell_bottom(CellType::Wedge), layer_cell_top(CellType::Wedge)) else {
            continue;
        };
        for (side, target) in [(bottom, scale[2 * c]), (top, scale[2 * c + 1])] {
            if target > 0.0 && target.is_finite() {
                let area = triangle_area(std::array::from_fn(|k| mesh.points[v[side[k]]]));
                ratios.push((area / facet_area).sqrt() / target);
            }
        }
    }
    summary(&ratios)
}
