//! bl-retain (DESIGN.md pipeline; paper §4: the retention layer only protects the layers during
//! the iterations and is discarded): drops the air mesh and the retention layer, merges the
//! coincident virtual copies of wall vertices, and writes the cavity boundary — the top of the
//! remaining layers — as front lines. Also the narrowest passage between fronts, the width the
//! fill has to mesh.

use crate::error::StageError;
use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::top_edge;
use crate::geometry::loops::{chains, Travel};
use crate::geometry::segment::{plain_distance, segment_distance};
use crate::geometry::spatial_index::{BoxTree, Bounds};
use crate::layered::mesh_cells::{self, CellTags};
use std::collections::{BTreeMap, HashMap};
use std::fmt;

/// The input is not a layered mesh: `why` says what is missing.
fn not_layered(why: impl fmt::Display) -> StageError {
    StageError::bad_input(format!("not a layered mesh ({why}): run bl-initial/bl-iterate first"))
}

/// The layers without the air and the retention layer, coincident wall copies merged, with front
/// lines (region 6, fluid on the left, `source` = the wall segment, marker 0) along the top of the
/// remaining layers. Points only the dropped cells used are removed (indices renumbered).
pub fn retain(mesh: &Mesh) -> Result<Mesh, StageError> {
    if mesh.dimension != 2 {
        return Err(StageError::bad_input(format!("bl-retain needs a 2D mesh, got dimension {}", mesh.dimension)));
    }
    let regions = mesh_cells::cell_regions(mesh).map_err(not_layered)?;
    let layer = mesh.cell_int(names::LAYER).ok_or_else(|| not_layered("no 'layer' cell array"))?;
    let source = mesh.cell_int(names::SOURCE).ok_or_else(|| not_layered("no 'source' cell array"))?;

    let mut out = mesh.clone();
    mesh_cells::retain_cells(&mut out, |i| {
        !matches!(regions[i], Some(Region::Air | Region::Retention | Region::Front | Region::Fill))
    });
    merge_wall_copies(&mut out);

    // The top cell of every column of cells (one per wall segment) gives a front edge.
    let regions = mesh_cells::cell_regions(&out).map_err(not_layered)?;
    let layer_out = out.cell_int(names::LAYER).unwrap_or(layer).to_vec();
    let source_out = out.cell_int(names::SOURCE).unwrap_or(source).to_vec();
    let mut top_of_segment: BTreeMap<i32, usize> = BTreeMap::new();
    for i in 0..out.cell_count() {
        if regions[i] != Some(Region::WallLayer) {
            continue;
        }
        let best = top_of_segment.entry(source_out[i]).or_insert(i);
        if layer_out[i] > layer_out[*best] {
            *best = i;
        }
    }
    if top_of_segment.is_empty() {
        return Err(not_layered("no wall-layer cells below the retention layer"));
    }
    let mut front = Vec::with_capacity(top_of_segment.len());
    for (&segment, &cell) in &top_of_segment {
        let c = out.cell(cell);
        let kind = out.cell_types[cell];
        let edge = top_edge(kind, c)
            .ok_or_else(|| not_layered(format!("layer cell {cell} is a {}", kind.name())))?;
        front.push((segment, edge));
    }
    check_closed(&front.iter().map(|f| f.1).collect::<Vec<_>>())?;
    for (segment, edge) in front {
        let tags = CellTags { region: Region::Front, layer: -1, source: segment, marker: 0 };
        mesh_cells::push_tagged_cell(&mut out, CellType::Line, &edge, tags);
    }
    mesh_cells::drop_unused_points(&mut out);
    Ok(out)
}

