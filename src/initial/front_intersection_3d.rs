//! Does a triangle surface intersect itself or another one? (The paper, Algorithm 1: halve the
//! marching height "while there exists fold or self-intersection in the outermost surface".)
//! Broad phase: the triangles' f64 boxes in [`BoxTree`] (the code base's one spatial index,
//! `geometry::spatial_index`); narrow phase: the exact test
//! of [`crate::geometry::triangle_intersection_3d`], under which neighbours sharing a vertex or
//! an edge only intersect when they overlap beyond it. O(n log n) for n triangles of similar size.
//!
//! Several surfaces (the fronts of several bodies, the walls, a far field) are checked against
//! each other by putting them in one list over one point array, or pairwise with
//! [`first_defect_between`].

use crate::geometry::triangle_intersection_3d::{is_degenerate, triangles_intersect};
use crate::geometry::vec3::P3;
use crate::geometry::spatial_index::{BoxTree, Bounds};

/// What makes a triangle list unfit for a front.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceDefect {
    /// This triangle's corners are collinear (exact).
    Degenerate(usize),
    /// These two triangles (first < second in a self test) meet beyond what they share.
    Intersecting(usize, usize),
}

fn box_of(points: &[P3], triangle: [usize; 3]) -> Bounds<3> {
    Bounds::of_points(triangle.iter().map(|&v| &points[v]))
}

fn box_tree(points: &[P3], triangles: &[[usize; 3]]) -> BoxTree<3> {
    BoxTree::new(triangles.iter().map(|&t| box_of(points, t)).collect())
}

fn first_degenerate(points: &[P3], triangles: &[[usize; 3]]) -> Option<usize> {
    triangles.iter().position(|t| is_degenerate(points[t[0]], points[t[1]], points[t[2]]))
}

/// Every pair (i, j), i < j, of triangles that intersect, in increasing order. The triangles
/// must not be degenerate (see [`first_defect`]).
pub fn intersecting_pairs(points: &[P3], triangles: &[[usize; 3]]) -> Vec<(usize, usize)> {
    let index = box_tree(points, triangles);
    let mut pairs = Vec::new();
    for (i, &s) in triangles.iter().enumerate() {
        index.for_each_overlapping(index.bounds(i), |j| {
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
    box_tree(points, triangles)
        .first_overlapping_pair(|i, j| triangles_intersect(points, triangles[i], triangles[j]))
        .map(|(i, j)| SurfaceDefect::Intersecting(i, j))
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
    let index = box_tree(points, second);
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

/// Whether the closed segment a–b meets the closed triangle t, touching included (exact
/// `orient3d`): its ends are not strictly on one side of the triangle's plane and the segment's
/// line does not pass strictly outside one of the triangle's edges; a segment in the triangle's
/// plane is tested in the projection that drops the normal's largest axis (exact `orient2d`).
pub fn segment_meets_triangle(a: P3, b: P3, t: [P3; 3]) -> bool {
    use crate::geometry::vec3::orient;
    let (sa, sb) = (orient(t[0], t[1], t[2], a), orient(t[0], t[1], t[2], b));
    if (sa > 0.0 && sb > 0.0) || (sa < 0.0 && sb < 0.0) {
        return false;
    }
    if sa == 0.0 && sb == 0.0 {
        return coplanar_segment_meets_triangle(a, b, t);
    }
    let s: [f64; 3] = std::array::from_fn(|k| orient(a, b, t[k], t[(k + 1) % 3]));
    !(s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0))
}

/// The first segment (i, then its lowest triangle j) that meets a triangle, skipping the pairs
/// for which `skip(i, j)` holds (a column and the facets at its own foot).
pub fn first_segment_crossing(
    points: &[P3],
    segments: &[[usize; 2]],
    triangles: &[[usize; 3]],
    skip: impl Fn(usize, usize) -> bool,
) -> Option<(usize, usize)> {
    let index = box_tree(points, triangles);
    for (i, s) in segments.iter().enumerate() {
        let mut partner: Option<usize> = None;
        index.for_each_overlapping(&Bounds::of_points([&points[s[0]], &points[s[1]]]), |j| {
            if partner.is_none_or(|p| j < p)
                && !skip(i, j)
                && segment_meets_triangle(points[s[0]], points[s[1]], triangles[j].map(|v| points[v]))
            {
                partner = Some(j);
            }
        });
        if let Some(j) = partner {
            return Some((i, j));
        }
    }
    None
}

/// The closed segment and the closed triangle in one plane, projected to the two axes the
/// plane does not face away from (the projection keeps incidence exactly).
fn coplanar_segment_meets_triangle(a: P3, b: P3, t: [P3; 3]) -> bool {
    let n = crate::geometry::vec3::triangle_normal(t[0], t[1], t[2]);
    let drop = (0..3).max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs())).unwrap_or(2);
    let (u, v) = ((drop + 1) % 3, (drop + 2) % 3);
    let c = |p: P3| robust::Coord { x: p[u], y: p[v] };
    let o = |p: P3, q: P3, r: P3| robust::orient2d(c(p), c(q), c(r));
    let turn = o(t[0], t[1], t[2]);
    if turn == 0.0 {
        return false;
    }
    let inside = |p: P3| (0..3).all(|k| o(t[k], t[(k + 1) % 3], p) * turn >= 0.0);
    if inside(a) || inside(b) {
        return true;
    }
    let on_segment = |p: P3, q: P3, r: P3| (0..2).all(|d| {
        let (x, y, z) = ([p[u], p[v]][d], [q[u], q[v]][d], [r[u], r[v]][d]);
        x.min(y) <= z && z <= x.max(y)
    });
    (0..3).any(|k| {
        let (p, q) = (t[k], t[(k + 1) % 3]);
        let (d1, d2, d3, d4) = (o(p, q, a), o(p, q, b), o(a, b, p), o(a, b, q));
        (d1 * d2 < 0.0 && d3 * d4 < 0.0)
            || (d1 == 0.0 && on_segment(p, q, a))
            || (d2 == 0.0 && on_segment(p, q, b))
            || (d3 == 0.0 && on_segment(a, b, p))
            || (d4 == 0.0 && on_segment(a, b, q))
    })
}

#[cfg(test)]
mod segment_tests {
    use super::*;

    #[test]
    fn segments_against_a_triangle() {
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(segment_meets_triangle([0.2, 0.2, -1.0], [0.2, 0.2, 1.0], t));
        assert!(!segment_meets_triangle([0.8, 0.8, -1.0], [0.8, 0.8, 1.0], t));
        assert!(!segment_meets_triangle([0.2, 0.2, 0.5], [0.2, 0.2, 1.0], t));
        assert!(segment_meets_triangle([0.2, 0.2, 0.0], [0.2, 0.2, 1.0], t), "touching counts");
        // In the plane: through the triangle, beside it, and touching its corner.
        assert!(segment_meets_triangle([-1.0, 0.3, 0.0], [2.0, 0.3, 0.0], t));
        assert!(!segment_meets_triangle([1.0, 1.0, 0.0], [1.0, 2.0, 0.0], t));
        assert!(segment_meets_triangle([1.0, 0.0, 0.0], [2.0, 0.0, 0.0], t));
    }
}
