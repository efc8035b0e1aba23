//! Exact check that 2D boundary segments neither cross nor touch, except consecutive segments at
//! their shared vertex. Broad phase: a sparse uniform grid (cell ≈ the median segment length,
//! enlarged so the grid holds O(n) entries); narrow phase: Shewchuk's exact `orient2d`.

use crate::loops::coord;
use crate::FormatError;
use robust::orient2d;
use std::collections::HashMap;

/// Fails with the location of the first crossing or touching pair of segments.
/// `loop_of[s]` is the loop segment `s` belongs to (for the message).
pub fn check(points: &[[f64; 3]], segments: &[[usize; 2]], loop_of: &[usize]) -> Result<(), FormatError> {
    // Every candidate pair is tested (a pair sharing several cells more than once); the smallest
    // failing pair is reported, so the message does not depend on hash order.
    let mut first: Option<(usize, usize)> = None;
    for_each_candidate_pair(points, segments, |i, j| {
        if first.is_none_or(|f| (i, j) < f) && contact(points, segments[i], segments[j]).is_some() {
            first = Some((i, j));
        }
    });
    if let Some((i, j)) = first {
        if let Some(contact) = contact(points, segments[i], segments[j]) {
            let (x, y) = (contact.at[0], contact.at[1]);
            let what = if loop_of[i] == loop_of[j] {
                if contact.crossing { "self-intersecting loop" } else { "self-touching loop" }
            } else if contact.crossing {
                "loops intersect"
            } else {
                "loops touch"
            };
            crate::bail!("{what} at ({x}, {y}) (segments {i} and {j})");
        }
    }
    Ok(())
}

struct Contact {
    /// Proper crossing (or collinear overlap) rather than a touch at an endpoint.
    crossing: bool,
    at: [f64; 3],
}

/// How segments `s` and `t` meet, beyond a shared vertex.
fn contact(points: &[[f64; 3]], s: [usize; 2], t: [usize; 2]) -> Option<Contact> {
    let shared: Vec<usize> = s.iter().copied().filter(|v| t.contains(v)).collect();
    match shared.len() {
        2 => Some(Contact { crossing: true, at: points[s[0]] }),
        1 => {
            // Consecutive segments v→p and v→q overlap only when collinear and on one side of v.
            let v = shared[0];
            let p = if s[0] == v { s[1] } else { s[0] };
            let q = if t[0] == v { t[1] } else { t[0] };
            let (pv, pp, pq) = (points[v], points[p], points[q]);
            if orient2d(coord(pv), coord(pp), coord(pq)) != 0.0 {
                return None;
            }
            let same_side = |k: usize| (pp[k] > pv[k] && pq[k] > pv[k]) || (pp[k] < pv[k] && pq[k] < pv[k]);
            (same_side(0) || same_side(1)).then_some(Contact { crossing: true, at: pv })
        }
        _ => {
            let [a, b] = s.map(|v| points[v]);
            let [c, d] = t.map(|v| points[v]);
            let o1 = orient2d(coord(a), coord(b), coord(c));
            let o2 = orient2d(coord(a), coord(b), coord(d));
            let o3 = orient2d(coord(c), coord(d), coord(a));
            let o4 = orient2d(coord(c), coord(d), coord(b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                // A crossing point for the message only (floating point is fine here).
                let t = o3 / (o3 - o4);
                let at = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0.0];
                return Some(Contact { crossing: true, at });
            }
            if o1 == 0.0 && o2 == 0.0 {
                // Collinear: they meet iff their extents overlap along the line.
                let overlap = [c, d].iter().any(|p| on_segment(a, b, *p)) || [a, b].iter().any(|p| on_segment(c, d, *p));
                let touching_only = overlap && is_endpoint_touch(a, b, c, d);
                return overlap.then(|| Contact { crossing: !touching_only, at: first_on(a, b, c, d) });
            }
            for (p, seg) in [(c, (a, b)), (d, (a, b)), (a, (c, d)), (b, (c, d))] {
                let o = orient2d(coord(seg.0), coord(seg.1), coord(p));
                if o == 0.0 && on_segment(seg.0, seg.1, p) {
                    return Some(Contact { crossing: false, at: p });
                }
            }
            None
        }
    }
}

