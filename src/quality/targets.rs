//! How closely the regular layer cells match the targets bl-target (and bl-iterate's eq. 2)
//! stored on them: each cell's height over its `target_height`, and in 2D each quad's bottom and
//! top edge lengths over its `target_width` pair — the shape the rigid-mapping energy pulls the
//! cells towards (DESIGN.md, "Target width" and "Layer heights and eq. 2").
//!
//! A cell's height is the distance between the centroids of its bottom and top
//! ([`layer_cell_bottom`], [`layer_cell_top`]: quad edges (0, 1) and (3, 2); wedge faces (0, 1, 2)
//! and (3, 4, 5)). Virtual segments' first-layer triangles and targets that are not positive are
//! left out.

use crate::geometry::vec3::{centroid, distance, P3};
use super::report::RatioSummary;
use super::stats::{median_sorted, sorted};
use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::{layer_cell_bottom, layer_cell_top};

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
    for c in 0..mesh.cell_count() {
        if region[c] != Region::WallLayer.code() {
            continue;
        }
        let v = mesh.cell(c);
        let kind = mesh.cell_types[c];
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
