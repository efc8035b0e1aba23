//! Narrowest passage of a 2D mesh: the smallest gap across the top front, where the
//! front faces itself — in a slot, between two bodies, or in a sharp concave corner.
//!
//! The front is the mesh's `region` front lines when it has them (bl-retain onwards), else the top
//! edges of each segment's highest regular layer cell. Two front edges that share a vertex are
//! neighbours; but edges two apart on a fine front are also as close as one edge length, so
//! "non-adjacent" is made precise by the way along the front: a pair of closest points p, q counts
//! as a passage when they lie on different front loops, or when the shorter way from p to q along
//! their loop is more than `ARC_FACTOR` times |pq|. Along a smooth front the two are about equal;
//! across a U-turn of the front they differ by at least π/2; across a slot much more. Concave
//! corners sharper than about 53° (cot(θ/2) > 2) count as passages too — they are narrowings.
//!
//! Broad phase: the spatial index of the edges' boxes; all pairs within r are examined exactly,
//! with r doubled from the mean edge length until a passage is found or r reaches the cap: `MAX_SEARCH_FRACTION` of the front's extent or `MAX_SEARCH_EDGES` median front edge
//! lengths, whichever is smaller. Edge pairs farther than r apart can never beat a pair found
//! within r. The cap bounds the cost where the front never faces itself (a convex loop, where
//! every round finds only neighbours along the front): a gap that wide is no narrow passage and is
//! reported as none.

use crate::geometry::loops::{self, Travel};
use crate::geometry::segment::closest_points;
use crate::geometry::vec3::{distance, P3};
use super::report::{FrontSource, NarrowestPassage};
use super::stats::{median_sorted, sorted};
use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::top_edge;
use crate::geometry::spatial_index::{BoxTree, Bounds};
use std::collections::BTreeMap;

/// Arc length along the front / straight distance above which two closest points form a passage.
pub const ARC_FACTOR: f64 = 2.0;

/// Largest gap searched, as a fraction of the front's extent (its bounding box's longer side).
pub const MAX_SEARCH_FRACTION: f64 = 0.25;

/// Largest gap searched, in median front edge lengths.
pub const MAX_SEARCH_EDGES: f64 = 200.0;

struct FrontEdge {
    a: usize,
    b: usize,
    /// The mesh cell it comes from (the front line, or the layer cell it tops).
    cell: usize,
}

/// Top front edges and where they come from, or `None` if the mesh has neither.
fn front_edges(mesh: &Mesh) -> Option<(Vec<FrontEdge>, FrontSource)> {
    let region = mesh.cell_int(names::REGION)?;
    let lines: Vec<FrontEdge> = (0..mesh.cell_count())
        .filter(|&c| mesh.cell_types[c] == CellType::Line && region[c] == Region::Front.code())
        .map(|c| FrontEdge { a: mesh.cell(c)[0], b: mesh.cell(c)[1], cell: c })
        .collect();
    if !lines.is_empty() {
        return Some((lines, FrontSource::FrontCells));
    }
    let layer = mesh.cell_int(names::LAYER)?;
    let source = mesh.cell_int(names::SOURCE)?;
    // The highest regular layer cell of every segment, virtual ones included (they close the front).
    let mut top: BTreeMap<i32, (i32, usize)> = BTreeMap::new();
    for c in 0..mesh.cell_count() {
        if region[c] != Region::WallLayer.code() || source[c] < 0 || layer[c] < 0 {
            continue;
        }
        let e = top.entry(source[c]).or_insert((layer[c], c));
        if layer[c] > e.0 {
            *e = (layer[c], c);
        }
    }
    let edges: Vec<FrontEdge> = top
        .values()
        .filter_map(|&(_, c)| {
            // a → b against the wall's direction (the measure does not depend on it)
            let [b, a] = top_edge(mesh.cell_types[c], mesh.cell(c))?;
            Some(FrontEdge { a, b, cell: c })
        })
        .collect();
    (!edges.is_empty()).then_some((edges, FrontSource::TopLayer))
}

