//! Exact intersection test of two closed triangles in space that may share vertices, on
//! Shewchuk's adaptive `orient3d`/`orient2d` ("Adaptive precision floating-point arithmetic and
//! fast robust geometric predicates", 1997; the `robust` crate), after the segment–triangle
//! formulation of Möller's test ("A fast triangle-triangle intersection test", 1997) with the
//! arithmetic replaced by predicates, so every answer is exact for the f64 coordinates given.
//!
//! Two closed triangles meet iff an edge of one meets the other (their intersection is convex:
//! its extreme points lie on edges). A segment meets a closed triangle iff its endpoints are not
//! strictly on one side of the triangle's plane and either it lies in that plane and meets the
//! triangle there (a 2D test in a coordinate plane where the triangle does not degenerate), or
//! the three orientations of its line against the triangle's edges agree in sign.
//!
//! Neighbours in a surface share vertices (by index), and touching there is no intersection:
//! - sharing a vertex v, they meet beyond v iff the edge opposite v in one of them meets the
//!   other (a point of the intersection other than v ends on a boundary, and the only boundary
//!   not through v is the opposite edge; two edges through v meet only at v unless collinear,
//!   when the shorter one's far end lies on the other triangle);
//! - sharing an edge, they meet beyond it iff they are coplanar with their far vertices on the
//!   same side of the edge (folded onto each other); otherwise their planes meet in the edge's
//!   line only;
//! - three shared vertices are the same triangle twice, which counts as intersecting.
//!
//! Points with different indices are different vertices even at the same position: coincident
//! copies of a wall vertex that have not moved apart do touch. Triangles must not be degenerate
//! (collinear corners, see [`is_degenerate`]): a caller checks that first.

use super::vec3::P3;
use crate::formats::segment_crossing::closed_segments_meet;
use robust::{orient2d, orient3d, Coord, Coord3D};

