//! Closed triangle surfaces: every edge shared by exactly two triangles traversing it in opposite
//! directions, every vertex a single fan; connected components, their signed volume (divergence
//! theorem) and an exact point-in-surface test (crossing parity of a segment, Shewchuk's
//! `orient3d` from the `robust` crate).

use crate::FormatError;
use robust::{orient3d, Coord3D};

fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

fn fmt_point(p: [f64; 3]) -> String {
    format!("({}, {}, {})", p[0], p[1], p[2])
}

struct UnionFind(Vec<usize>);

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind((0..n).collect())
    }
    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Checks that the triangles form closed, consistently oriented 2-manifolds and returns their
/// connected components (lists of triangle indices).
pub fn closed_components(points: &[[f64; 3]], triangles: &[[usize; 3]]) -> Result<Vec<Vec<usize>>, FormatError> {
    // Half-edges (min, max, triangle, corner of the edge's start, runs min→max).
    let mut half_edges: Vec<(usize, usize, usize, usize, bool)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            half_edges.push((a.min(b), a.max(b), t, k, a < b));
        }
    }
    half_edges.sort_unstable();
    let mut triangle_sets = UnionFind::new(triangles.len());
    let mut corner_sets = UnionFind::new(3 * triangles.len());
    let edge = |a: usize, b: usize| format!("{}–{}", fmt_point(points[a]), fmt_point(points[b]));
    let mut i = 0;
    while i < half_edges.len() {
        let (a, b) = (half_edges[i].0, half_edges[i].1);
        let mut j = i;
        while j < half_edges.len() && half_edges[j].0 == a && half_edges[j].1 == b {
            j += 1;
        }
        match j - i {
            1 => crate::bail!("open surface: edge {} belongs to one triangle only", edge(a, b)),
            2 => {}
            n => crate::bail!("non-manifold edge {}: {n} triangles share it", edge(a, b)),
        }
        let (h, g) = (half_edges[i], half_edges[i + 1]);
        if h.4 == g.4 {
            crate::bail!(
                "inconsistent orientation: triangles {} and {} run the same way along edge {}",
                h.2,
                g.2,
                edge(a, b)
            );
        }
        triangle_sets.union(h.2, g.2);
        // The corner at a of one triangle is fanned with the corner at a of the other, same at b.
        let corner = |t: usize, k: usize, v: usize| if triangles[t][k] == v { 3 * t + k } else { 3 * t + (k + 1) % 3 };
        corner_sets.union(corner(h.2, h.3, a), corner(g.2, g.3, a));
        corner_sets.union(corner(h.2, h.3, b), corner(g.2, g.3, b));
        i = j;
    }
    // A vertex whose corners form more than one fan is where surfaces touch.
    let mut fan_of_vertex = vec![usize::MAX; points.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let fan = corner_sets.find(3 * t + k);
            if fan_of_vertex[v] == usize::MAX {
                fan_of_vertex[v] = fan;
            } else if fan_of_vertex[v] != fan {
                crate::bail!("non-manifold vertex at {}: the surface touches itself there", fmt_point(points[v]));
            }
        }
    }
    let mut component_of_root = std::collections::HashMap::new();
    let mut components: Vec<Vec<usize>> = Vec::new();
    for t in 0..triangles.len() {
        let root = triangle_sets.find(t);
        let c = *component_of_root.entry(root).or_insert_with(|| {
            components.push(Vec::new());
            components.len() - 1
        });
        components[c].push(t);
    }
    Ok(components)
}

/// Six times the signed volume enclosed by the triangles (positive when they face outward).
pub fn sextuple_volume(points: &[[f64; 3]], triangles: &[[usize; 3]], component: &[usize]) -> f64 {
    let o = points[triangles[component[0]][0]];
    let rel = |v: usize| {
        let p = points[v];
        [p[0] - o[0], p[1] - o[1], p[2] - o[2]]
    };
    component
        .iter()
        .map(|&t| {
            let [a, b, c] = triangles[t].map(rel);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum()
}

/// Bounding box [min, max] of a component.
pub fn bounds(points: &[[f64; 3]], triangles: &[[usize; 3]], component: &[usize]) -> [[f64; 3]; 2] {
    let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
    for &t in component {
        for &v in &triangles[t] {
            for k in 0..3 {
                b[0][k] = b[0][k].min(points[v][k]);
                b[1][k] = b[1][k].max(points[v][k]);
            }
        }
    }
    b
}

/// Whether `p` (not on the surface) lies inside the closed component, by the parity of the
/// crossings of a segment from `p` to far outside. Directions that graze an edge or a vertex are
/// retried with another; `None` if all of them do.
pub fn contains(points: &[[f64; 3]], triangles: &[[usize; 3]], component: &[usize], p: [f64; 3]) -> Option<bool> {
    let [lo, hi] = bounds(points, triangles, component);
    let reach = 2.0 * (0..3).map(|k| (hi[k] - lo[k]).abs() + (p[k] - lo[k]).abs()).sum::<f64>() + 1.0;
    const DIRECTIONS: [[f64; 3]; 6] = [
        [0.5773, 0.5914, 0.5632],
        [-0.3122, 0.8051, -0.5043],
        [0.7217, -0.2718, 0.6365],
        [-0.6511, -0.4987, 0.5722],
        [0.1414, 0.2236, -0.9644],
        [-0.8367, 0.3317, 0.4359],
    ];
    'direction: for d in DIRECTIONS {
        let q = [p[0] + reach * d[0], p[1] + reach * d[1], p[2] + reach * d[2]];
        let mut inside = false;
        for &t in component {
            let [a, b, c] = triangles[t].map(|v| points[v]);
            let sp = orient3d(c3(a), c3(b), c3(c), c3(p));
            let sq = orient3d(c3(a), c3(b), c3(c), c3(q));
            if sq == 0.0 || sp == 0.0 && [a, b, c].contains(&p) {
                continue 'direction;
            }
            if sp == 0.0 || (sp > 0.0) == (sq > 0.0) {
                continue;
            }
            let s = [
                orient3d(c3(p), c3(q), c3(a), c3(b)),
                orient3d(c3(p), c3(q), c3(b), c3(c)),
                orient3d(c3(p), c3(q), c3(c), c3(a)),
            ];
            if s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0) {
                inside = !inside;
            } else if s.contains(&0.0) && !(s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0)) {
                continue 'direction;
            }
        }
        return Some(inside);
    }
    None
}
