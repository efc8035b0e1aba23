//! Validity of a trilinear hexahedron from the Bézier coefficients of its Jacobian determinant
//! (A. Johnen, J.-F. Remacle, C. Geuzaine, "Geometrical validity of curvilinear finite elements",
//! J. Comput. Phys. 233 (2013) 359–372: the Jacobian determinant of a Lagrange element expanded in
//! Bernstein polynomials; for the trilinear hexahedron it is triquadratic, 27 coefficients).
//!
//! The hexahedron maps the unit cube by x(u, v, w) = Σ x_ijk B¹_i(u) B¹_j(v) B¹_k(w), with
//! B¹_0(t) = 1 − t, B¹_1(t) = t and the corner (i, j, k) of VTK's order: 0 (0,0,0), 1 (1,0,0),
//! 2 (1,1,0), 3 (0,1,0), 4–7 the same at w = 1. Each partial derivative is bilinear in the other two
//! parameters, e.g. ∂x/∂u = Σ_jk U_jk B¹_j(v) B¹_k(w) with U_jk = x_1jk − x_0jk (likewise V_ik,
//! W_ij), so J = det(∂x/∂u, ∂x/∂v, ∂x/∂w) has degree 2 in each parameter. With the product rule
//! B¹_p B¹_q = ω(p+q) B²_{p+q}, ω(1) = ½ and ω(0) = ω(2) = 1, its coefficient on
//! B²_a(u) B²_b(v) B²_c(w) is
//!
//!   N_abc = Σ ω(a) ω(b) ω(c) det(U_jk, V_ik', W_i'j')  over i + i' = a, j + j' = b, k + k' = c.
//!
//! Bernstein polynomials are non-negative and sum to 1, so J ≥ min N_abc everywhere: all 27 > 0 is
//! sufficient for a positive Jacobian. The 8 corner coefficients (a, b, c ∈ {0, 2}) are J at the
//! corners, 6 × the corner tets' volumes, so a non-positive corner one is a certain inversion; the 8
//! corner tets alone are not enough (the unit tests build a hexahedron whose corner tets are all
//! positive but whose Jacobian is negative on an edge). Johnen et al. subdivide the cube where only
//! an inner coefficient is negative; blmesh does not, so such a cell counts as inverted.
//!
//! Signs are certified: the differences are scaled by a power of two (exact, so the test is
//! scale-free) and a coefficient counts as positive only above a forward bound of its rounding
//! error (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., Lemma 3.1:
//! γ_n = nu/(1 − nu)).

use crate::geometry::vec3::{sub, P3};

/// Index of corner (i, j, k) in VTK's hexahedron order.
const fn corner(i: usize, j: usize, k: usize) -> usize {
    const ORDER: [[usize; 2]; 2] = [[0, 3], [1, 2]]; // ORDER[i][j] on the bottom
    ORDER[i][j] + 4 * k
}

/// ω(p + q) of the product B¹_p B¹_q = ω B²_{p+q}.
fn product_weight(degree_sum: usize) -> f64 {
    if degree_sum == 1 {
        0.5
    } else {
        1.0
    }
}

/// The edge vectors U_jk, V_ik, W_ij of the module comment, in that order.
fn edge_vectors(corners: &[P3; 8]) -> [[[P3; 2]; 2]; 3] {
    let mut d = [[[[0.0; 3]; 2]; 2]; 3];
    for p in 0..2 {
        for q in 0..2 {
            d[0][p][q] = sub(corners[corner(1, p, q)], corners[corner(0, p, q)]);
            d[1][p][q] = sub(corners[corner(p, 1, q)], corners[corner(p, 0, q)]);
            d[2][p][q] = sub(corners[corner(p, q, 1)], corners[corner(p, q, 0)]);
        }
    }
    d
}

/// The 27 coefficients (index 9a + 3b + c) from the edge vectors, each with the sum of the
/// magnitudes of the products it adds (for the rounding-error bound).
fn coefficients_and_magnitudes(d: &[[[P3; 2]; 2]; 3]) -> [(f64, f64); 27] {
    let mut out = [(0.0, 0.0); 27];
    for a in 0..3usize {
        for b in 0..3usize {
            for c in 0..3usize {
                let (mut value, mut magnitude) = (0.0, 0.0);
                for i in 0..2 {
                    for j in 0..2 {
                        for k in 0..2 {
                            let (i2, j2, k2) = (a.wrapping_sub(i), b.wrapping_sub(j), c.wrapping_sub(k));
                            if i2 > 1 || j2 > 1 || k2 > 1 {
                                continue;
                            }
                            let weight = product_weight(a) * product_weight(b) * product_weight(c);
                            let (x, y, z) = (d[0][j][k], d[1][i][k2], d[2][i2][j2]);
                            let minors =
                                [y[1] * z[2] - y[2] * z[1], y[0] * z[2] - y[2] * z[0], y[0] * z[1] - y[1] * z[0]];
                            value += weight * (x[0] * minors[0] - x[1] * minors[1] + x[2] * minors[2]);
                            magnitude += weight
                                * (x[0].abs() * ((y[1] * z[2]).abs() + (y[2] * z[1]).abs())
                                    + x[1].abs() * ((y[0] * z[2]).abs() + (y[2] * z[0]).abs())
                                    + x[2].abs() * ((y[0] * z[1]).abs() + (y[1] * z[0]).abs()));
                        }
                    }
                }
                out[9 * a + 3 * b + c] = (value, magnitude);
            }
        }
    }
    out
}

