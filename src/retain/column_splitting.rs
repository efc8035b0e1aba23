//! Splitting the layer columns whose top edge is too long for the passage in front of it
//! (bl-retain, after the retention layer is gone).
//!
//! The fill may not split a front edge alone (the quad under it would get a hanging node), so a
//! fill triangle standing on a front edge of length L that faces another front at distance g has
//! an angle of about atan(g / L) at worst: below 20° where L > 2.75·g. Where the layers of two
//! walls meet in a narrow gap (crmhl's slat and flap gaps: g 0.05–0.1 under front edges of
//! 0.2–0.3) no fill can reach 20°. Splitting the whole column instead — every level edge at its
//! midpoint, from the top down to the wall segment — halves the front edge without a hanging node:
//! each quad becomes two quads (a quad valid by the 4-triangle rule is strictly convex, so the two
//! halves are too), a fan's first-layer triangle two triangles, the wall segment two segments at
//! its midpoint (the wall's polyline is unchanged). The right half gets a new `source` (wall
//! segment) and `column`. Repeated for a few rounds, since halving once may not be enough.

use crate::error::StageError;
use crate::formats::{names, Array, CellType, Mesh, Region};
use crate::quality::skewness::{equiangle_skewness, planar_corner_angles};
use crate::geometry::spatial_index::BoxTree;
use crate::geometry::vec2::{distance, left_normal, sub, unit};
use crate::geometry::segment::{point_segment_distance, segment_distance};
use crate::retain::retain_2d::along_loops;
use std::collections::{BTreeSet, HashMap};

/// The split ratio bl-retain uses unless told otherwise: a fill triangle on an edge 2.5 × its gap
/// has angles of about atan(1 / 2.5) ≈ 22°, above the fill's 20°.
pub const DEFAULT_SPLIT_RATIO: f64 = 2.5;
/// Rounds of measuring and splitting.
const ROUNDS: usize = 3;
/// A column with a quad more skewed than this is not split: the skewed quads of a sharp notch's
/// tip would count twice (IMR: quad p99 0.54 → 0.76 when they were), and the fill's angles at
/// such a tip are exempt anyway (fluid-side angle < 40°).
const MAX_SPLIT_SKEWNESS: f64 = 0.7;

/// What [`split_long_front_columns`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ColumnSplits {
    pub columns_split: usize,
    pub rounds: usize,
}

/// Splits every column whose front edge is longer than `ratio` × the gap in front of it (the
/// distance from the edge to the nearest facing front edge — on another loop, far along its own,
/// or folded back towards it across a funnel — or from its midpoint to the far field), in rounds
/// (see the module comment), except columns with a quad skewed past [`MAX_SPLIT_SKEWNESS`].
/// `ratio` ≤ 0 does nothing.
pub fn split_long_front_columns(mesh: &mut Mesh, ratio: f64) -> Result<ColumnSplits, StageError> {
    let mut outcome = ColumnSplits::default();
    if !(ratio > 0.0) {
        return Ok(outcome);
    }
    for _ in 0..ROUNDS {
        let sources = columns_to_split(mesh, ratio).map_err(StageError::bad_input)?;
        if sources.is_empty() {
            break;
        }
        outcome.rounds += 1;
        outcome.columns_split += sources.len();
        split_columns(mesh, &sources).map_err(StageError::bad_input)?;
    }
    Ok(outcome)
}

