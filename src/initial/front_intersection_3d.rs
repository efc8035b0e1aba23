//! Does a triangle surface intersect itself or another one? (The paper, Algorithm 1: halve the
//! marching height "while there exists fold or self-intersection in the outermost surface".)
//! Broad phase: a BVH over the triangles' boxes (`obvhs`, Wald's binned-SAH builder; its f32
//! boxes rounded outwards so that they contain the f64 triangles); narrow phase: the exact test
//! of [`crate::geometry::triangle_intersection_3d`], under which neighbours sharing a vertex or
//! an edge only intersect when they overlap beyond it. O(n log n) for n triangles of similar size.
//!
//! Several surfaces (the fronts of several bodies, the walls, a far field) are checked against
//! each other by putting them in one list over one point array, or pairwise with
//! [`first_defect_between`].

use crate::geometry::triangle_intersection_3d::{is_degenerate, triangles_intersect};
use crate::geometry::vec3::P3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::{builder::build_bvh2, Bvh2};
use obvhs::BvhBuildParams;

/// What makes a triangle list unfit for a front.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceDefect {
    /// This triangle's corners are collinear (exact).
    Degenerate(usize),
    /// These two triangles (first < second in a self test) meet beyond what they share.
    Intersecting(usize, usize),
}

/// f32 box containing the triangle: rounding to f32 moves a value by at most half an f32 ulp,
/// so widening by one relative epsilon (plus the smallest normal, for values near 0) covers it.
fn box_of(points: &[P3], triangle: [usize; 3]) -> Aabb {
    let pad = |f: f32| f.abs() * f32::EPSILON + f32::MIN_POSITIVE;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in triangle {
        for d in 0..3 {
            lo[d] = lo[d].min(points[v][d]);
            hi[d] = hi[d].max(points[v][d]);
        }
    }
    let down = lo.map(|x| {
        let f = x as f32;
        f - pad(f)
    });
    let up = hi.map(|x| {
        let f = x as f32;
        f + pad(f)
    });
    Aabb::new(glam::Vec3A::from_array(down), glam::Vec3A::from_array(up))
}

/// A BVH over some triangles' boxes.
struct TriangleBoxes {
    boxes: Vec<Aabb>,
    bvh: Bvh2,
}

impl TriangleBoxes {
    fn new(points: &[P3], triangles: &[[usize; 3]]) -> TriangleBoxes {
        let boxes: Vec<Aabb> = triangles.iter().map(|&t| box_of(points, t)).collect();
        let bvh = build_bvh2(&boxes, BvhBuildParams::medium_build(), &mut std::time::Duration::default());
        TriangleBoxes { boxes, bvh }
    }

    /// Calls `visit(i)` for every box i that overlaps `query`.
    fn for_each_overlapping(&self, query: &Aabb, mut visit: impl FnMut(usize)) {
        if self.boxes.is_empty() {
            return;
        }
        self.bvh.aabb_traverse(*query, |bvh, node_id| {
            let node = &bvh.nodes[node_id as usize];
            for k in 0..node.prim_count {
                let i = bvh.primitive_indices[(node.first_index + k) as usize] as usize;
                if self.boxes[i].intersect_aabb(query) {
                    visit(i);
                }
            }
            true
        });
    }
}

fn first_degenerate(points: &[P3], triangles: &[[usize; 3]]) -> Option<usize> {
    triangles.iter().position(|t| is_degenerate(points[t[0]], points[t[1]], points[t[2]]))
}

/// Every pair (i, j), i < j, of triangles that intersect, in increasing order. The triangles
/// must not be degenerate (see [`first_defect`]).
pub fn intersecting_pairs(points: &[P3], triangles: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let index = TriangleBoxes::new(points, triangles);
    let mut pairs = Vec::new();
    for (i, &s) in triangles.iter().enumerate() {
        index.for_each_overlapping(&index.boxes[i], |j| {
            if j > i && triangles_intersect(points, s, triangles[j]) {
                pairs.push((i, j));
            }
        });
    }
    pairs.sort_unstable();
    pairs
}

/// The first defect of a triangle list: its lowest degenerate triangle, else its
/// lexicographically first intersecting pair, else `None`.
pub fn first_defect(points: &[P3], triangles: &[[usize; 3]]) -> Option<SurfaceDefect> {
    if let Some(t) = first_degenerate(points, triangles) {
        return Some(SurfaceDefect::Degenerate(t));
    }
    let index = TriangleBoxes::new(points, triangles);
    for (i, &s) in triangles.iter().enumerate() {
        let mut partner: Option<usize> = None;
        index.for_each_overlapping(&index.boxes[i], |j| {
            if j > i && partner.is_none_or(|p| j < p) && triangles_intersect(points, s, triangles[j]) {
                partner = Some(j);
            }
        });
        if let Some(j) = partner {
            return Some(SurfaceDefect::Intersecting(i, j));
        }
    }
    None
}

/// The first defect between two triangle lists over one point array (shared indices are shared
/// vertices), numbered as in the concatenation `first ++ second`: a degenerate triangle, else
/// the first pair (i in `first`, `first.len()` + j for j in `second`) that intersects. Pairs
/// within one list are not tested.
pub fn first_defect_between(points: &[P3], first: &[[usize; 3]], second: &[[usize; 3]]) -> Option<SurfaceDefect> {
    let offset = first.len();
    if let Some(t) = first_degenerate(points, first).or_else(|| first_degenerate(points, second).map(|t| offset + t)) {
        return Some(SurfaceDefect::Degenerate(t));
    }
    let index = TriangleBoxes::new(points, second);
    for (i, &s) in first.iter().enumerate() {
        let mut partner: Option<usize> = None;
        index.for_each_overlapping(&box_of(points, s), |j| {
            if partner.is_none_or(|p| j < p) && triangles_intersect(points, s, second[j]) {
                partner = Some(j);
            }
        });
        if let Some(j) = partner {
            return Some(SurfaceDefect::Intersecting(i, offset + j));
        }
    }
    None
}
