//! The minimum dihedral angle of a tetrahedron: the smallest interior angle between two faces at
//! their common edge. Small angles (slivers, needles) spoil interpolation and the conditioning of
//! a solver's matrices; large ones (near 180°) its gradients (J. R. Shewchuk, "What is a good
//! linear finite element?", 2002, §1). A regular tet has arccos(1/3) ≈ 70.53° everywhere.
//!
//! At the edge (a, b) with the other vertices c and d, the angle is the one between c − a and
//! d − a projected on the plane orthogonal to b − a. Unsigned: a flat or inverted tet shows angles
//! near 0° or 180°, and `inverted` says which it is.

use crate::geometry::vec3::{angle_between_deg, dot, unit, scale, sub, P3};
use crate::formats::{CellType, Mesh};

/// Each edge of a tet with the two vertices off it.
const EDGES_AND_OPPOSITE: [([usize; 2], [usize; 2]); 6] =
    [([0, 1], [2, 3]), ([0, 2], [1, 3]), ([0, 3], [1, 2]), ([1, 2], [0, 3]), ([1, 3], [0, 2]), ([2, 3], [0, 1])];

/// The six dihedral angles (degrees, [0, 180]) of the tet, in the order of its edges 01 02 03 12
/// 13 23; 0 at an edge of zero length.
pub fn dihedral_angles_deg(corners: [P3; 4]) -> [f64; 6] {
    EDGES_AND_OPPOSITE.map(|([a, b], [c, d])| {
        let Some(axis) = unit(sub(corners[b], corners[a])) else { return 0.0 };
        let across = |v: usize| {
            let r = sub(corners[v], corners[a]);
            sub(r, scale(axis, dot(r, axis)))
        };
        angle_between_deg(across(c), across(d))
    })
}

/// The smallest dihedral angle of the tet in degrees.
pub fn min_dihedral_angle_deg(corners: [P3; 4]) -> f64 {
    dihedral_angles_deg(corners).into_iter().fold(f64::INFINITY, f64::min)
}

/// The smallest dihedral angle of cell `i` if it is a tetra of a 3D mesh, else `None`.
pub fn cell_min_dihedral_angle_deg(mesh: &Mesh, i: usize) -> Option<f64> {
    if mesh.dimension != 3 || mesh.cell_types[i] != CellType::Tetra {
        return None;
    }
    let cell = mesh.cell(i);
    Some(min_dihedral_angle_deg(std::array::from_fn(|k| mesh.points[cell[k]])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec3::{cross, norm};

    /// The angle at edge (a, b) from the outward normals of its two faces: 180° − their angle.
    fn from_face_normals(t: [P3; 4], a: usize, b: usize, c: usize, d: usize) -> f64 {
        let outward = |p: usize, q: usize, r: usize, away: usize| {
            let n = cross(sub(t[q], t[p]), sub(t[r], t[p]));
            if dot(n, sub(t[away], t[p])) > 0.0 {
                scale(n, -1.0)
            } else {
                n
            }
        };
        let (n1, n2) = (outward(a, b, c, d), outward(a, b, d, c));
        180.0 - (dot(n1, n2) / (norm(n1) * norm(n2))).clamp(-1.0, 1.0).acos().to_degrees()
    }

    #[test]
    fn regular_and_corner_tets() {
        let s = 1.0 / 2f64.sqrt();
        let regular = [[1.0, 0.0, -s], [-1.0, 0.0, -s], [0.0, 1.0, s], [0.0, -1.0, s]];
        let expected = (1.0f64 / 3.0).acos().to_degrees();
        for angle in dihedral_angles_deg(regular) {
            assert!((angle - expected).abs() < 1e-12, "{angle}");
        }
        let corner = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let angles = dihedral_angles_deg(corner);
        // Right angles at the axis edges, arccos(1/√3) where the slanted face meets the others.
        for angle in &angles[..3] {
            assert!((angle - 90.0).abs() < 1e-12);
        }
        let slanted = (1.0 / 3f64.sqrt()).acos().to_degrees();
        assert!((min_dihedral_angle_deg(corner) - slanted).abs() < 1e-12);
    }

    #[test]
    fn agrees_with_face_normals_on_random_tets() {
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let t: [P3; 4] = std::array::from_fn(|_| [next(), next(), next()]);
            let angles = dihedral_angles_deg(t);
            for (k, ([a, b], [c, d])) in EDGES_AND_OPPOSITE.into_iter().enumerate() {
                let reference = from_face_normals(t, a, b, c, d);
                assert!((angles[k] - reference).abs() < 1e-6, "{} vs {reference}", angles[k]);
            }
            // Independent of the vertex order (and so of the orientation).
            let swapped = min_dihedral_angle_deg([t[1], t[0], t[3], t[2]]);
            assert!((swapped - min_dihedral_angle_deg(t)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_sliver_has_a_tiny_angle_and_only_tets_are_measured() {
        let sliver = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 1e-3], [0.0, 1.0, 1e-3]];
        assert!(min_dihedral_angle_deg(sliver) < 0.2);
        let mut mesh = Mesh::new(3);
        mesh.points = sliver.to_vec();
        mesh.push_cell(CellType::Tetra, &[0, 1, 2, 3]);
        mesh.push_cell(CellType::Triangle, &[0, 1, 2]);
        assert_eq!(cell_min_dihedral_angle_deg(&mesh, 0), Some(min_dihedral_angle_deg(sliver)));
        assert_eq!(cell_min_dihedral_angle_deg(&mesh, 1), None);
    }
}
