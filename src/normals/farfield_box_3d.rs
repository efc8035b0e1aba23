//! The far field made when a 3D input has none: the 2D frame's rule in 3D — a cube of side K × the
//! walls' largest extent, centred on their bounding box, right-hand normals into the box (the
//! fluid, SPEC.md §2), marker 2. Each face is a tensor grid of rectangles cut into two triangles,
//! its lines along each axis at the far-field spacing (`farfield_spacing`: the size the fill's
//! gradation reaches at that distance from the walls, the smaller of the two faces' along that
//! axis, so that neighbouring faces share their edge points): about 9 × 9 rectangles per face
//! whatever K, instead of ⌈K⌉ × ⌈K⌉. TetGen's -Y never splits these facets, so their spacing is
//! the far-field tets' size.

use crate::geometry::spatial_index::Bounds;
use crate::geometry::vec3::P3;
use crate::normals::farfield_spacing::FarFieldSpacing;

/// The longest edge of the wall triangles (h₀ of the far-field spacing).
pub fn longest_edge(points: &[P3], triangles: &[[usize; 3]]) -> f64 {
    let length = |a: P3, b: P3| (0..3).map(|d| (b[d] - a[d]).powi(2)).sum::<f64>().sqrt();
    triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| length(points[a], points[b]))
        .fold(0.0, f64::max)
}

/// The cube's points and triangles around walls spanning `[min, max]` whose longest triangle
/// edge is `longest_edge`; `None` when the walls have no extent or K ≤ 1.
pub fn box_around(min: P3, max: P3, k: f64, longest_edge: f64) -> Option<(Vec<P3>, Vec<[usize; 3]>)> {
    let extent = (0..3).map(|d| max[d] - min[d]).fold(0.0, f64::max);
    if !(extent > 0.0 && extent.is_finite() && k > 1.0 && k.is_finite() && (k * extent).is_finite() && longest_edge > 0.0) {
        return None;
    }
    let half = 0.5 * k * extent;
    let centre: P3 = std::array::from_fn(|d| 0.5 * (min[d] + max[d]));
    let spacing = FarFieldSpacing::new(Bounds { lo: min, hi: max }, longest_edge, k * extent);
    // Grid coordinates along each axis: split along the middle line of each face parallel to
    // the axis (the line nearest the walls), the finer of the two kinds of face.
    let lines: Vec<Vec<f64>> = (0..3)
        .map(|d| {
            let mut best: Vec<f64> = Vec::new();
            for e in [(d + 1) % 3, (d + 2) % 3] {
                let along = |t: f64| -> P3 {
                    let mut p = centre;
                    p[d] = t;
                    p[e] = centre[e] + half;
                    p
                };
                let (a, b) = (along(centre[d] - half), along(centre[d] + half));
                let split: Vec<f64> = spacing.split(a, b).iter().map(|p| p[d]).collect();
                if split.len() > best.len() {
                    best = split;
                }
            }
            let mut line = vec![centre[d] - half];
            line.extend(best);
            line.push(centre[d] + half);
            line
        })
        .collect();
    let mut points: Vec<P3> = Vec::new();
    let mut index: std::collections::HashMap<[usize; 3], usize> = std::collections::HashMap::new();
    let mut point = |g: [usize; 3]| {
        *index.entry(g).or_insert_with(|| {
            points.push(std::array::from_fn(|d| lines[d][g[d]]));
            points.len() - 1
        })
    };
    let mut triangles = Vec::new();
    // Face `axis` at grid coordinate `level` (first or last); (u, v) the other two axes in cyclic
    // order, so (u × v) points along +axis: into the box on the face at the first level.
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let (nu, nv) = (lines[u].len() - 1, lines[v].len() - 1);
        for level in [0, lines[axis].len() - 1] {
            for i in 0..nu {
                for j in 0..nv {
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

    fn check_closed_and_inwards(points: &[P3], triangles: &[[usize; 3]], centre: P3) {
        let mut edges = std::collections::HashSet::new();
        for t in triangles {
            let [a, b, c] = t.map(|v| points[v]);
            assert!(vec3::orient(a, b, c, centre) > 0.0, "normal into the box");
            for k in 0..3 {
                assert!(edges.insert((t[k], t[(k + 1) % 3])));
            }
        }
        assert!(edges.iter().all(|&(a, b)| edges.contains(&(b, a))), "closed");
    }

    #[test]
    fn box_is_closed_and_faces_inwards() {
        let (points, triangles) = box_around([0.0; 3], [1.0, 2.0, 0.5], 3.0, 0.1).unwrap();
        check_closed_and_inwards(&points, &triangles, [0.5, 1.0, 0.25]);
        assert!(triangles.len() >= 12 * 16, "at least 4 × 4 rectangles per face: {}", triangles.len());
        assert!(box_around([0.0; 3], [0.0; 3], 3.0, 0.1).is_none() && box_around([0.0; 3], [1.0; 3], 1.0, 0.1).is_none());
    }

    #[test]
    fn the_box_costs_about_the_same_at_every_size() {
        // 4,800 triangles at K = 20 and 3 million at K = 500 with ⌈K⌉ × ⌈K⌉ squares per face
        let mut counts = Vec::new();
        for k in [20.0, 100.0, 500.0, 5000.0] {
            let (points, triangles) = box_around([0.0; 3], [1.0; 3], k, 0.05).unwrap();
            check_closed_and_inwards(&points, &triangles, [0.5; 3]);
            // the total area is the cube's
            let area: f64 = triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|v| points[v]);
                    0.5 * vec3::norm(vec3::cross(vec3::sub(b, a), vec3::sub(c, a)))
                })
                .sum();
            assert!((area - 6.0 * k * k).abs() <= 1e-9 * area, "area {area}");
            counts.push(triangles.len());
        }
        assert!(counts.iter().all(|&n| (500..=2000).contains(&n)), "{counts:?}");
    }
}