/// Where each edge lies along its front chain: chain id, arc position of its start `a`, whether
/// the chain walks it from `a` to `b`, and each chain's length if it is a closed loop.
struct Chains {
    chain: Vec<usize>,
    start: Vec<f64>,
    forward: Vec<bool>,
    loop_length: Vec<Option<f64>>,
}

impl Chains {
    fn build(edges: &[FrontEdge], len: &[f64]) -> Chains {
        let m = edges.len();
        let pairs: Vec<[usize; 2]> = edges.iter().map(|e| [e.a, e.b]).collect();
        let mut chains = Chains {
            chain: vec![usize::MAX; m],
            start: vec![0.0; m],
            forward: vec![true; m],
            loop_length: Vec::new(),
        };
        for (id, found) in loops::chains(&pairs, Travel::Undirected).iter().enumerate() {
            // arc positions from the start of the edge the chain was started from: forward
            // positive, backward negative
            let mut place = |k: usize, position: f64| {
                let e = found.edges[k];
                chains.chain[e] = id;
                chains.forward[e] = edges[e].a == found.vertices[k];
                chains.start[e] = if chains.forward[e] { position } else { position + len[e] };
            };
            let mut position = 0.0;
            for k in found.start..found.edges.len() {
                place(k, position);
                position += len[found.edges[k]];
            }
            let total = position;
            let mut position = 0.0;
            for k in (0..found.start).rev() {
                position -= len[found.edges[k]];
                place(k, position);
            }
            chains.loop_length.push(found.closed.then_some(total));
        }
        chains
    }

    /// Arc position of the point at parameter t ∈ [0, 1] from a to b on edge e.
    fn position(&self, e: usize, t: f64, len: f64) -> f64 {
        if self.forward[e] {
            self.start[e] + t * len
        } else {
            self.start[e] - t * len
        }
    }

    /// The arc interval an edge covers along its chain.
    fn interval(&self, e: usize, len: f64) -> (f64, f64) {
        let end = self.position(e, 1.0, len);
        (self.start[e].min(end), self.start[e].max(end))
    }

    /// An upper bound of `arc_between` over all points of two edges.
    fn max_arc(&self, e1: usize, e2: usize, len: &[f64]) -> f64 {
        if self.chain[e1] != self.chain[e2] {
            return f64::INFINITY;
        }
        let (lo1, hi1) = self.interval(e1, len[e1]);
        let (lo2, hi2) = self.interval(e2, len[e2]);
        let farthest = (hi2 - lo1).max(hi1 - lo2);
        let nearest = (lo2 - hi1).max(lo1 - hi2).max(0.0);
        match self.loop_length[self.chain[e1]] {
            Some(total) => farthest.min(total - nearest),
            None => farthest,
        }
    }

    /// The shorter way along the front between two points, infinite across chains.
    fn arc_between(&self, (e1, s1): (usize, f64), (e2, s2): (usize, f64)) -> f64 {
        if self.chain[e1] != self.chain[e2] {
            return f64::INFINITY;
        }
        let d = (s1 - s2).abs();
        match self.loop_length[self.chain[e1]] {
            Some(total) => d.min(total - d),
            None => d,
        }
    }
}

