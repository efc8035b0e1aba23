//! Exact check that the triangles of a closed surface neither intersect nor touch, except
//! neighbours along their shared edge or vertex. Broad phase: the spatial index of the triangles'
//! bounding boxes; narrow phase: edge–triangle tests on Shewchuk's exact `orient3d` / `orient2d`
//! (two closed triangles meet iff an edge of one meets the other).

use crate::FormatError;
use robust::{orient2d, orient3d, Coord, Coord3D};
use crate::segment_crossing::closed_segments_meet;
use crate::spatial_index::{BoxTree, Bounds};

type P = [f64; 3];

fn c3(p: P) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Fails with the location of the first pair of triangles that intersect.
pub fn check(points: &[P], triangles: &[[usize; 3]]) -> Result<(), FormatError> {
    // The smallest intersecting pair is reported.
    let index: BoxTree<3> = BoxTree::new(triangles.iter().map(|t| Bounds::of_points(t.iter().map(|&v| &points[v]))).collect());
    let first = index.first_overlapping_pair(|i, j| triangles_meet(points, triangles[i], triangles[j]));
    if let Some((i, j)) = first {
        let p = points[triangles[i][0]];
        crate::bail!("self-intersecting surface: triangles {i} and {j} intersect near ({}, {}, {})", p[0], p[1], p[2]);
    }
    Ok(())
}

/// Whether triangles s and t meet anywhere beyond what they share (an edge or a vertex).
fn triangles_meet(points: &[P], s: [usize; 3], t: [usize; 3]) -> bool {
    let shared: Vec<usize> = s.iter().copied().filter(|v| t.contains(v)).collect();
    let ps = s.map(|v| points[v]);
    let pt = t.map(|v| points[v]);
    match shared.len() {
        0 => edges_meet_triangle(ps, pt) || edges_meet_triangle(pt, ps),
        1 => {
            // Their contact beyond the shared vertex reaches an edge opposite it (see module doc).
            let opposite = |tri: [usize; 3]| {
                let k = tri.iter().position(|&v| v == shared[0]).unwrap_or(0);
                [points[tri[(k + 1) % 3]], points[tri[(k + 2) % 3]]]
            };
            let [a, b] = opposite(s);
            let [c, d] = opposite(t);
            segment_meets_triangle(a, b, pt) || segment_meets_triangle(c, d, ps)
        }
        2 => {
            // Folded onto each other: coplanar with the far vertices on one side of the edge.
            let far = |tri: [usize; 3]| tri.iter().copied().find(|v| !shared.contains(v)).unwrap_or(tri[0]);
            let (a, b, c, d) = (points[shared[0]], points[shared[1]], points[far(s)], points[far(t)]);
            if orient3d(c3(a), c3(b), c3(c), c3(d)) != 0.0 {
                return false;
            }
            let (i, j) = projection(a, b, c);
            let q = |p: P| Coord { x: p[i], y: p[j] };
            let oc = orient2d(q(a), q(b), q(c));
            let od = orient2d(q(a), q(b), q(d));
            oc * od > 0.0
        }
        _ => true,
    }
}

fn edges_meet_triangle(edges_of: [P; 3], tri: [P; 3]) -> bool {
    (0..3).any(|k| segment_meets_triangle(edges_of[k], edges_of[(k + 1) % 3], tri))
}

/// Whether the closed segment pq meets the closed triangle.
fn segment_meets_triangle(p: P, q: P, [a, b, c]: [P; 3]) -> bool {
    let sp = orient3d(c3(a), c3(b), c3(c), c3(p));
    let sq = orient3d(c3(a), c3(b), c3(c), c3(q));
    if sp * sq > 0.0 {
        return false;
    }
    if sp == 0.0 && sq == 0.0 {
        return coplanar_segment_meets_triangle(p, q, [a, b, c]);
    }
    let s = [
        orient3d(c3(p), c3(q), c3(a), c3(b)),
        orient3d(c3(p), c3(q), c3(b), c3(c)),
        orient3d(c3(p), c3(q), c3(c), c3(a)),
    ];
    s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
}

/// The coordinate plane (i, j) in which the triangle abc does not degenerate.
fn projection(a: P, b: P, c: P) -> (usize, usize) {
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        let q = |p: P| Coord { x: p[i], y: p[j] };
        if orient2d(q(a), q(b), q(c)) != 0.0 {
            return (i, j);
        }
    }
    (0, 1)
}

fn coplanar_segment_meets_triangle(p: P, q: P, [a, b, c]: [P; 3]) -> bool {
    let (i, j) = projection(a, b, c);
    let f = |p: P| Coord { x: p[i], y: p[j] };
    let (a, b, c, p, q) = (f(a), f(b), f(c), f(p), f(q));
    let inside = |x: Coord<f64>| {
        let o = [orient2d(a, b, x), orient2d(b, c, x), orient2d(c, a, x)];
        o.iter().all(|&v| v >= 0.0) || o.iter().all(|&v| v <= 0.0)
    };
    inside(p) || inside(q) || [(a, b), (b, c), (c, a)].iter().any(|&(u, v)| closed_segments_meet(p, q, u, v))
}