fn c3(p: P3) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Sign (−1, 0, 1) of Shewchuk's orient3d; signs, not products, so tiny values cannot underflow.
fn side(a: P3, b: P3, c: P3, d: P3) -> i8 {
    sign(orient3d(c3(a), c3(b), c3(c), c3(d)))
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// The coordinate plane (i, j) in which the triangle does not degenerate, if any.
fn projection_plane(a: P3, b: P3, c: P3) -> Option<(usize, usize)> {
    [(0, 1), (1, 2), (2, 0)].into_iter().find(|&(i, j)| {
        let q = |p: P3| Coord { x: p[i], y: p[j] };
        orient2d(q(a), q(b), q(c)) != 0.0
    })
}

/// Whether the triangle's corners are collinear (exact): then it has no plane and no normal.
pub fn is_degenerate(a: P3, b: P3, c: P3) -> bool {
    projection_plane(a, b, c).is_none()
}

/// Whether triangles s and t, given as indices into `points`, meet anywhere beyond the vertices
/// they share. Both must be non-degenerate.
pub fn triangles_intersect(points: &[P3], s: [usize; 3], t: [usize; 3]) -> bool {
    let shared: Vec<usize> = s.iter().copied().filter(|v| t.contains(v)).collect();
    let ps = s.map(|v| points[v]);
    let pt = t.map(|v| points[v]);
    if certainly_apart(points, s, t, &shared) {
        return false;
    }
    match shared.len() {
        0 => {
            if strictly_one_side(ps, pt) || strictly_one_side(pt, ps) {
                return false;
            }
            (0..3).any(|k| segment_meets_triangle(ps[k], ps[(k + 1) % 3], pt))
                || (0..3).any(|k| segment_meets_triangle(pt[k], pt[(k + 1) % 3], ps))
        }
        1 => {
            let opposite = |tri: [usize; 3]| {
                let k = tri.iter().position(|&v| v == shared[0]).unwrap_or(0);
                (points[tri[(k + 1) % 3]], points[tri[(k + 2) % 3]])
            };
            let (a, b) = opposite(s);
            let (c, d) = opposite(t);
            segment_meets_triangle(a, b, pt) || segment_meets_triangle(c, d, ps)
        }
        2 => {
            let far = |tri: [usize; 3]| tri.iter().copied().find(|v| !shared.contains(v)).unwrap_or(tri[0]);
            let (u, w, c, d) = (points[shared[0]], points[shared[1]], points[far(s)], points[far(t)]);
            if side(u, w, c, d) != 0 {
                return false;
            }
            let Some((i, j)) = projection_plane(u, w, c) else { return true };
            let q = |p: P3| Coord { x: p[i], y: p[j] };
            sign(orient2d(q(u), q(w), q(c))) == sign(orient2d(q(u), q(w), q(d)))
        }
        _ => true,
    }
}

/// A floating-point filter in front of the exact tests, for the common case of neighbours that
/// are plainly apart (exactly coplanar neighbours on a flat face would otherwise cost several
/// exact-zero `orient3d` evaluations each). True only when a plane certainly separates the two
/// triangles beyond what they share: every value is compared with a margin of 1e-12 × the product
/// of the lengths it is made of, three orders of magnitude above its rounding error.
fn certainly_apart(points: &[P3], s: [usize; 3], t: [usize; 3], shared: &[usize]) -> bool {
    use super::vec3::{cross, dot, norm, scale, sub};
    const MARGIN: f64 = 1e-12;
    let others = |tri: [usize; 3]| tri.into_iter().filter(|v| !shared.contains(v)).map(|v| points[v]).collect::<Vec<P3>>();
    let (os, ot) = (others(s), others(t));
    let mean = |p: &[P3]| scale(p.iter().fold([0.0; 3], |a, &q| super::vec3::add(a, q)), 1.0 / p.len() as f64);
    match shared.len() {
        // Sharing edge uw: overlap needs the far corners c and d in one half-plane of the edge, so
        // ((w − u) × (c − u))·((w − u) × (d − u)) > 0; plainly negative means apart.
        2 => {
            let (u, w) = (points[shared[0]], points[shared[1]]);
            let e = sub(w, u);
            let (dc, dd) = (sub(os[0], u), sub(ot[0], u));
            let value = dot(cross(e, dc), cross(e, dd));
            value < -MARGIN * dot(e, e) * norm(dc) * norm(dd)
        }
        // Sharing v, or nothing: a plane through v (through the midpoint between the centroids)
        // with normal from t's part towards s's part, every other corner of s plainly in front
        // of it and of t behind it.
        1 | 0 => {
            let origin = if shared.len() == 1 { points[shared[0]] } else { scale(super::vec3::add(mean(&os), mean(&ot)), 0.5) };
            let (rs, rt): (Vec<P3>, Vec<P3>) = (os.iter().map(|&p| sub(p, origin)).collect(), ot.iter().map(|&p| sub(p, origin)).collect());
            let (cs, ct) = (mean(&rs), mean(&rt));
            let (ls, lt) = (norm(cs), norm(ct));
            if !(ls > 0.0 && lt > 0.0) {
                return false;
            }
            let m = sub(scale(cs, 1.0 / ls), scale(ct, 1.0 / lt));
            let lm = norm(m);
            rs.iter().all(|&p| dot(p, m) > MARGIN * norm(p) * lm) && rt.iter().all(|&p| dot(p, m) < -MARGIN * norm(p) * lm)
        }
        _ => false,
    }
}

/// Whether every corner of `tri` lies strictly on one side of the plane of `plane`.
fn strictly_one_side(plane: [P3; 3], tri: [P3; 3]) -> bool {
    let [a, b, c] = plane;
    let sides = tri.map(|p| side(a, b, c, p));
    sides.iter().all(|&x| x > 0) || sides.iter().all(|&x| x < 0)
}

/// Whether the closed segment pq meets the closed (non-degenerate) triangle.
pub fn segment_meets_triangle(p: P3, q: P3, [a, b, c]: [P3; 3]) -> bool {
    let (sp, sq) = (side(a, b, c, p), side(a, b, c, q));
    if sp * sq > 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        return coplanar_segment_meets_triangle(p, q, [a, b, c]);
    }
    let s = [side(p, q, a, b), side(p, q, b, c), side(p, q, c, a)];
    s.iter().all(|&x| x >= 0) || s.iter().all(|&x| x <= 0)
}

