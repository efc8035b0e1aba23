//! Loops of 2D boundary segments: chaining edges (directed or not) into loops and open chains,
//! grouping undirected segments into closed loops, their exact orientation and exact point-in-loop
//! winding numbers (Shewchuk's `orient2d`, `robust` crate; winding number by D. Sunday's crossing
//! rule).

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

/// How a chain of edges goes on at a vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Travel {
    /// Edge a → b goes on with the edge that starts at b, if exactly one does.
    Directed,
    /// An edge goes on through a vertex that has exactly two edges, in either direction.
    Undirected,
}

/// A maximal run of edges, each edge in one chain: `edges[k]` runs from `vertices[k]` to
/// `vertices[k + 1]`, and when `closed` the last one back to `vertices[0]` (`vertices` then has
/// one entry per edge, else one more).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chain {
    pub edges: Vec<usize>,
    pub vertices: Vec<usize>,
    pub closed: bool,
    /// Position in `edges` of the edge the chain was started from: its smallest edge index.
    pub start: usize,
}

/// Chains edges (pairs of vertex indices): from each edge not yet chained, in index order, the
/// walk goes forward from its first vertex until it closes or cannot go on, then, if open,
/// backward from that first vertex. Chains come in the order of their smallest edge.
pub fn chains(edges: &[[usize; 2]], travel: Travel) -> Vec<Chain> {
    let vertex_count = edges.iter().flatten().max().map_or(0, |&v| v + 1);
    // per vertex: the edges leaving and arriving (Directed), or all edges at it (Undirected),
    // at most two of each kept, with their count
    let mut leaving = vec![(0usize, [usize::MAX; 2]); vertex_count];
    let mut arriving = vec![(0usize, [usize::MAX; 2]); vertex_count];
    let note = |list: &mut (usize, [usize; 2]), e: usize| {
        if list.0 < 2 {
            list.1[list.0] = e;
        }
        list.0 += 1;
    };
    for (e, &[a, b]) in edges.iter().enumerate() {
        note(&mut leaving[a], e);
        match travel {
            Travel::Directed => note(&mut arriving[b], e),
            Travel::Undirected => note(&mut leaving[b], e),
        }
    }
    let mut chained = vec![false; edges.len()];
    // the edge after `from` at vertex v, walking away from `from`, if there is one and it is free
    let next = |v: usize, from: usize, forward: bool, chained: &[bool]| -> Option<usize> {
        let candidate = match travel {
            Travel::Directed => {
                let list = if forward { &leaving[v] } else { &arriving[v] };
                (list.0 == 1).then_some(list.1[0])
            }
            Travel::Undirected => {
                let (count, [x, y]) = leaving[v];
                (count == 2).then_some(if x == from { y } else { x })
            }
        };
        candidate.filter(|&n| n != from && !chained[n])
    };
    let other_end = |e: usize, v: usize| if edges[e][0] == v { edges[e][1] } else { edges[e][0] };
    let mut result = Vec::new();
    for first in 0..edges.len() {
        if chained[first] {
            continue;
        }
        let origin = edges[first][0];
        let mut chain = Chain { edges: Vec::new(), vertices: vec![origin], closed: false, start: 0 };
        let (mut e, mut at) = (first, origin);
        loop {
            chained[e] = true;
            chain.edges.push(e);
            at = other_end(e, at);
            // back at the first vertex through another edge: a closed loop
            let back = match travel {
                Travel::Directed => at == origin,
                Travel::Undirected => e != first && at == origin && leaving[at].0 == 2,
            };
            if back {
                chain.closed = true;
                break;
            }
            chain.vertices.push(at);
            match next(at, e, true, &chained) {
                Some(n) => e = n,
                None => break,
            }
        }
        if !chain.closed {
            let mut backward = Vec::new();
            let (mut at, mut previous) = (origin, first);
            while let Some(n) = next(at, previous, false, &chained) {
                chained[n] = true;
                at = other_end(n, at);
                backward.push((n, at));
                previous = n;
            }
            chain.start = backward.len();
            let mut vertices: Vec<usize> = backward.iter().rev().map(|&(_, v)| v).collect();
            vertices.append(&mut chain.vertices);
            let mut chained_edges: Vec<usize> = backward.iter().rev().map(|&(n, _)| n).collect();
            chained_edges.append(&mut chain.edges);
            chain.vertices = vertices;
            chain.edges = chained_edges;
        }
        result.push(chain);
    }
    result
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
    Ok(chains(segments, Travel::Undirected)
        .into_iter()
        .map(|chain| Loop { vertices: chain.vertices, segments: chain.edges })
        .collect())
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

    pub fn reverse(&mut self) {
        // vertices v0 v1 ... v(n-1) with segments s_i = (v_i, v_i+1) become v0 v(n-1) ... v1 with
        // segments s_(n-1) ... s_0.
        self.vertices[1..].reverse();
        self.segments.reverse();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directed_loops_and_an_open_path_are_chained_from_their_smallest_edge() {
        // loop 0 → 1 → 2 → 0 given out of order, a path 5 → 6 → 7 → 8 whose middle edge comes first
        let edges = [[1, 2], [6, 7], [0, 1], [2, 0], [7, 8], [5, 6]];
        let found = chains(&edges, Travel::Directed);
        assert_eq!(found.len(), 2);
        assert_eq!(found[0], Chain { edges: vec![0, 3, 2], vertices: vec![1, 2, 0], closed: true, start: 0 });
        assert_eq!(found[1], Chain { edges: vec![5, 1, 4], vertices: vec![5, 6, 7, 8], closed: false, start: 1 });
    }

    #[test]
    fn undirected_chains_follow_either_direction_and_stop_at_branches() {
        // a square with edges in mixed directions, and a Y: 10-11, 11-12, 11-13 (11 has degree 3)
        let edges = [[0, 1], [2, 1], [2, 3], [0, 3], [10, 11], [11, 12], [13, 11]];
        let found = chains(&edges, Travel::Undirected);
        assert_eq!(found[0], Chain { edges: vec![0, 1, 2, 3], vertices: vec![0, 1, 2, 3], closed: true, start: 0 });
        let rest: Vec<Vec<usize>> = found[1..].iter().map(|c| c.edges.clone()).collect();
        assert_eq!(rest, vec![vec![4], vec![5], vec![6]]);
        assert!(found[1..].iter().all(|c| !c.closed && c.vertices.len() == 2));
        // every edge once
        let mut all: Vec<usize> = found.iter().flat_map(|c| c.edges.clone()).collect();
        all.sort_unstable();
        assert_eq!(all, (0..edges.len()).collect::<Vec<_>>());
    }

    #[test]
    fn group_reports_open_and_branching_boundaries() {
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let square = group(&points, &[[0, 1], [2, 1], [2, 3], [3, 0]]).unwrap();
        assert_eq!((square[0].vertices.clone(), square[0].segments.clone()), (vec![0, 1, 2, 3], vec![0, 1, 2, 3]));
        assert!(square[0].is_counter_clockwise(&points));
        assert!(group(&points, &[[0, 1], [1, 2]]).unwrap_err().to_string().contains("open loop"));
        assert!(group(&points, &[[0, 1], [1, 2], [2, 0], [1, 3], [3, 1]]).unwrap_err().to_string().contains("4 segments meet"));
    }
}
