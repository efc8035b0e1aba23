//! Segments in the plane: distances between points and segments and between two segments, their
//! closest points, a ray's hit, a segment's midpoint and normal. Distances are the plain
//! √(dx² + dy²) of the projected points (not `hypot`), so that every stage measures a gap to the
//! same last bit.

use super::vec2::{orient, P2};

/// The parameter t ∈ [0, 1] of the point of segment a → a + d closest to p (0 for a point
/// segment).
pub fn projection_parameter(p: P2, a: P2, d: P2) -> f64 {
    let l2 = d[0] * d[0] + d[1] * d[1];
    if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// √(dx² + dy²) between a and b.
pub fn plain_distance(a: P2, b: P2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// a + t·d.
fn along(a: P2, d: P2, t: f64) -> P2 {
    [a[0] + t * d[0], a[1] + t * d[1]]
}

/// Distance from p to segment ab.
pub fn point_segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    plain_distance(p, along(a, d, projection_parameter(p, a, d)))
}

/// Distance between segments ab and cd: 0 when they cross (decided exactly), else the least of
/// the four end-point-to-segment distances.
pub fn segment_distance(a: P2, b: P2, c: P2, d: P2) -> f64 {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Closest points of segments p0p1 and q0q1: (distance, t on p, u on q), the points being
/// p0 + t·(p1 − p0) and q0 + u·(q1 − q0). A crossing (found in floating point) gives distance 0.
pub fn closest_points(p0: P2, p1: P2, q0: P2, q1: P2) -> (f64, f64, f64) {
    let d1 = [p1[0] - p0[0], p1[1] - p0[1]];
    let d2 = [q1[0] - q0[0], q1[1] - q0[1]];
    let cross = |a: P2, b: P2| a[0] * b[1] - a[1] * b[0];
    let denominator = cross(d1, d2);
    if denominator != 0.0 {
        let w = [q0[0] - p0[0], q0[1] - p0[1]];
        let t = cross(w, d2) / denominator;
        let u = cross(w, d1) / denominator;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
            return (0.0, t, u);
        }
    }
    // otherwise the minimum is at an end point of one of them
    let candidates = [
        (0.0, projection_parameter(p0, q0, d2)),
        (1.0, projection_parameter(p1, q0, d2)),
        (projection_parameter(q0, p0, d1), 0.0),
        (projection_parameter(q1, p0, d1), 1.0),
    ];
    candidates
        .iter()
        .map(|&(t, u)| (plain_distance(along(p0, d1, t), along(q0, d2, u)), t, u))
        .fold((f64::INFINITY, 0.0, 0.0), |best, c| if c.0 < best.0 { c } else { best })
}

/// Ray parameter t > 0 where origin + t·direction meets segment ab, if it does (hits up to 1e-12
/// of the segment beyond either end count, so that a ray through a shared vertex hits).
pub fn ray_hit(origin: P2, direction: P2, a: P2, b: P2) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let denominator = direction[0] * e[1] - direction[1] * e[0];
    if denominator == 0.0 {
        return None;
    }
    let w = [a[0] - origin[0], a[1] - origin[1]];
    let t = (w[0] * e[1] - w[1] * e[0]) / denominator;
    let u = (w[0] * direction[1] - w[1] * direction[0]) / denominator;
    (t > 0.0 && (-1e-12..=1.0 + 1e-12).contains(&u)).then_some(t)
}

/// The midpoint of segment ab, its left unit normal (the fluid side of a wall segment, SPEC.md §2)
/// and its length; None for a zero-length segment.
pub fn midpoint_and_normal(a: P2, b: P2) -> Option<(P2, P2, f64)> {
    let t = [b[0] - a[0], b[1] - a[1]];
    let length = (t[0] * t[0] + t[1] * t[1]).sqrt();
    (length > 0.0).then(|| ([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])], [-t[1] / length, t[0] / length], length))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_of_crossing_parallel_and_skew_segments() {
        // crossing
        assert_eq!(segment_distance([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]), 0.0);
        let (d, t, u) = closest_points([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]);
        assert_eq!((d, t, u), (0.0, 0.5, 0.5));
        // parallel, 1 apart, overlapping in x
        assert_eq!(segment_distance([0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [3.0, 1.0]), 1.0);
        assert_eq!(closest_points([0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [3.0, 1.0]).0, 1.0);
        // end point to the inside of the other: (3, 4) from (0, 0)-(0, 1) is √(9 + 9)
        let far = segment_distance([3.0, 4.0], [5.0, 4.0], [0.0, 0.0], [0.0, 1.0]);
        assert!((far - 18f64.sqrt()).abs() < 1e-15);
        let (d, t, u) = closest_points([3.0, 4.0], [5.0, 4.0], [0.0, 0.0], [0.0, 1.0]);
        assert_eq!((d, t, u), (far, 0.0, 1.0));
        // a point segment
        assert_eq!(point_segment_distance([1.0, 1.0], [0.0, 0.0], [0.0, 0.0]), 2f64.sqrt());
        assert_eq!(point_segment_distance([0.5, 2.0], [0.0, 0.0], [1.0, 0.0]), 2.0);
    }

    #[test]
    fn rays_hit_the_nearest_crossing_and_shared_vertices() {
        assert_eq!(ray_hit([0.0, 0.0], [1.0, 0.0], [2.0, -1.0], [2.0, 1.0]), Some(2.0));
        assert_eq!(ray_hit([0.0, 0.0], [-1.0, 0.0], [2.0, -1.0], [2.0, 1.0]), None);
        assert_eq!(ray_hit([0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]), Some(2.0));
        assert_eq!(ray_hit([0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]), None);
        let (m, n, l) = midpoint_and_normal([0.0, 0.0], [2.0, 0.0]).unwrap();
        assert_eq!((m, n, l), ([1.0, 0.0], [-0.0, 1.0], 2.0));
        assert!(midpoint_and_normal([1.0, 1.0], [1.0, 1.0]).is_none());
    }
}