/// The segment pq in the triangle's plane: projected where the triangle keeps its area.
fn coplanar_segment_meets_triangle(p: P3, q: P3, [a, b, c]: [P3; 3]) -> bool {
    let Some((i, j)) = projection_plane(a, b, c) else { return false };
    let f = |p: P3| Coord { x: p[i], y: p[j] };
    let (a, b, c, p, q) = (f(a), f(b), f(c), f(p), f(q));
    let inside = |x: Coord<f64>| {
        let o = [sign(orient2d(a, b, x)), sign(orient2d(b, c, x)), sign(orient2d(c, a, x))];
        o.iter().all(|&v| v >= 0) || o.iter().all(|&v| v <= 0)
    };
    inside(p) || inside(q) || [(a, b), (b, c), (c, a)].into_iter().any(|(u, v)| closed_segments_meet(p, q, u, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Triangles s = points 0..3 and t = points 3..6 (no shared vertex) or with `t` given.
    fn meet(points: &[P3], s: [usize; 3], t: [usize; 3]) -> bool {
        let forward = triangles_intersect(points, s, t);
        assert_eq!(forward, triangles_intersect(points, t, s), "not symmetric");
        assert_eq!(forward, triangles_intersect(points, [s[1], s[2], s[0]], [t[2], t[1], t[0]]), "depends on order");
        forward
    }

    const UNIT: [P3; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    fn with(extra: &[P3]) -> Vec<P3> {
        UNIT.iter().chain(extra).copied().collect()
    }

    #[test]
    fn separate_crossing_and_touching_triangles() {
        // Above the plane: apart.
        assert!(!meet(&with(&[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]), [0, 1, 2], [3, 4, 5]));
        // Piercing.
        assert!(meet(&with(&[[0.2, 0.2, -1.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]]), [0, 1, 2], [3, 4, 5]));
        // A vertex touching the interior.
        assert!(meet(&with(&[[0.2, 0.2, 0.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]]), [0, 1, 2], [3, 4, 5]));
        // Edge on edge, crossing at one point.
        assert!(meet(&with(&[[0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 1.0]]), [0, 1, 2], [3, 5, 4]));
        // Coplanar: containment, overlap, apart.
        assert!(meet(&with(&[[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.1, 0.2, 0.0]]), [0, 1, 2], [3, 4, 5]));
        assert!(meet(&with(&[[0.5, 0.5, 0.0], [-0.5, 0.5, 0.0], [0.5, -0.5, 0.0]]), [0, 1, 2], [3, 4, 5]));
        assert!(!meet(&with(&[[0.6, 0.6, 0.0], [1.6, 0.6, 0.0], [0.6, 1.6, 0.0]]), [0, 1, 2], [3, 4, 5]));
        // Coincident copies of a vertex are different vertices: they touch.
        assert!(meet(&with(&[[0.0, 0.0, 0.0], [-1.0, 0.0, 0.5], [0.0, -1.0, 0.5]]), [0, 1, 2], [3, 4, 5]));
        // Tiny coordinates: signs, not products (a product of orientations would underflow).
        let tiny: Vec<P3> = with(&[[0.2, 0.2, -1.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]])
            .iter()
            .map(|p| p.map(|x| x * 1e-120))
            .collect();
        assert!(meet(&tiny, [0, 1, 2], [3, 4, 5]));
    }

    #[test]
    fn neighbours_meet_only_beyond_what_they_share() {
        // Shared vertex 0, the other one tilted away: only the vertex.
        assert!(!meet(&with(&[[-1.0, 0.0, 0.5], [0.0, -1.0, 0.5]]), [0, 1, 2], [0, 3, 4]));
        // Shared vertex, coplanar, wedges overlapping.
        assert!(meet(&with(&[[0.5, 0.2, 0.0], [0.2, 0.5, 0.0]]), [0, 1, 2], [0, 3, 4]));
        // Shared vertex, an edge along the other's edge.
        assert!(meet(&with(&[[0.5, 0.0, 0.0], [0.5, -1.0, 0.3]]), [0, 1, 2], [0, 3, 4]));
        // Shared vertex, an edge through the other's interior.
        assert!(meet(&with(&[[0.3, 0.3, 0.0], [0.0, 0.0, 1.0]]), [0, 1, 2], [0, 3, 4]));
        // Shared edge 0–1: folded flat onto it, opened flat, bent.
        assert!(meet(&with(&[[0.5, 0.5, 0.0]]), [0, 1, 2], [1, 0, 3]));
        assert!(!meet(&with(&[[0.5, -0.5, 0.0]]), [0, 1, 2], [1, 0, 3]));
        assert!(!meet(&with(&[[0.5, 0.5, 0.1]]), [0, 1, 2], [1, 0, 3]));
        // The same triangle twice.
        assert!(meet(&UNIT, [0, 1, 2], [2, 1, 0]));
    }

    #[test]
    fn collinear_corners_are_degenerate() {
        assert!(is_degenerate([0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]));
        assert!(!is_degenerate(UNIT[0], UNIT[1], UNIT[2]));
        assert!(!is_degenerate([0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0 + 1e-15]));
    }
}
