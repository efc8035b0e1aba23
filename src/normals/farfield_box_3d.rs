//! The far field made when a 3D input has none: the 2D frame's rule in 3D — a cube of side K × the
//! walls' largest extent, centred on their bounding box, each face cut into ⌈K⌉ × ⌈K⌉ squares of
//! two triangles (about one wall extent each), right-hand normals into the box (the fluid, SPEC.md
//! §2), marker 2.

use crate::geometry::vec3::P3;

/// The cube's points and triangles around walls spanning `[min, max]`; `None` when the walls
/// have no extent or K ≤ 1.
pub fn box_around(min: P3, max: P3, k: f64) -> Option<(Vec<P3>, Vec<[usize; 3]>)> {
    let extent = (0..3).map(|d| max[d] - min[d]).fold(0.0, f64::max);
    if !(extent > 0.0 && extent.is_finite() && k > 1.0 && k.is_finite()) {
        return None;
    }
    let half = 0.5 * k * extent;
    let centre: P3 = std::array::from_fn(|d| 0.5 * (min[d] + max[d]));
    let n = (k.ceil() as usize).clamp(1, 200);
    let mut points: Vec<P3> = Vec::new();
    let mut index: std::collections::HashMap<[usize; 3], usize> = std::collections::HashMap::new();
    let mut point = |g: [usize; 3]| {
        *index.entry(g).or_insert_with(|| {
            points.push(std::array::from_fn(|d| centre[d] - half + 2.0 * half * g[d] as f64 / n as f64));
            points.len() - 1
        })
    };
    let mut triangles = Vec::with_capacity(12 * n * n);
    // Face `axis` at grid coordinate `level` (0 or n); (u, v) the other two axes in cyclic order,
    // so (u × v) points along +axis: into the box on the face at 0.
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for level in [0, n] {
            for i in 0..n {
                for j in 0..n {
                    let g = |a: usize, b: usize| {
                        let mut c = [0; 3];
                        c[axis] = level;
                        c[u] = a;
                        c[v] = b;
                        c
                    };
                    let (p00, p10, p11, p01) = (point(g(i, j)), point(g(i + 1, j)), point(g(i + 1, j + 1)), point(g(i, j + 1)));
                    if level == 0 {
                        triangles.push([p00, p10, p11]);
                        triangles.push([p00, p11, p01]);
                    } else {
                        triangles.push([p00, p11, p10]);
                        triangles.push([p00, p01, p11]);
                    }
                }
            }
        }
    }
    Some((points, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec3;

    #[test]
    fn box_is_closed_and_faces_inwards() {
        let (points, triangles) = box_around([0.0; 3], [1.0, 2.0, 0.5], 3.0).unwrap();
        assert_eq!(triangles.len(), 12 * 9);
        let centre = [0.5, 1.0, 0.25];
        let mut edges = std::collections::HashSet::new();
        for t in &triangles {
            let [a, b, c] = t.map(|v| points[v]);
            assert!(vec3::orient(a, b, c, centre) > 0.0, "normal into the box");
            for k in 0..3 {
                assert!(edges.insert((t[k], t[(k + 1) % 3])));
            }
        }
        assert!(edges.iter().all(|&(a, b)| edges.contains(&(b, a))), "closed");
        assert!(box_around([0.0; 3], [0.0; 3], 3.0).is_none() && box_around([0.0; 3], [1.0; 3], 1.0).is_none());
    }
}
