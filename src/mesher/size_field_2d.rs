//! Graded element size in the plane: h(x) = min over sources s of (h_s + (g − 1)·|x − s|), the
//! smallest size a mesh can have at x when element sizes may grow by at most the factor g from one
//! element to the next (gradation g, e.g. 1.2), starting from the sizes h_s given at the boundary
//! vertices. Evaluated by branch and bound over the spatial index of the sources: no source in a
//! box can give less than the smallest size plus the slope times the distance to the box.

use crate::geometry::segment::plain_distance;
use crate::geometry::spatial_index::{BoxTree, Bounds};

pub struct SizeField {
    sources: Vec<([f64; 2], f64)>,
    slope: f64,
    index: BoxTree<2>,
    min_size: f64,
}

impl SizeField {
    /// `sources` = (position, size > 0); `gradation` ≥ 1.
    pub fn new(sources: Vec<([f64; 2], f64)>, gradation: f64) -> SizeField {
        let slope = (gradation - 1.0).max(0.0);
        let min_size = sources.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        let index = BoxTree::new(sources.iter().map(|&(p, _)| Bounds::point(p)).collect());
        SizeField { sources, slope, index, min_size }
    }

    /// The size at x.
    pub fn at(&self, x: [f64; 2]) -> f64 {
        let lower_bound = |b: &Bounds<2>| self.min_size + self.slope * b.distance_squared(x).sqrt();
        let size = |i: usize| {
            let (p, h) = self.sources[i];
            h + self.slope * plain_distance(x, p)
        };
        self.index.nearest(lower_bound, size).map_or(f64::INFINITY, |(_, h)| h)
    }
}

/// Interior split parameters t ∈ (0, 1) of a segment of `length` so that its pieces follow the
/// size `size_at(t)`: n pieces, n = round(∫ ds / h), at equal increments of that integral
/// (trapezoids over 64 samples).
pub fn split_by_size(length: f64, size_at: impl Fn(f64) -> f64) -> Vec<f64> {
    const SAMPLES: usize = 64;
    let mut cumulative = vec![0.0];
    let mut previous = 1.0 / size_at(0.0);
    for s in 1..=SAMPLES {
        let t = s as f64 / SAMPLES as f64;
        let here = 1.0 / size_at(t);
        let last = *cumulative.last().unwrap_or(&0.0);
        cumulative.push(last + 0.5 * (previous + here) * length / SAMPLES as f64);
        previous = here;
    }
    let total = *cumulative.last().unwrap_or(&0.0);
    let pieces = if total.is_finite() { total.round().max(1.0) as usize } else { 1 };
    (1..pieces)
        .map(|k| {
            let goal = total * k as f64 / pieces as f64;
            let s = cumulative.partition_point(|&c| c < goal).clamp(1, SAMPLES);
            let (c0, c1) = (cumulative[s - 1], cumulative[s]);
            ((s - 1) as f64 + (goal - c0) / (c1 - c0).max(f64::MIN_POSITIVE)) / SAMPLES as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let mut sources = Vec::new();
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            sources.push(([rand() * 3.0, rand()], 0.01 + 0.1 * rand()));
        }
        for gradation in [1.0, 1.05, 1.3, 3.0] {
            let field = SizeField::new(sources.clone(), gradation);
            for _ in 0..200 {
                let x = [rand() * 20.0 - 8.0, rand() * 9.0 - 4.0];
                let brute = sources
                    .iter()
                    .map(|(p, h)| h + (gradation - 1.0) * ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2)).sqrt())
                    .fold(f64::INFINITY, f64::min);
                assert!((field.at(x) - brute).abs() <= 1e-12 * brute, "{x:?}: {} vs {brute}", field.at(x));
            }
        }
    }
}