/// The `source` of every layer column whose front edge is too long for its gap.
fn columns_to_split(mesh: &Mesh, ratio: f64) -> Result<BTreeSet<i32>, String> {
    let regions = mesh.regions().ok_or("no 'region' cell array")?;
    let source = mesh.cell_int(names::SOURCE).ok_or("no 'source' cell array")?;
    let points: Vec<[f64; 2]> = mesh.points.iter().map(|p| [p[0], p[1]]).collect();
    let lines = |r: Region| -> Vec<usize> {
        (0..mesh.cell_count()).filter(|&c| mesh.cell_types[c] == CellType::Line && regions[c] == Some(r)).collect()
    };
    let front = lines(Region::Front);
    let mut outer = lines(Region::FarField);
    outer.extend(lines(Region::Boundary));
    let edge = |c: usize| [mesh.cell(c)[0], mesh.cell(c)[1]];
    let length = |e: [usize; 2]| distance(points[e[0]], points[e[1]]);
    // only gaps below l / ratio matter: the spatial index of every front and outer segment finds
    // the candidates within that distance of each front edge
    let segments: Vec<[usize; 2]> = front.iter().chain(&outer).map(|&c| edge(c)).collect();
    let along = along_loops(&points, &segments[..front.len()]);
    let index: BoxTree<2> = BoxTree::of_segments(&points, &segments);
    let mut out = BTreeSet::new();
    for (k, &f) in front.iter().enumerate() {
        let e = segments[k];
        let l = length(e);
        let reach = l / ratio;
        let mid = [0.5 * (points[e[0]][0] + points[e[1]][0]), 0.5 * (points[e[0]][1] + points[e[1]][1])];
        let (loop_e, s_e, perimeter) = along[k];
        let normal_e = unit_left_normal(points[e[0]], points[e[1]]);
        let near = index.overlapping(&index.bounds(k).expanded(reach));
        let too_close = near.into_iter().any(|j| {
            let g = segments[j];
            if j >= front.len() {
                // the far field or another outer boundary: no layers on its side
                return point_segment_distance(mid, points[g[0]], points[g[1]]) < reach;
            }
            if g[0] == e[0] || g[0] == e[1] || g[1] == e[0] || g[1] == e[1] {
                return false;
            }
            let d = segment_distance(points[e[0]], points[e[1]], points[g[0]], points[g[1]]);
            if d >= reach {
                return false;
            }
            let (loop_g, s_g, _) = along[j];
            let apart = (s_g - s_e).rem_euclid(perimeter).min((s_e - s_g).rem_euclid(perimeter));
            // near along the same front, g still faces e across the cavity where the front
            // folds back on itself (a funnel at the tip of a V): g in front of e, turned
            // more than 120° against it; around a convex fan neighbours turn away instead
            let mid_g = [0.5 * (points[g[0]][0] + points[g[1]][0]), 0.5 * (points[g[0]][1] + points[g[1]][1])];
            let normal_g = unit_left_normal(points[g[0]], points[g[1]]);
            let in_front = (mid_g[0] - mid[0]) * normal_e[0] + (mid_g[1] - mid[1]) * normal_e[1] > 0.0;
            let folded = in_front && normal_e[0] * normal_g[0] + normal_e[1] * normal_g[1] < -0.5;
            loop_g != loop_e || apart > 2.0 * d + l || folded
        });
        if too_close && source[f] >= 0 {
            out.insert(source[f]);
        }
    }
    // columns already skewed past MAX_SPLIT_SKEWNESS (at a notch's tip) are left whole
    let mut worst: HashMap<i32, f64> = HashMap::new();
    for c in (0..mesh.cell_count()).filter(|&c| regions[c] == Some(Region::WallLayer) && mesh.cell_types[c] == CellType::Quad) {
        let corners: Vec<[f64; 3]> = mesh.cell(c).iter().map(|&v| mesh.points[v]).collect();
        let skewness = equiangle_skewness(&planar_corner_angles(&corners), 90.0);
        let entry = worst.entry(source[c]).or_insert(0.0);
        *entry = entry.max(skewness);
    }
    out.retain(|s| worst.get(s).copied().unwrap_or(0.0) <= MAX_SPLIT_SKEWNESS);
    Ok(out)
}

