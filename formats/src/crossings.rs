//! Exact check that 2D boundary segments neither cross nor touch, except consecutive segments at
//! their shared vertex. Broad phase: the spatial index of the segments' boxes; narrow phase:
//! Shewchuk's exact `orient2d`.

use crate::loops::coord;
use crate::FormatError;
use robust::orient2d;
use crate::spatial_index::BoxTree;

/// Fails with the location of the first crossing or touching pair of segments.
/// `loop_of[s]` is the loop segment `s` belongs to (for the message).
pub fn check(points: &[[f64; 3]], segments: &[[usize; 2]], loop_of: &[usize]) -> Result<(), FormatError> {
    // The smallest failing pair is reported.
    let index: BoxTree<2> = BoxTree::of_segments(points, segments);
    let first = index.first_overlapping_pair(|i, j| contact(points, segments[i], segments[j]).is_some());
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
