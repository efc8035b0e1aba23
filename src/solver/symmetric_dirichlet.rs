//! The symmetric Dirichlet energy and its SLIM proxy.
//!
//! D_SDE(J) = ‖J‖²_F + ‖J⁻¹‖²_F = Σᵢ (σᵢ² + σᵢ⁻²) (Smith & Schaefer 2015; paper §4.2.3, eq. 9),
//! 2·D at a rotation, +∞ as a simplex degenerates. The SLIM proxy (Rabinovich et al. 2017; paper
//! eq. 10–13) replaces it around the current J by ‖W (J − R)‖²_F with R = UVᵀ the closest
//! rotation and W = U diag(wᵢ) Uᵀ, wᵢ² = (σᵢ − σᵢ⁻³)/(σᵢ − 1) = 1 + σᵢ⁻¹ + σᵢ⁻² + σᵢ⁻³ — the
//! expanded form has no special case at σ = 1, where w = 2.

use super::simplex::{Dim, Mat, SimplexDim, Vector};

/// D_SDE(J); +∞ when det J ≤ 0 (outside the feasible set) or not finite.
#[inline]
pub fn energy<const D: usize>(j: &Mat<D>) -> f64
where
    Dim<D>: SimplexDim<D>,
{
    let det = <Dim<D>>::determinant(j);
    if !(det > 0.0) {
        return f64::INFINITY;
    }
    // ‖J⁻¹‖_F = ‖cof J‖_F / det J.
    let value = j.norm_squared() + <Dim<D>>::cofactor(j).norm_squared() / (det * det);
    if value.is_finite() {
        value
    } else {
        f64::INFINITY
    }
}

/// ∂D_SDE/∂J = 2J − 2 J⁻ᵀ J⁻¹ J⁻ᵀ, for det J > 0.
#[inline]
pub fn gradient<const D: usize>(j: &Mat<D>) -> Mat<D>
where
    Dim<D>: SimplexDim<D>,
{
    let det = <Dim<D>>::determinant(j);
    let inverse_transpose = <Dim<D>>::cofactor(j) / det;
    2.0 * j - 2.0 * inverse_transpose * inverse_transpose.transpose() * inverse_transpose
}

/// SLIM proxy weight squared for one singular value: w² = 1 + σ⁻¹ + σ⁻² + σ⁻³ (4 at σ = 1).
#[inline]
pub fn proxy_weight_squared(sigma: f64) -> f64 {
    let inv = 1.0 / sigma;
    1.0 + inv * (1.0 + inv * (1.0 + inv))
}

/// The local-step result for one simplex.
#[derive(Debug, Clone, Copy)]
pub struct SlimProxy<const D: usize> {
    /// Closest rotation R = UVᵀ.
    pub rotation: Mat<D>,
    /// M = WᵀW = W² = U diag(wᵢ²) Uᵀ (symmetric positive definite).
    pub weight_squared: Mat<D>,
    /// Singular values of J (in the order of the eigen-decomposition, not sorted).
    pub singular_values: Vector<D>,
}

/// R and W² of the SLIM proxy at J (det J > 0). Computed through the polar decomposition
/// J = R·P: R is the polar rotation, P = RᵀJ = V Σ Vᵀ is symmetric positive definite, so U = R·V.
/// This never squares the condition number of J (the thin initial cells have σ ratios of 10⁴).
/// `None` when det J ≤ 0 or the decomposition breaks down.
pub fn slim_proxy<const D: usize>(j: &Mat<D>) -> Option<SlimProxy<D>>
where
    Dim<D>: SimplexDim<D>,
{
    let rotation = <Dim<D>>::closest_rotation(j)?;
    let stretch = rotation.transpose() * j;
    let (singular_values, v) = <Dim<D>>::symmetric_eigen(&stretch);
    if singular_values.iter().any(|&s| !(s > 0.0) || !s.is_finite()) {
        return None;
    }
    let u = rotation * v;
    let weights = Vector::<D>::from_fn(|i, _| proxy_weight_squared(singular_values[i]));
    let weight_squared = u * Mat::<D>::from_diagonal(&weights) * u.transpose();
    Some(SlimProxy {
        rotation,
        weight_squared: 0.5 * (weight_squared + weight_squared.transpose()),
        singular_values,
    })
}