/// Merges wall points at exactly the same position (a vertex and its virtual fan copies) into the
/// real wall vertex (`wall_vertex` = 1, else the lowest index), then drops the cells that became
/// degenerate (zero-length wall lines) and turns quads with a repeated vertex into triangles.
fn merge_wall_copies(mesh: &mut Mesh) {
    let regions = mesh.regions().unwrap_or_default();
    let wall_vertex = mesh.point_int(names::WALL_VERTEX).map(<[i32]>::to_vec);
    let mut candidate = vec![false; mesh.point_count()];
    if let Some(w) = &wall_vertex {
        for (i, &flag) in w.iter().enumerate() {
            candidate[i] |= flag >= 1;
        }
    }
    for i in 0..mesh.cell_count() {
        if regions.get(i) == Some(&Some(Region::Wall)) {
            for &v in mesh.cell(i) {
                candidate[v] = true;
            }
        }
    }
    let mut by_position: HashMap<[u64; 2], usize> = HashMap::new();
    let mut target: Vec<usize> = (0..mesh.point_count()).collect();
    let is_real = |i: usize| wall_vertex.as_ref().is_none_or(|w| w[i] == 1);
    for i in (0..mesh.point_count()).filter(|&i| candidate[i]) {
        let p = mesh.points[i];
        let key = [(p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits()];
        let rep = *by_position.entry(key).or_insert(i);
        if rep != i && is_real(i) && !is_real(rep) {
            // Prefer the real wall vertex as the representative.
            by_position.insert(key, i);
        }
    }
    for i in (0..mesh.point_count()).filter(|&i| candidate[i]) {
        let p = mesh.points[i];
        target[i] = by_position[&[(p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits()]];
    }
    if target.iter().enumerate().all(|(i, &t)| i == t) {
        return;
    }
    for v in mesh.connectivity.iter_mut() {
        *v = target[*v];
    }
    // Rebuild cells without repeated vertices.
    let mut cleaned = Vec::with_capacity(mesh.cell_count());
    for i in 0..mesh.cell_count() {
        let c = mesh.cell(i);
        let mut distinct: Vec<usize> = Vec::with_capacity(c.len());
        for (k, &v) in c.iter().enumerate() {
            if v != c[(k + c.len() - 1) % c.len()] {
                distinct.push(v);
            }
        }
        let kind = match (mesh.cell_types[i], distinct.len()) {
            (CellType::Quad, 3) => Some(CellType::Triangle),
            (kind, n) if n == kind.vertex_count() && c.len() == n => Some(kind),
            _ => None,
        };
        cleaned.push(kind.map(|k| (k, distinct)));
    }
    let keep: Vec<bool> = cleaned.iter().map(Option::is_some).collect();
    let mut rebuilt = mesh.clone();
    rebuilt.cell_types.clear();
    rebuilt.connectivity.clear();
    rebuilt.offsets = vec![0];
    for (kind, vertices) in cleaned.iter().flatten() {
        rebuilt.push_cell(*kind, vertices);
    }
    let kept: Vec<usize> = (0..keep.len()).filter(|&i| keep[i]).collect();
    for (name, array) in &mesh.cell_data {
        rebuilt.cell_data.insert(name.clone(), mesh_cells::select_tuples(array, &kept));
    }
    *mesh = rebuilt;
}

/// Every vertex of the directed edges starts exactly one edge and ends exactly one.
fn check_closed(edges: &[[usize; 2]]) -> Result<(), StageError> {
    let mut out_degree: HashMap<usize, i32> = HashMap::new();
    let mut in_degree: HashMap<usize, i32> = HashMap::new();
    for e in edges {
        *out_degree.entry(e[0]).or_default() += 1;
        *in_degree.entry(e[1]).or_default() += 1;
    }
    for (&v, &d) in out_degree.iter().chain(in_degree.iter()) {
        let (o, i) = (out_degree.get(&v).copied().unwrap_or(0), in_degree.get(&v).copied().unwrap_or(0));
        if o != 1 || i != 1 {
            return Err(StageError::bad_input(format!(
                "the top of the layers is not a set of closed loops: point {v} starts {o} and ends {i} front edges ({d})"
            )));
        }
    }
    Ok(())
}

/// The narrowest passage between fronts and the front lines that realise it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Passage {
    pub distance: f64,
    /// Cell indices of the two front lines.
    pub cells: [usize; 2],
}

/// Minimum distance between front edges (region 6 lines) that face each other across the fluid:
/// edges sharing no vertex and, on the same loop, further apart along the front than twice their
/// distance (otherwise the closest "passage" would be two edges around one fan corner, a distance
/// of the fan's own edge length). Infinity when there is no such pair.
pub fn narrowest_passage(mesh: &Mesh) -> f64 {
    narrowest_front_pair(mesh).map_or(f64::INFINITY, |p| p.distance)
}

/// The narrowest passage and the front lines that realise it.
pub fn narrowest_front_pair(mesh: &Mesh) -> Option<Passage> {
    let regions = mesh.regions()?;
    let cells: Vec<usize> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Front) && mesh.cell_types[i] == CellType::Line)
        .collect();
    let edges: Vec<[usize; 2]> = cells.iter().map(|&i| [mesh.cell(i)[0], mesh.cell(i)[1]]).collect();
    let points: Vec<[f64; 2]> = mesh.points.iter().map(|p| [p[0], p[1]]).collect();
    closest_facing(&points, &edges).map(|(distance, a, b)| Passage { distance, cells: [cells[a], cells[b]] })
}

