//! Constrained Delaunay triangulation of closed 2D boundary loops and the classification of its
//! faces into inside and outside, shared by the air mesh (`air_mesh_2d`) and the fill (`fill_2d`).
//!
//! The triangulation is spade's CDT (docs/DESIGN.md, "Dependency notes": `bulk_load_cdt`). Faces are
//! classified by a flood fill from the unbounded face that flips a parity bit each time it crosses
//! a constraint edge (the even-odd rule evaluated on the triangulation, purely topological): with
//! the frame and every front loop as constraints, odd faces are exactly the fluid — inside the
//! frame, outside every body's front, and inside the front of every enclosed pocket.

pub use crate::geometry::vec2::orient;
use crate::geometry::segment::plain_distance;
use crate::geometry::vec2::{cross, dot, sub};
use crate::geometry::spatial_index::{BoxTree, Bounds};
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::{HashMap, VecDeque};
use std::fmt;

pub type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// Why a set of boundary loops could not be triangulated.
#[derive(Clone, Debug, PartialEq)]
pub enum CdtError {
    /// Two boundary points at exactly the same position.
    DuplicatePoint { first: usize, second: usize },
    /// A coordinate spade refuses (NaN, too large or subnormal).
    BadCoordinate { point: usize },
    /// Two boundary edges cross, overlap, or an edge runs through another boundary point.
    CrossingEdges { edge: [usize; 2] },
    /// The boundary edges do not form closed loops (the parity of a face is ambiguous).
    OpenBoundary,
}

impl fmt::Display for CdtError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CdtError::DuplicatePoint { first, second } => {
                write!(f, "boundary points {first} and {second} coincide")
            }
            CdtError::BadCoordinate { point } => write!(f, "boundary point {point} has an unusable coordinate"),
            CdtError::CrossingEdges { edge } => write!(
                f,
                "boundary edge {}-{} crosses or touches another boundary edge or point",
                edge[0], edge[1]
            ),
            CdtError::OpenBoundary => write!(f, "the boundary edges do not form closed loops"),
        }
    }
}

impl std::error::Error for CdtError {}

/// Builds the CDT of `points` (kept in order: CDT vertex i is `points[i]`) with every `edge` as a
/// constraint, and checks that each edge survived as one constraint edge (no crossing, no point on
/// an edge).
pub fn triangulate(points: &[[f64; 2]], edges: &[[usize; 2]]) -> Result<Cdt, CdtError> {
    check_distinct(points)?;
    for (i, p) in points.iter().enumerate() {
        if spade::validate_coordinate(p[0]).is_err() || spade::validate_coordinate(p[1]).is_err() {
            return Err(CdtError::BadCoordinate { point: i });
        }
    }
    let vertices: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let mut conflict = None;
    let cdt = Cdt::try_bulk_load_cdt(vertices, edges.to_vec(), |e| {
        conflict.get_or_insert(e);
    })
    .map_err(|_| CdtError::BadCoordinate { point: 0 })?;
    if let Some(edge) = conflict {
        return Err(CdtError::CrossingEdges { edge });
    }
    if cdt.num_vertices() != points.len() {
        return Err(CdtError::DuplicatePoint { first: 0, second: 0 });
    }
    for e in edges {
        let (a, b) = (FixedVertexHandle::from_index(e[0]), FixedVertexHandle::from_index(e[1]));
        if !cdt.exists_constraint(a, b) {
            return Err(CdtError::CrossingEdges { edge: *e });
        }
    }
    Ok(cdt)
}

fn check_distinct(points: &[[f64; 2]]) -> Result<(), CdtError> {
    let mut seen: HashMap<[u64; 2], usize> = HashMap::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        // +0.0 and -0.0 are the same position.
        let key = [(p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits()];
        if let Some(&first) = seen.get(&key) {
            return Err(CdtError::DuplicatePoint { first, second: i });
        }
        seen.insert(key, i);
    }
    Ok(())
}

/// The inner faces with odd parity (even-odd rule over the constraint edges), each as its three
/// CDT vertex indices in counter-clockwise order.
pub fn odd_faces(cdt: &Cdt) -> Result<Vec<[usize; 3]>, CdtError> {
    let parity = face_parity(cdt)?;
    Ok(cdt
        .inner_faces()
        .filter(|f| parity[f.fix().index()])
        .map(|f| f.vertices().map(|v| v.fix().index()))
        .collect())
}