/// Splits the columns grown from the wall segments `sources` (see the module comment).
fn split_columns(mesh: &mut Mesh, sources: &BTreeSet<i32>) -> Result<(), String> {
    let regions = mesh.regions().ok_or("no 'region' cell array")?;
    let source = mesh.cell_int(names::SOURCE).ok_or("no 'source' cell array")?.to_vec();
    let layer = mesh.cell_int(names::LAYER).ok_or("no 'layer' cell array")?.to_vec();
    let mut next_source = source.iter().copied().max().unwrap_or(-1) + 1;
    let mut next_column = mesh.point_int(names::COLUMN).ok_or("no 'column' point array")?.iter().copied().max().unwrap_or(-1) + 1;

    // the new source and column of each split segment, and its midpoints by level edge
    let mut new_source: HashMap<i32, i32> = HashMap::new();
    let mut new_column: HashMap<i32, i32> = HashMap::new();
    for &s in sources {
        new_source.insert(s, next_source);
        new_column.insert(s, next_column);
        next_source += 1;
        next_column += 1;
    }
    let mut midpoint: HashMap<(usize, usize), usize> = HashMap::new();
    let mut add_midpoint = |mesh: &mut Mesh, a: usize, b: usize, column: i32, on_wall: bool| -> usize {
        let key = (a.min(b), a.max(b));
        if let Some(&m) = midpoint.get(&key) {
            return m;
        }
        let (p, q) = (mesh.points[a], mesh.points[b]);
        mesh.points.push([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])]);
        let m = mesh.points.len() - 1;
        for (name, array) in mesh.point_data.iter_mut() {
            extend_point_array(name, array, a, b, column, on_wall);
        }
        midpoint.insert(key, m);
        m
    };

    // which wall/front lines belong to a split column: the layer-0 bottom edge and the top edge
    let is_split = |c: usize| source[c] >= 0 && sources.contains(&source[c]);
    let mut line_owner: HashMap<(usize, usize), i32> = HashMap::new();
    for c in (0..mesh.cell_count()).filter(|&c| is_split(c) && regions[c] == Some(Region::WallLayer)) {
        let v = mesh.cell(c).to_vec();
        if layer[c] == 0 && mesh.cell_types[c] == CellType::Quad {
            line_owner.insert((v[0].min(v[1]), v[0].max(v[1])), source[c]);
        }
    }

    let old = mesh.clone();
    mesh.cell_types.clear();
    mesh.connectivity.clear();
    mesh.offsets = vec![0];
    let mut kept: Vec<(usize, Option<i32>)> = Vec::with_capacity(old.cell_count() + 64);
    for c in 0..old.cell_count() {
        let v = old.cell(c).to_vec();
        let kind = old.cell_types[c];
        let layer_cell = regions[c] == Some(Region::WallLayer) && is_split(c);
        let line_source = match (kind, regions[c]) {
            (CellType::Line, Some(Region::Front)) if is_split(c) => Some(source[c]),
            (CellType::Line, Some(Region::Wall)) => line_owner.get(&(v[0].min(v[1]), v[0].max(v[1]))).copied(),
            _ => None,
        };
        match (kind, layer_cell, line_source) {
            (CellType::Quad, true, _) => {
                let s = source[c];
                let column = new_column[&s];
                let bottom = add_midpoint(mesh, v[0], v[1], column, layer[c] == 0);
                let top = add_midpoint(mesh, v[3], v[2], column, false);
                mesh.push_cell(CellType::Quad, &[v[0], bottom, top, v[3]]);
                kept.push((c, None));
                mesh.push_cell(CellType::Quad, &[bottom, v[1], v[2], top]);
                kept.push((c, Some(new_source[&s])));
            }
            (CellType::Triangle, true, _) => {
                // a fan's first-layer triangle (i0, j1, i1): split its top edge j1-i1
                let s = source[c];
                let top = add_midpoint(mesh, v[2], v[1], new_column[&s], false);
                mesh.push_cell(CellType::Triangle, &[v[0], top, v[2]]);
                kept.push((c, None));
                mesh.push_cell(CellType::Triangle, &[v[0], v[1], top]);
                kept.push((c, Some(new_source[&s])));
            }
            (CellType::Line, _, Some(s)) => {
                let on_wall = regions[c] == Some(Region::Wall);
                let m = add_midpoint(mesh, v[0], v[1], new_column[&s], on_wall);
                // wall (i0 -> j0) and front (i_N -> j_N) lines run like the column's quads, so
                // the piece at v[0] belongs to the left half, which keeps the old source
                mesh.push_cell(CellType::Line, &[v[0], m]);
                kept.push((c, None));
                mesh.push_cell(CellType::Line, &[m, v[1]]);
                kept.push((c, Some(new_source[&s])));
            }
            _ => {
                mesh.push_cell(kind, &v);
                kept.push((c, None));
            }
        }
    }
    // cell arrays: each piece copies its cell's tuple; the right half takes the new source, and
    // both halves of a layer cell half of its target widths
    let halved: Vec<bool> = kept.iter().map(|&(c, _)| regions[c] == Some(Region::WallLayer) && is_split(c)).collect();
    for (name, array) in old.cell_data.iter() {
        let mut out = match array {
            Array::Int { components, .. } => Array::Int { components: *components, values: Vec::new() },
            Array::Float { components, .. } => Array::Float { components: *components, values: Vec::new() },
        };
        for (&(c, right), &halves) in kept.iter().zip(&halved) {
            match (array, &mut out) {
                (Array::Int { components, values }, Array::Int { values: o, .. }) => {
                    let tuple = &values[c * components..(c + 1) * components];
                    if name == names::SOURCE && tuple[0] >= 0 {
                        o.push(right.unwrap_or(tuple[0]));
                    } else {
                        o.extend_from_slice(tuple);
                    }
                }
                (Array::Float { components, values }, Array::Float { values: o, .. }) => {
                    let tuple = &values[c * components..(c + 1) * components];
                    if name == names::TARGET_WIDTH && halves {
                        o.extend(tuple.iter().map(|w| 0.5 * w));
                    } else {
                        o.extend_from_slice(tuple);
                    }
                }
                _ => unreachable!("same variant"),
            }
        }
        mesh.cell_data.insert(name.clone(), out);
    }
    Ok(())
}

/// Appends the midpoint's tuple to a point array: floats averaged (a unit normal renormalised),
/// `column` the new column, `wall_vertex` 1 on the wall and 0 above, other integers copied.
fn extend_point_array(name: &str, array: &mut Array, a: usize, b: usize, column: i32, on_wall: bool) {
    match array {
        Array::Int { components, values } => {
            let k = *components;
            let tuple: Vec<i32> = match name {
                names::COLUMN => vec![column; k],
                names::WALL_VERTEX => vec![if on_wall { 1 } else { 0 }; k],
                _ => values[a * k..(a + 1) * k].to_vec(),
            };
            values.extend(tuple);
        }
        Array::Float { components, values } => {
            let k = *components;
            let mut tuple: Vec<f64> = (0..k).map(|r| 0.5 * (values[a * k + r] + values[b * k + r])).collect();
            if name == names::NORMAL {
                let n = tuple.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n > 0.0 {
                    tuple.iter_mut().for_each(|x| *x /= n);
                }
            }
            values.extend(tuple);
        }
    }
}

/// Unit normal on the left of a → b (into the cavity for a front line); zero for a point.
fn unit_left_normal(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    unit(left_normal(sub(b, a))).unwrap_or([0.0, 0.0])
}