/// Position of each edge along its loop: (loop id, arc length at its start, loop perimeter);
/// the edges of an open chain count as one loop of the chain's length.
pub(crate) fn along_loops(points: &[[f64; 2]], edges: &[[usize; 2]]) -> Vec<(usize, f64, f64)> {
    let mut result = vec![(usize::MAX, 0.0, 0.0); edges.len()];
    for (loop_id, chain) in chains(edges, Travel::Directed).iter().enumerate() {
        let mut arc = 0.0;
        for &e in &chain.edges {
            result[e] = (loop_id, arc, 0.0);
            arc += plain_distance(points[edges[e][0]], points[edges[e][1]]);
        }
        for &e in &chain.edges {
            result[e].2 = arc;
        }
    }
    result
}

/// Closest pair of segments that face each other (see [`narrowest_passage`]): the pairs whose
/// boxes come within r of each other, r doubled until a pair within r is found (any pair closer
/// than r has overlapping r-expanded boxes). Returns (distance, edge index, edge index).
pub fn closest_facing(points: &[[f64; 2]], edges: &[[usize; 2]]) -> Option<(f64, usize, usize)> {
    if edges.len() < 2 {
        return None;
    }
    let along = along_loops(points, edges);
    let length: Vec<f64> = edges.iter().map(|e| plain_distance(points[e[0]], points[e[1]])).collect();
    let facing = |i: usize, j: usize, d: f64| {
        let (e, f) = (edges[i], edges[j]);
        if e[0] == f[0] || e[0] == f[1] || e[1] == f[0] || e[1] == f[1] {
            return false;
        }
        let ((li, si, perimeter), (lj, sj, _)) = (along[i], along[j]);
        if li != lj {
            return true;
        }
        let forward = (sj - (si + length[i])).rem_euclid(perimeter);
        let backward = (si - (sj + length[j])).rem_euclid(perimeter);
        forward.min(backward) > 2.0 * d
    };
    let index: BoxTree<2> = BoxTree::of_segments(points, edges);
    let all = Bounds::of_points(edges.iter().flatten().map(|&v| &points[v]));
    let diagonal = ((all.hi[0] - all.lo[0]).powi(2) + (all.hi[1] - all.lo[1]).powi(2)).sqrt();
    let mean_length = length.iter().sum::<f64>() / edges.len() as f64;
    let mut r = mean_length.max(diagonal * 1e-9).max(f64::MIN_POSITIVE);
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..edges.len() {
            for j in index.overlapping(&index.bounds(i).expanded(r)).into_iter().filter(|&j| j > i) {
                let (e, f) = (edges[i], edges[j]);
                let d = segment_distance(points[e[0]], points[e[1]], points[f[0]], points[f[1]]);
                if best.is_none_or(|b| d < b.0) && facing(i, j, d) {
                    best = Some((d, i, j));
                }
            }
        }
        match best {
            Some(b) if b.0 <= r => return Some(b),
            _ if r > 2.0 * diagonal => return best,
            _ => r *= 2.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_shapes::square;
    use crate::geometry::segment::segment_distance;

    #[test]
    fn arc_positions_run_along_each_loop() {
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, [0.0, 0.0], 0.5, 4, false);
        square(&mut points, &mut edges, [3.0, 0.0], 1.0, 2, true);
        let along = along_loops(&points, &edges);
        for (k, &(id, arc, perimeter)) in along.iter().enumerate() {
            if k < 16 {
                assert_eq!((id, perimeter), (0, 4.0));
                assert!((arc - 0.25 * k as f64).abs() < 1e-12, "edge {k} at {arc}");
            } else {
                assert_eq!((id, perimeter), (1, 8.0));
            }
        }
    }

    #[test]
    fn closest_facing_pair_is_the_gap_between_loops_not_a_corner() {
        // two bodies 0.3 apart; each loop's own edges are much closer to each other (0 at their
        // shared vertices, 0.25 across a corner) but never count
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, [0.0, 0.0], 0.5, 4, true);
        square(&mut points, &mut edges, [1.3, 0.1], 0.5, 5, true);
        let (d, i, j) = closest_facing(&points, &edges).unwrap();
        assert!((d - 0.3).abs() < 1e-12, "{d}");
        assert!(i < 16 && j >= 16, "one edge on each loop: {i} {j}");
        // the brute force over all pairs on different loops agrees
        let brute = (0..16)
            .flat_map(|a| (16..edges.len()).map(move |b| (a, b)))
            .map(|(a, b)| segment_distance(points[edges[a][0]], points[edges[a][1]], points[edges[b][0]], points[edges[b][1]]))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(d, brute);
        // a single convex loop faces nothing: across it the way around is at most twice the gap
        let (mut one, mut one_edges) = (Vec::new(), Vec::new());
        square(&mut one, &mut one_edges, [0.0, 0.0], 0.5, 4, true);
        assert_eq!(closest_facing(&one, &one_edges), None);
    }
}