/// The narrowest passage of a 2D mesh's top front, `None` in 3D or without a front. `passage`
/// is `None` inside the result when the front never faces itself (a single convex loop).
pub fn narrowest_passage(mesh: &Mesh) -> Option<NarrowestPassage> {
    if mesh.dimension != 2 {
        return None;
    }
    let (edges, front) = front_edges(mesh)?;
    let edges: Vec<FrontEdge> = edges.into_iter().filter(|e| e.a != e.b).collect();
    let p = |v: usize| mesh.points[v];
    let len: Vec<f64> = edges.iter().map(|e| distance(p(e.a), p(e.b))).collect();
    let chains = Chains::build(&edges, &len);

    let index: BoxTree<2> = BoxTree::new(edges.iter().map(|e| Bounds::of_leading([&p(e.a), &p(e.b)])).collect());
    let all: Bounds<2> = Bounds::of_leading(edges.iter().flat_map(|e| [&mesh.points[e.a], &mesh.points[e.b]]));
    let (lo, hi) = (all.lo, all.hi);
    let result = |best: Option<(f64, usize, usize, P3, P3)>| NarrowestPassage {
        front,
        front_edges: edges.len(),
        front_loops: chains.loop_length.iter().filter(|l| l.is_some()).count(),
        front_chains: chains.loop_length.len(),
        distance: best.map(|b| b.0),
        cells: best.map(|b| [edges[b.1].cell, edges[b.2].cell]),
        between: best.map(|b| [b.3, b.4]),
    };
    if edges.len() < 2 {
        return Some(result(None));
    }
    let median_edge = median_sorted(&sorted(&len)).unwrap_or(0.0);
    let max_r =
        (MAX_SEARCH_FRACTION * (hi[0] - lo[0]).max(hi[1] - lo[1])).min(MAX_SEARCH_EDGES * median_edge);
    let mut r = (len.iter().sum::<f64>() / len.len() as f64).min(max_r);
    if r.is_nan() || r <= 0.0 {
        return Some(result(None));
    }
    loop {
        if let Some(best) = closest_passage_within(mesh, &edges, &len, &index, &chains, r) {
            return Some(result(Some(best)));
        }
        if r >= max_r {
            return Some(result(None));
        }
        r = (2.0 * r).min(max_r);
    }
}

/// The closest qualifying edge pair at distance ≤ r, examining every pair whose boxes come within
/// r of each other.
fn closest_passage_within(
    mesh: &Mesh,
    edges: &[FrontEdge],
    len: &[f64],
    index: &BoxTree<2>,
    chains: &Chains,
    r: f64,
) -> Option<(f64, usize, usize, P3, P3)> {
    let p = |v: usize| mesh.points[v];
    let mut best: Option<(f64, usize, usize, P3, P3)> = None;
    for e1 in 0..edges.len() {
        let b = index.bounds(e1);
        for e2 in index.overlapping(&b.expanded(r)) {
            if e2 <= e1 {
                continue;
            }
            let (f1, f2) = (&edges[e1], &edges[e2]);
            if f1.a == f2.a || f1.a == f2.b || f1.b == f2.a || f1.b == f2.b {
                continue;
            }
            // Cheap rejections: boxes too far apart, or neighbours along the front too
            // close along it for any of their points to qualify.
            let b2 = index.bounds(e2);
            let gap_x = (b2.lo[0] - b.hi[0]).max(b.lo[0] - b2.hi[0]).max(0.0);
            let gap_y = (b2.lo[1] - b.hi[1]).max(b.lo[1] - b2.hi[1]).max(0.0);
            let gap = gap_x.hypot(gap_y);
            if gap > r || chains.max_arc(e1, e2, len) <= ARC_FACTOR * gap {
                continue;
            }
            let xy = |v: usize| [mesh.points[v][0], mesh.points[v][1]];
            let (d, t, u) = closest_points(xy(f1.a), xy(f1.b), xy(f2.a), xy(f2.b));
            if d > r || best.is_some_and(|b| d >= b.0) {
                continue;
            }
            let arc = chains.arc_between(
                (e1, chains.position(e1, t, len[e1])),
                (e2, chains.position(e2, u, len[e2])),
            );
            if arc > ARC_FACTOR * d {
                let at =
                    |a: P3, b: P3, s: f64| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), 0.0];
                best = Some((d, e1, e2, at(p(f1.a), p(f1.b), t), at(p(f2.a), p(f2.b), u)));
            }
        }
    }
    best
}