/// Parity of every face (index = spade's face index, 0 = the outer face, which is even).
pub fn face_parity(cdt: &Cdt) -> Result<Vec<bool>, CdtError> {
    let n = cdt.num_all_faces();
    // Neighbours of every face across its edges, with whether the edge is a constraint.
    let mut neighbours: Vec<Vec<(usize, bool)>> = vec![Vec::new(); n];
    for face in cdt.inner_faces() {
        let fi = face.fix().index();
        for edge in face.adjacent_edges() {
            let other = edge.rev().face().fix().index();
            let constraint = edge.is_constraint_edge();
            neighbours[fi].push((other, constraint));
            if other == 0 {
                neighbours[0].push((fi, constraint));
            }
        }
    }
    let mut parity: Vec<Option<bool>> = vec![None; n];
    let mut queue = VecDeque::new();
    parity[0] = Some(false);
    queue.push_back(0);
    while let Some(fi) = queue.pop_front() {
        let here = parity[fi].unwrap_or(false);
        for &(other, constraint) in &neighbours[fi] {
            assign(&mut parity, &mut queue, other, here ^ constraint)?;
        }
    }
    Ok(parity.into_iter().map(|p| p.unwrap_or(false)).collect())
}

fn assign(parity: &mut [Option<bool>], queue: &mut VecDeque<usize>, face: usize, p: bool) -> Result<(), CdtError> {
    match parity[face] {
        None => {
            parity[face] = Some(p);
            queue.push_back(face);
            Ok(())
        }
        Some(q) if q == p => Ok(()),
        Some(_) => Err(CdtError::OpenBoundary),
    }
}

/// The closest pair of points nearer than `tolerance`, if any: (i, j, distance), i < j, the
/// smallest (i, j) among equally close pairs.
pub fn close_pair(points: &[[f64; 2]], tolerance: f64) -> Option<(usize, usize, f64)> {
    if !(tolerance > 0.0) {
        return None;
    }
    let index = BoxTree::new(points.iter().map(|&p| Bounds::point(p)).collect());
    let mut best: Option<(usize, usize, f64)> = None;
    for (i, p) in points.iter().enumerate() {
        for j in index.overlapping(&Bounds::point(*p).expanded(tolerance)) {
            if j <= i {
                continue;
            }
            let d = plain_distance(points[j], *p);
            if d < tolerance && best.is_none_or(|b| d < b.2) {
                best = Some((i, j, d));
            }
        }
    }
    best
}

/// Diagonal of the bounding box of `points` (0 when empty).
pub fn extent(points: &[[f64; 2]]) -> f64 {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if points.is_empty() {
        0.0
    } else {
        ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt()
    }
}

/// The three interior angles (degrees) of triangle (a, b, c), at a, b and c.
pub fn angles_deg(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [f64; 3] {
    let angle = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let (u, v) = (sub(q, p), sub(r, p));
        cross(u, v).abs().atan2(dot(u, v)).to_degrees()
    };
    [angle(a, b, c), angle(b, c, a), angle(c, a, b)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(c: [f64; 2], h: f64, ccw: bool) -> Vec<[f64; 2]> {
        let mut v = vec![[c[0] - h, c[1] - h], [c[0] + h, c[1] - h], [c[0] + h, c[1] + h], [c[0] - h, c[1] + h]];
        if !ccw {
            v.reverse();
        }
        v
    }

    #[test]
    fn ring_between_two_squares_is_odd() {
        let mut pts = square([0.0, 0.0], 2.0, true);
        pts.extend(square([0.0, 0.0], 1.0, false));
        let edges = vec![[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4]];
        let cdt = triangulate(&pts, &edges).unwrap();
        let faces = odd_faces(&cdt).unwrap();
        let area: f64 = faces.iter().map(|f| 0.5 * orient(pts[f[0]], pts[f[1]], pts[f[2]])).sum();
        assert!((area - 12.0).abs() < 1e-12, "{area}");
        assert!(faces.iter().all(|f| orient(pts[f[0]], pts[f[1]], pts[f[2]]) > 0.0));
    }

    #[test]
    fn crossing_and_duplicates_are_errors() {
        let pts = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(matches!(triangulate(&pts, &[[0, 1], [2, 3]]), Err(CdtError::CrossingEdges { .. })));
        let dup = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]];
        assert!(matches!(triangulate(&dup, &[]), Err(CdtError::DuplicatePoint { first: 0, second: 2 })));
        // An edge through another boundary point.
        let through = vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(triangulate(&through, &[[0, 1]]).is_err());
        let open = vec![[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.0]];
        let cdt = triangulate(&open, &[[0, 1], [1, 2]]).unwrap();
        assert!(odd_faces(&cdt).is_err());
    }
}
