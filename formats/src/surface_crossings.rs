//! Exact check that the triangles of a closed surface neither intersect nor touch, except
//! neighbours along their shared edge or vertex. Broad phase: a sparse uniform grid on bounding
//! boxes; narrow phase: edge–triangle tests on Shewchuk's exact `orient3d` / `orient2d`
//! (two closed triangles meet iff an edge of one meets the other).

use crate::FormatError;
use robust::{orient2d, orient3d, Coord, Coord3D};
use std::collections::HashMap;

type P = [f64; 3];

fn c3(p: P) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Fails with the location of the first pair of triangles that intersect.
pub fn check(points: &[P], triangles: &[[usize; 3]]) -> Result<(), FormatError> {
    // The smallest intersecting pair is reported, so the message does not depend on hash order.
    let mut first: Option<(usize, usize)> = None;
    for_each_candidate_pair(points, triangles, |i, j| {
        if first.is_none_or(|f| (i, j) < f) && triangles_meet(points, triangles[i], triangles[j]) {
            first = Some((i, j));
        }
    });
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
    inside(p) || inside(q) || [(a, b), (b, c), (c, a)].iter().any(|&(u, v)| segments_meet_2d(p, q, u, v))
}

/// Whether the closed segments ab and cd meet (exact).
fn segments_meet_2d(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    let within = |a: Coord<f64>, b: Coord<f64>, p: Coord<f64>| a.x.min(b.x) <= p.x && p.x <= a.x.max(b.x) && a.y.min(b.y) <= p.y && p.y <= a.y.max(b.y);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && within(a, b, c)) || (o2 == 0.0 && within(a, b, d)) || (o3 == 0.0 && within(c, d, a)) || (o4 == 0.0 && within(c, d, b))
}

/// Calls `test(i, j)`, i < j, once for each pair of triangles whose bounding boxes overlap.
fn for_each_candidate_pair(points: &[P], triangles: &[[usize; 3]], mut test: impl FnMut(usize, usize)) {
    let n = triangles.len();
    if n < 2 {
        return;
    }
    let boxes: Vec<[P; 2]> = triangles
        .iter()
        .map(|t| {
            let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
            for &v in t {
                for k in 0..3 {
                    b[0][k] = b[0][k].min(points[v][k]);
                    b[1][k] = b[1][k].max(points[v][k]);
                }
            }
            b
        })
        .collect();
    let mut extents: Vec<f64> = boxes.iter().map(|b| (0..3).map(|k| b[1][k] - b[0][k]).fold(0.0, f64::max)).collect();
    let mean = extents.iter().sum::<f64>() / n as f64;
    let mid = n / 2;
    extents.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    let mut cell = extents[mid].max(mean);
    if !(cell > 0.0 && cell.is_finite()) {
        cell = 1.0;
    }
    let mut origin = [f64::INFINITY; 3];
    let mut top = [f64::NEG_INFINITY; 3];
    for b in &boxes {
        for k in 0..3 {
            origin[k] = origin[k].min(b[0][k]);
            top[k] = top[k].max(b[1][k]);
        }
    }
    // Far-apart tiny bodies: keep cell indices small (2^40 cells across at most).
    cell = cell.max((0..3).map(|k| top[k] - origin[k]).fold(0.0, f64::max) / (1u64 << 40) as f64);
    let pad = 1e-9 * cell;
    let index = |x: f64, k: usize| ((x - origin[k]) / cell).floor() as i64;
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    // Triangles spanning many cells (a far-field face among small wall facets) are checked
    // against every box instead of filling the grid.
    const MAX_SPAN: i64 = 32;
    let mut large = Vec::new();
    for (t, b) in boxes.iter().enumerate() {
        let lo: Vec<i64> = (0..3).map(|k| index(b[0][k] - pad, k)).collect();
        let hi: Vec<i64> = (0..3).map(|k| index(b[1][k] + pad, k)).collect();
        if (0..3).any(|k| hi[k].saturating_sub(lo[k]) > MAX_SPAN) {
            large.push(t);
            continue;
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    grid.entry([x, y, z]).or_default().push(t);
                }
            }
        }
    }
    let overlap = |i: usize, j: usize| (0..3).all(|k| boxes[i][0][k] <= boxes[j][1][k] && boxes[j][0][k] <= boxes[i][1][k]);
    let is_large = {
        let mut flags = vec![false; n];
        for &t in &large {
            flags[t] = true;
        }
        flags
    };
    for &i in &large {
        for j in (0..n).filter(|&j| j != i && !(is_large[j] && j < i) && overlap(i, j)) {
            test(i.min(j), i.max(j));
        }
    }
    for (cell_key, members) in &grid {
        for (k, &i) in members.iter().enumerate() {
            for &j in &members[k + 1..] {
                if !overlap(i, j) {
                    continue;
                }
                // Test each pair in one cell only: the one holding the low corner of the overlap of
                // their boxes (both boxes cover that cell).
                if (0..3).all(|a| index(boxes[i][0][a].max(boxes[j][0][a]), a) == cell_key[a]) {
                    test(i.min(j), i.max(j));
                }
            }
        }
    }
}
