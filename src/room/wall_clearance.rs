//! Clearance in front of each wall segment: the distance from the segment's midpoint along its
//! fluid-side normal to the first other boundary (wall or far field) the ray meets. Layer heights
//! are judged against the height a segment has room for, A = min(V_ideal, ½·clearance − retention
//! height).
//!
//! Broad phase: the spatial index of the boundary segments, searched by branch and bound on the
//! distance at which the ray enters each box.

use crate::geometry::segment::{midpoint_and_normal, ray_hit};
use crate::geometry::spatial_index::{BoxTree, Bounds};
use rayon::prelude::*;

type P2 = [f64; 2];

/// For each segment in `walls` (point index pairs with the fluid on the left), the clearance along
/// its left normal to the nearest segment of `boundary` other than itself (`walls[i]` is matched
/// by equal endpoints), with that boundary segment (its index in `boundary`). `f64::INFINITY` and
/// no segment where the ray leaves the domain unobstructed.
pub fn wall_clearance_hits(points: &[P2], walls: &[[usize; 2]], boundary: &[[usize; 2]]) -> Vec<(f64, Option<usize>)> {
    if boundary.is_empty() {
        return vec![(f64::INFINITY, None); walls.len()];
    }
    // padded: ray_hit accepts hits 1e-12 of a segment's length beyond its ends
    let index: BoxTree<2> =
        BoxTree::new(boundary.iter().map(|s| Bounds::of_points([&points[s[0]], &points[s[1]]]).padded(1e-9)).collect());
    walls
        .par_iter()
        .map(|w| match midpoint_and_normal(points[w[0]], points[w[1]]) {
            Some((origin, direction, _)) => first_hit(&index, points, boundary, origin, direction, *w),
            None => (f64::INFINITY, None),
        })
        .collect()
}

/// The ray's first hit: (t, index into `boundary`), the smallest index among equal t; (+∞, None)
/// when it leaves unobstructed.
fn first_hit(index: &BoxTree<2>, points: &[P2], boundary: &[[usize; 2]], origin: P2, direction: P2, own: [usize; 2]) -> (f64, Option<usize>) {
    let hit = |id: usize| {
        let s = boundary[id];
        if s == own {
            return f64::INFINITY;
        }
        ray_hit(origin, direction, points[s[0]], points[s[1]]).unwrap_or(f64::INFINITY)
    };
    match index.nearest(|b| b.ray_entry(origin, direction), hit) {
        Some((id, t)) => (t, Some(id)),
        None => (f64::INFINITY, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over every boundary segment.
    fn brute(points: &[P2], walls: &[[usize; 2]], boundary: &[[usize; 2]]) -> Vec<f64> {
        walls
            .iter()
            .map(|w| {
                let (a, b) = (points[w[0]], points[w[1]]);
                let t = [b[0] - a[0], b[1] - a[1]];
                let l = (t[0] * t[0] + t[1] * t[1]).sqrt();
                let o = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                let d = [-t[1] / l, t[0] / l];
                boundary
                    .iter()
                    .filter(|s| **s != *w)
                    .filter_map(|s| ray_hit(o, d, points[s[0]], points[s[1]]))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn two_squares_facing_each_other_see_the_gap() {
        // square A: [0,1]², clockwise (body); square B: [1.25, 2.25]×[0,1], clockwise; frame ccw
        let mut points: Vec<P2> = vec![[0., 0.], [0., 1.], [1., 1.], [1., 0.]];
        points.extend([[1.25, 0.], [1.25, 1.], [2.25, 1.], [2.25, 0.]]);
        points.extend([[-5., -5.], [5., -5.], [5., 5.], [-5., 5.]]);
        let walls = vec![[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]];
        let mut boundary = walls.clone();
        boundary.extend([[8, 9], [9, 10], [10, 11], [11, 8]]);
        let c: Vec<f64> = wall_clearance_hits(&points, &walls, &boundary).iter().map(|h| h.0).collect();
        assert!((c[2] - 0.25).abs() < 1e-12, "right side of A faces B across 0.25: {}", c[2]);
        assert!((c[4] - 0.25).abs() < 1e-12, "left side of B faces A: {}", c[4]);
        assert!((c[1] - 4.0).abs() < 1e-12, "top of A faces the frame 4 away: {}", c[1]);
        assert_eq!(c, brute(&points, &walls, &boundary));
    }

    #[test]
    fn index_matches_brute_force_on_a_wavy_annulus() {
        let n = 300;
        let mut points = Vec::new();
        for k in 0..n {
            let a = -(k as f64) / n as f64 * std::f64::consts::TAU; // clockwise body
            let r = 1.0 + 0.3 * (7.0 * a).sin();
            points.push([r * a.cos(), r * a.sin()]);
        }
        for k in 0..64 {
            let a = k as f64 / 64.0 * std::f64::consts::TAU; // counter-clockwise frame
            points.push([4.0 * a.cos(), 4.0 * a.sin()]);
        }
        let walls: Vec<[usize; 2]> = (0..n).map(|k| [k, (k + 1) % n]).collect();
        let mut boundary = walls.clone();
        boundary.extend((0..64).map(|k| [n + k, n + (k + 1) % 64]));
        let fast: Vec<f64> = wall_clearance_hits(&points, &walls, &boundary).iter().map(|h| h.0).collect();
        let slow = brute(&points, &walls, &boundary);
        for (f, s) in fast.iter().zip(&slow) {
            assert!((f - s).abs() <= 1e-12 * s.max(1.0), "{f} vs {s}");
        }
    }
}