/// For collinear `a, b, p`: whether p lies within the closed segment a–b (exact comparisons).
fn on_segment(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> bool {
    (0..2).all(|k| a[k].min(b[k]) <= p[k] && p[k] <= a[k].max(b[k]))
}

/// Collinear segments that share only an endpoint position (end to end).
fn is_endpoint_touch(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> bool {
    let strictly_inside = |a: [f64; 3], b: [f64; 3], p: [f64; 3]| on_segment(a, b, p) && p != a && p != b;
    let overlapping = [c, d].iter().any(|&p| strictly_inside(a, b, p)) || [a, b].iter().any(|&p| strictly_inside(c, d, p));
    let identical = (a == c && b == d) || (a == d && b == c);
    !overlapping && !identical
}

fn first_on(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    [c, d].into_iter().find(|&p| on_segment(a, b, p)).unwrap_or(a)
}

/// Calls `test(i, j)`, i < j, for the segments that share a grid cell.
fn for_each_candidate_pair(points: &[[f64; 3]], segments: &[[usize; 2]], mut test: impl FnMut(usize, usize)) {
    let n = segments.len();
    if n < 2 {
        return;
    }
    let length = |s: &[usize; 2]| {
        let (a, b) = (points[s[0]], points[s[1]]);
        (b[0] - a[0]).hypot(b[1] - a[1])
    };
    let mut lengths: Vec<f64> = segments.iter().map(length).collect();
    let total: f64 = lengths.iter().sum();
    let mid = n / 2;
    lengths.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    // At least total/(4n): every segment then spans O(1) cells on average.
    let mut cell = lengths[mid].max(total / (4.0 * n as f64));
    if !(cell > 0.0 && cell.is_finite()) {
        cell = 1.0;
    }
    let mut origin = [f64::INFINITY; 2];
    let mut top = [f64::NEG_INFINITY; 2];
    for s in segments {
        for &v in s {
            origin = [origin[0].min(points[v][0]), origin[1].min(points[v][1])];
            top = [top[0].max(points[v][0]), top[1].max(points[v][1])];
        }
    }
    // At most 4n cells across the extent, so that no segment spans more than ~4n cells. This also
    // keeps cell indices small for far-apart tiny loops. (It was 2^40 across; when the lengths
    // overflowed, e.g. one point at 1.8e308, `cell` fell back to 1 and one segment spanned 2^40
    // cells: an out-of-memory found by fuzzing, issue 7.) With a far field, total ≥ 2 × extent,
    // so this bound is below total/(4n) and the grid does not change.
    cell = cell.max((top[0] - origin[0]).max(top[1] - origin[1]) / (4.0 * n as f64));
    let index = |x: f64, o: f64| ((x - o) / cell).floor() as i64;
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (s, seg) in segments.iter().enumerate() {
        let (a, b) = (points[seg[0]], points[seg[1]]);
        let (lo, hi) = if a[0] <= b[0] { (a, b) } else { (b, a) };
        let (c0, c1) = (index(lo[0], origin[0]), index(hi[0], origin[0]));
        let pad = 1e-9 * cell;
        for cx in c0..=c1 {
            // The segment's y-range within this column (padded against rounding).
            let x0 = (origin[0] + cx as f64 * cell).max(lo[0]);
            let x1 = (origin[0] + (cx + 1) as f64 * cell).min(hi[0]);
            let y_at = |x: f64| {
                if hi[0] == lo[0] {
                    lo[1]
                } else {
                    lo[1] + (hi[1] - lo[1]) * ((x - lo[0]) / (hi[0] - lo[0]))
                }
            };
            let (ya, yb) = if hi[0] == lo[0] { (lo[1], hi[1]) } else { (y_at(x0), y_at(x1)) };
            let (ymin, ymax) = (ya.min(yb).max(a[1].min(b[1])) - pad, ya.max(yb).min(a[1].max(b[1])) + pad);
            for cy in index(ymin, origin[1])..=index(ymax, origin[1]) {
                grid.entry((cx, cy)).or_default().push(s);
            }
        }
    }
    for members in grid.values() {
        for (k, &i) in members.iter().enumerate() {
            for &j in &members[k + 1..] {
                if i != j {
                    test(i.min(j), i.max(j));
                }
            }
        }
    }
}
