//! Clearance in front of each 3D layer column: the distance from the column's foot along its
//! direction to the first boundary triangle (a wall facet, the far field, another boundary) the
//! ray meets, the 3D form of [`crate::room::wall_clearance`]. A real facet's ray starts at its
//! centroid along its normal and ignores the facet itself; a ridge or corner column's ray starts at
//! its wall vertex and ignores the facets that touch that vertex.
//!
//! Broad phase: the one spatial index over the triangles' boxes, searched by branch and bound on
//! the distance at which the ray enters each box.

use crate::geometry::spatial_index::{BoxTree, Bounds};
use crate::geometry::vec3::{ray_triangle_hit, P3};
use rayon::prelude::*;

/// Where a column's ray starts, where it goes and what it must not see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnRay {
    pub origin: P3,
    /// Unit direction into the fluid.
    pub direction: P3,
    pub ignore: Ignore,
}

/// The boundary triangles a ray starts on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ignore {
    /// The triangle with this index in the boundary list (a facet's own).
    Triangle(usize),
    /// Every triangle with a corner at this position (the facets round a wall vertex).
    Corner(P3),
}

/// For every ray, the distance to the first triangle of `triangles` (over `points`) it meets, not
/// counting the ones it ignores; `f64::INFINITY` where it leaves unobstructed.
pub fn clearance_along_rays(points: &[P3], triangles: &[[usize; 3]], rays: &[ColumnRay]) -> Vec<f64> {
    if triangles.is_empty() {
        return vec![f64::INFINITY; rays.len()];
    }
    // padded: the hit test accepts barycentric coordinates 1e-12 outside the triangle
    let index: BoxTree<3> =
        BoxTree::new(triangles.iter().map(|t| Bounds::of_points(t.iter().map(|&v| &points[v])).padded(1e-9)).collect());
    rays.par_iter()
        .map(|ray| {
            let hit = |id: usize| {
                let t = triangles[id];
                let ignored = match ray.ignore {
                    Ignore::Triangle(own) => own == id,
                    Ignore::Corner(p) => t.iter().any(|&v| points[v] == p),
                };
                if ignored {
                    return f64::INFINITY;
                }
                ray_triangle_hit(ray.origin, ray.direction, t.map(|v| points[v])).unwrap_or(f64::INFINITY)
            };
            index.nearest(|b| b.ray_entry(ray.origin, ray.direction), hit).map_or(f64::INFINITY, |(_, t)| t)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube's six faces (two triangles each, normals inwards) and a ray from the middle of
    /// its floor upwards, from a floor corner along the diagonal, and one that leaves through a
    /// gap in the surface.
    #[test]
    fn rays_see_the_nearest_face_but_not_their_own() {
        let points: Vec<P3> = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let triangles: Vec<[usize; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
        let up = ColumnRay { origin: [0.25, 0.5, 0.0], direction: [0.0, 0.0, 1.0], ignore: Ignore::Triangle(0) };
        let s = 1.0 / 3f64.sqrt();
        let diagonal = ColumnRay { origin: [0.0; 3], direction: [s, s, s], ignore: Ignore::Corner([0.0; 3]) };
        let hits = clearance_along_rays(&points, &triangles, &[up, diagonal]);
        assert!((hits[0] - 1.0).abs() < 1e-15, "{hits:?}");
        assert!((hits[1] - 3f64.sqrt()).abs() < 1e-12, "{hits:?}");
        // without the ceiling the upward ray escapes
        let open: Vec<[usize; 3]> = triangles.iter().copied().enumerate().filter(|(i, _)| *i / 2 != 1).map(|(_, t)| t).collect();
        let hits = clearance_along_rays(&points, &open, &[up]);
        assert_eq!(hits, vec![f64::INFINITY]);
    }
}
