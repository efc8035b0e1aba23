//! Closed loops of 2D boundary segments: grouping undirected segments into cycles, their exact
//! orientation and exact point-in-loop winding numbers (Shewchuk's `orient2d`, `robust` crate;
//! winding number by D. Sunday's crossing rule).

use crate::FormatError;
use robust::{orient2d, Coord};

/// One closed loop: `vertices[i] → vertices[i+1]` (cyclically) is segment `segments[i]`.
#[derive(Clone, Debug)]
pub struct Loop {
    pub vertices: Vec<usize>,
    pub segments: Vec<usize>,
}

pub fn coord(p: [f64; 3]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Groups segments (pairs of point indices, in any direction) into closed loops. Every vertex a
/// segment uses must have exactly two segments; the error names the first vertex that has not.
pub fn group(points: &[[f64; 3]], segments: &[[usize; 2]]) -> Result<Vec<Loop>, FormatError> {
    let mut degree = vec![0usize; points.len()];
    for (s, &[a, b]) in segments.iter().enumerate() {
        if a == b {
            let p = points[a];
            crate::bail!("zero-length segment {s} at ({}, {})", p[0], p[1]);
        }
        degree[a] += 1;
        degree[b] += 1;
    }
    for (v, &d) in degree.iter().enumerate() {
        let p = points[v];
        match d {
            0 | 2 => {}
            1 => crate::bail!("open loop at ({}, {}): a boundary ends there", p[0], p[1]),
            d => crate::bail!("self-touching boundary: {d} segments meet at ({}, {})", p[0], p[1]),
        }
    }
    // incident[2v], incident[2v+1]: the two segments at vertex v.
    let mut incident = vec![usize::MAX; 2 * points.len()];
    for (s, &[a, b]) in segments.iter().enumerate() {
        for v in [a, b] {
            let slot = if incident[2 * v] == usize::MAX { 2 * v } else { 2 * v + 1 };
            incident[slot] = s;
        }
    }
    let mut used = vec![false; segments.len()];
    let mut loops = Vec::new();
    for first in 0..segments.len() {
        if used[first] {
            continue;
        }
        let start = segments[first][0];
        let mut lp = Loop { vertices: vec![start], segments: Vec::new() };
        let (mut at, mut seg) = (start, first);
        loop {
            used[seg] = true;
            lp.segments.push(seg);
            let [a, b] = segments[seg];
            at = if a == at { b } else { a };
            if at == start {
                break;
            }
            lp.vertices.push(at);
            let [s0, s1] = [incident[2 * at], incident[2 * at + 1]];
            seg = if s0 == seg { s1 } else { s0 };
        }
        loops.push(lp);
    }
    Ok(loops)
}

impl Loop {
    /// Twice the signed area (shoelace, relative to the first vertex for accuracy).
    pub fn doubled_area(&self, points: &[[f64; 3]]) -> f64 {
        let o = points[self.vertices[0]];
        let n = self.vertices.len();
        (0..n)
            .map(|i| {
                let p = points[self.vertices[i]];
                let q = points[self.vertices[(i + 1) % n]];
                (p[0] - o[0]) * (q[1] - o[1]) - (q[0] - o[0]) * (p[1] - o[1])
            })
            .sum()
    }

    /// Whether the loop runs counter-clockwise, decided exactly at its lexicographically smallest
    /// vertex (a convex corner of any simple polygon). Valid once the loop is known to be simple.
    pub fn is_counter_clockwise(&self, points: &[[f64; 3]]) -> bool {
        let n = self.vertices.len();
        let key = |i: usize| {
            let p = points[self.vertices[i]];
            (p[0], p[1])
        };
        let lowest = (0..n).min_by(|&i, &j| key(i).partial_cmp(&key(j)).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(0);
        let prev = points[self.vertices[(lowest + n - 1) % n]];
        let next = points[self.vertices[(lowest + 1) % n]];
        orient2d(coord(prev), coord(points[self.vertices[lowest]]), coord(next)) > 0.0
    }

    /// Exact winding number of the loop (in its vertex order) around `p`, which must not lie on
    /// the loop.
    pub fn winding_number(&self, points: &[[f64; 3]], p: [f64; 3]) -> i64 {
        let n = self.vertices.len();
        let mut winding = 0;
        for i in 0..n {
            let a = points[self.vertices[i]];
            let b = points[self.vertices[(i + 1) % n]];
            if a[1] <= p[1] {
                if b[1] > p[1] && orient2d(coord(a), coord(b), coord(p)) > 0.0 {
                    winding += 1;
                }
            } else if b[1] <= p[1] && orient2d(coord(a), coord(b), coord(p)) < 0.0 {
                winding -= 1;
            }
        }
        winding
    }

    /// Bounding box [xmin, ymin, xmax, ymax].
    pub fn bounds(&self, points: &[[f64; 3]]) -> [f64; 4] {
        let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for &v in &self.vertices {
            let p = points[v];
            b = [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])];
        }
        b
    }

    pub fn reverse(&mut self) {
        // vertices v0 v1 ... v(n-1) with segments s_i = (v_i, v_i+1) become v0 v(n-1) ... v1 with
        // segments s_(n-1) ... s_0.
        self.vertices[1..].reverse();
        self.segments.reverse();
    }
}
