//! Clearance in front of each wall segment: the distance from the segment's midpoint along its
//! fluid-side normal to the first other boundary (wall or far field) the ray meets. Issue 4 judges
//! layer heights against the height a segment has room for,
//! A = min(V_ideal, ½·clearance − retention height).
//!
//! Broad phase: the boundary segments are binned in a uniform grid and each ray walks the grid
//! cells it crosses (Amanatides & Woo, "A fast voxel traversal algorithm", 1987), stopping at the
//! first cell row beyond the nearest hit found so far.

use rayon::prelude::*;

type P2 = [f64; 2];

struct Grid {
    origin: P2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Segment ids per cell, row-major.
    bins: Vec<Vec<usize>>,
}

impl Grid {
    fn new(points: &[P2], segments: &[[usize; 2]]) -> Grid {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for s in segments {
            for &v in s {
                for d in 0..2 {
                    lo[d] = lo[d].min(points[v][d]);
                    hi[d] = hi[d].max(points[v][d]);
                }
            }
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        // about 2 segments per cell on average, at most 1024 cells a side
        let side = ((segments.len() as f64 / 2.0).sqrt().ceil() as usize).clamp(1, 1024);
        let cell = extent / side as f64 * (1.0 + 1e-9);
        let nx = (((hi[0] - lo[0]) / cell).floor() as usize + 1).min(side + 1);
        let ny = (((hi[1] - lo[1]) / cell).floor() as usize + 1).min(side + 1);
        let mut grid = Grid { origin: lo, cell, nx, ny, bins: vec![Vec::new(); nx * ny] };
        for (id, s) in segments.iter().enumerate() {
            let (a, b) = (points[s[0]], points[s[1]]);
            let (i0, j0) = grid.cell_of([a[0].min(b[0]), a[1].min(b[1])]);
            let (i1, j1) = grid.cell_of([a[0].max(b[0]), a[1].max(b[1])]);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    grid.bins[j * nx + i].push(id);
                }
            }
        }
        grid
    }

    fn cell_of(&self, p: P2) -> (usize, usize) {
        let i = ((p[0] - self.origin[0]) / self.cell).floor().max(0.0) as usize;
        let j = ((p[1] - self.origin[1]) / self.cell).floor().max(0.0) as usize;
        (i.min(self.nx - 1), j.min(self.ny - 1))
    }
}

/// Ray parameter t > 0 where origin + t·direction meets segment (a, b), if it does.
fn ray_segment(origin: P2, direction: P2, a: P2, b: P2) -> Option<f64> {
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

/// For each segment in `walls` (point index pairs with the fluid on the left), the clearance along
/// its left normal to the nearest segment of `boundary` other than itself (`walls[i]` is matched
/// by equal endpoints), with that boundary segment (its index in `boundary`). `f64::INFINITY` and
/// no segment where the ray leaves the domain unobstructed.
pub fn wall_clearance_hits(points: &[P2], walls: &[[usize; 2]], boundary: &[[usize; 2]]) -> Vec<(f64, Option<usize>)> {
    if boundary.is_empty() {
        return vec![(f64::INFINITY, None); walls.len()];
    }
    let grid = Grid::new(points, boundary);
    walls
        .par_iter()
        .map(|w| match midpoint_and_normal(points[w[0]], points[w[1]]) {
            Some((origin, direction, _)) => march(&grid, points, boundary, origin, direction, *w),
            None => (f64::INFINITY, None),
        })
        .collect()
}

/// The midpoint of segment ab, its left unit normal and its length; None for a zero-length one.
pub(crate) fn midpoint_and_normal(a: P2, b: P2) -> Option<(P2, P2, f64)> {
    let t = [b[0] - a[0], b[1] - a[1]];
    let length = (t[0] * t[0] + t[1] * t[1]).sqrt();
    (length > 0.0).then(|| ([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])], [-t[1] / length, t[0] / length], length))
}

/// The ray's first hit: (t, index into `boundary`), (+∞, None) when it leaves unobstructed.
fn march(grid: &Grid, points: &[P2], boundary: &[[usize; 2]], origin: P2, direction: P2, own: [usize; 2]) -> (f64, Option<usize>) {
    let (mut i, mut j) = grid.cell_of(origin);
    let step = |d: f64| if d > 0.0 { 1i64 } else { -1i64 };
    let (si, sj) = (step(direction[0]), step(direction[1]));
    let boundary_of = |k: usize, s: i64, o: f64, d: f64| -> f64 {
        if d == 0.0 {
            return f64::INFINITY;
        }
        let edge = grid.origin[k] + (if s > 0 { 1.0 } else { 0.0 }) * grid.cell + o;
        (edge - if k == 0 { origin[0] } else { origin[1] }) / d
    };
    let mut t_next_x = boundary_of(0, si, i as f64 * grid.cell, direction[0]);
    let mut t_next_y = boundary_of(1, sj, j as f64 * grid.cell, direction[1]);
    let dt_x = if direction[0] != 0.0 { grid.cell / direction[0].abs() } else { f64::INFINITY };
    let dt_y = if direction[1] != 0.0 { grid.cell / direction[1].abs() } else { f64::INFINITY };
    let mut best = (f64::INFINITY, None);
    loop {
        for &id in &grid.bins[j * grid.nx + i] {
            let s = boundary[id];
            if s == own {
                continue;
            }
            if let Some(t) = ray_segment(origin, direction, points[s[0]], points[s[1]]) {
                if t < best.0 || (t == best.0 && Some(id) < best.1) {
                    best = (t, Some(id));
                }
            }
        }
        let t_exit = t_next_x.min(t_next_y);
        if best.0 <= t_exit {
            return best;
        }
        if t_next_x < t_next_y {
            let n = i as i64 + si;
            if n < 0 || n >= grid.nx as i64 {
                return best;
            }
            i = n as usize;
            t_next_x += dt_x;
        } else {
            let n = j as i64 + sj;
            if n < 0 || n >= grid.ny as i64 {
                return best;
            }
            j = n as usize;
            t_next_y += dt_y;
        }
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
                    .filter_map(|s| ray_segment(o, d, points[s[0]], points[s[1]]))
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
    fn grid_matches_brute_force_on_a_wavy_annulus() {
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