/// The 27 Bézier coefficients of the hexahedron's Jacobian determinant on the unit cube, index
/// 9a + 3b + c for the basis function B²_a(u) B²_b(v) B²_c(w) (in floating point, unscaled).
pub fn jacobian_bezier_coefficients(corners: &[P3; 8]) -> [f64; 27] {
    coefficients_and_magnitudes(&edge_vectors(corners)).map(|(value, _)| value)
}

/// True unless every Bézier coefficient of the Jacobian determinant is provably positive: the
/// hexahedron may fold, is degenerate, or is too close to either for floating point to tell.
pub fn hexahedron_is_inverted(corners: &[P3; 8]) -> bool {
    let mut d = edge_vectors(corners);
    let largest = d.iter().flatten().flatten().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(largest > 0.0 && largest.is_finite()) {
        return true;
    }
    // A power of two brings the largest component to about [1/2, 1]: exact, and no overflow below.
    let scale = 2f64.powi(-(largest.log2().floor() as i32) - 1);
    if !(scale.is_finite() && scale > 0.0) {
        return true;
    }
    for x in d.iter_mut().flatten().flatten().flatten() {
        *x *= scale;
    }
    // Each difference carries one rounding, each product two, each coefficient sums at most
    // 8 determinants of 6 products: 5 + 47 roundings, bounded generously by 64.
    let relative = 64.0 * f64::EPSILON / 2.0;
    coefficients_and_magnitudes(&d)
        .iter()
        .any(|&(value, magnitude)| !(value > relative * magnitude + f64::MIN_POSITIVE))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::vec3::{cross, dot};
    use crate::quality::inverted::tet_is_inverted;

    const UNIT_CUBE: [P3; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ];

    /// The tet at each corner: the corner and its three neighbours, positive on the unit cube.
    use crate::layered::cell_topology::HEXAHEDRON_CORNER_TETS as CORNER_TETS;

    fn det(a: P3, b: P3, c: P3) -> f64 {
        dot(a, cross(b, c))
    }

    /// J(u, v, w) straight from the trilinear map's derivatives.
    fn jacobian_at(x: &[P3; 8], u: f64, v: f64, w: f64) -> f64 {
        let (mut xu, mut xv, mut xw) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let hat = |i: usize, t: f64| if i == 1 { t } else { 1.0 - t };
        let slope = |i: usize| if i == 1 { 1.0 } else { -1.0 };
        for (n, p) in UNIT_CUBE.iter().enumerate() {
            let (i, j, k) = (p[0] as usize, p[1] as usize, p[2] as usize);
            for c in 0..3 {
                xu[c] += x[n][c] * slope(i) * hat(j, v) * hat(k, w);
                xv[c] += x[n][c] * hat(i, u) * slope(j) * hat(k, w);
                xw[c] += x[n][c] * hat(i, u) * hat(j, v) * slope(k);
            }
        }
        det(xu, xv, xw)
    }

    fn bernstein2(a: usize, t: f64) -> f64 {
        [(1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t][a]
    }

    fn perturbed_cube(seed: u64, amount: f64) -> [P3; 8] {
        let mut state = seed;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        UNIT_CUBE.map(|p| [p[0] + amount * next(), p[1] + amount * next(), p[2] + amount * next()])
    }

    #[test]
    fn corner_order_matches_vtk() {
        for (n, p) in UNIT_CUBE.iter().enumerate() {
            assert_eq!(corner(p[0] as usize, p[1] as usize, p[2] as usize), n);
        }
    }

    #[test]
    fn an_affine_hexahedron_has_its_constant_jacobian_everywhere() {
        let a = [[1.0, 0.3, -0.2], [0.1, 2.0, 0.4], [0.5, -0.1, 0.7]];
        let map = |p: P3| [0, 1, 2].map(|r| a[r][0] * p[0] + a[r][1] * p[1] + a[r][2] * p[2] + 5.0);
        let hex = UNIT_CUBE.map(map);
        let expected = det([a[0][0], a[1][0], a[2][0]], [a[0][1], a[1][1], a[2][1]], [a[0][2], a[1][2], a[2][2]]);
        for n in jacobian_bezier_coefficients(&hex) {
            assert!((n - expected).abs() < 1e-12, "{n} vs {expected}");
        }
        assert!(!hexahedron_is_inverted(&hex));
        assert!(jacobian_bezier_coefficients(&UNIT_CUBE).iter().all(|&n| n == 1.0));
    }

    #[test]
    fn the_bernstein_expansion_is_the_jacobian() {
        for seed in 1..20 {
            let hex = perturbed_cube(seed * 7919, 0.6);
            let n = jacobian_bezier_coefficients(&hex);
            for s in 0..30 {
                let (u, v, w) =
                    ((s % 5) as f64 / 4.0, (s % 3) as f64 / 2.0 + 0.1 * (s % 2) as f64, (s * 7 % 11) as f64 / 10.0);
                let mut sum = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        for c in 0..3 {
                            sum += n[9 * a + 3 * b + c] * bernstein2(a, u) * bernstein2(b, v) * bernstein2(c, w);
                        }
                    }
                }
                let direct = jacobian_at(&hex, u, v, w);
                assert!((sum - direct).abs() < 1e-12, "seed {seed}: {sum} vs {direct}");
            }
            // The corner coefficients are the corner Jacobians, 6 × the corner tets' volumes.
            for (t, &[c0, c1, c2, c3]) in CORNER_TETS.iter().enumerate() {
                let p = UNIT_CUBE[t];
                let (a, b, c) = (2 * p[0] as usize, 2 * p[1] as usize, 2 * p[2] as usize);
                let volume6 = det(sub(hex[c1], hex[c0]), sub(hex[c2], hex[c0]), sub(hex[c3], hex[c0]));
                assert!((n[9 * a + 3 * b + c] - volume6).abs() < 1e-12, "corner {t}");
            }
        }
    }

    #[test]
    fn positive_corner_tets_do_not_make_a_valid_hexahedron() {
        // Along the edge 0–1 the frame of the other two edge directions turns almost half way
        // round: J is 1 at vertex 0, 0.96 at vertex 1 and −0.01 half way between.
        let hex: [P3; 8] = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, -1.0, 0.2],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.2, -1.0],
            [1.0, -0.8, -0.8],
            [0.0, 1.0, 1.0],
        ];
        for t in CORNER_TETS {
            assert!(!tet_is_inverted(hex[t[0]], hex[t[1]], hex[t[2]], hex[t[3]]), "corner tet {t:?}");
        }
        assert!(jacobian_at(&hex, 0.5, 0.0, 0.0) < -0.009);
        assert!(hexahedron_is_inverted(&hex));
    }

    #[test]
    fn mirrored_flat_and_scaled_hexahedra() {
        let mut mirrored = UNIT_CUBE;
        mirrored.swap(1, 3);
        mirrored.swap(5, 7);
        assert!(hexahedron_is_inverted(&mirrored));
        let mut flat = UNIT_CUBE;
        for p in &mut flat[4..] {
            p[2] = 0.0;
        }
        assert!(hexahedron_is_inverted(&flat));
        assert!(hexahedron_is_inverted(&[[1.0; 3]; 8]));
        let mut not_finite = UNIT_CUBE;
        not_finite[6][0] = f64::NAN;
        assert!(hexahedron_is_inverted(&not_finite));
        // The verdict does not depend on the unit of length.
        for seed in 1..40 {
            let hex = perturbed_cube(seed * 104729, 0.9);
            let verdict = hexahedron_is_inverted(&hex);
            for factor in [1e-200, 1e-9, 3.0, 1e250] {
                let scaled = hex.map(|p| p.map(|x| x * factor));
                assert_eq!(hexahedron_is_inverted(&scaled), verdict, "seed {seed}, × {factor}");
            }
        }
    }

    #[test]
    fn a_sheared_thin_layer_cell_is_valid() {
        // A ridge strip's hexahedron: long along the ridge, thin, its top wider than its bottom.
        let hex: [P3; 8] = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1e-3, 0.0],
            [0.0, 1e-3, 0.0],
            [0.0, 0.0, 1e-4],
            [1.0, -1e-4, 1e-4],
            [1.0, 1.2e-3, 1.1e-4],
            [0.0, 1.1e-3, 1e-4],
        ];
        assert!(!hexahedron_is_inverted(&hex));
    }
}
