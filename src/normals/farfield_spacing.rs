//! The spacing of a generated far field (the 2D frame, the 3D box): at a point x of it, the size
//! the fill's gradation reaches there, h(x) = h₀ + (g − 1)·d(x), with h₀ the walls' longest
//! segment (2D) or triangle edge (3D), d(x) the distance from x to the walls' bounding box and g
//! the fill's default gradation ([`DEFAULT_GRADATION`]); capped at a quarter of the far field's
//! side so that each side has at least four pieces. This is `mesher::size_field_2d`'s rule with
//! the walls' box as the source: the fill then neither refines along the far field (edges finer
//! than its size field stay, since it never merges them) nor splits it much (coarser ones it
//! splits), and the far field costs O(log K) elements per side whatever its size K instead of
//! O(K) (docs/DECISIONS.md, "A generated far field follows the fill's size field").

use crate::fill::fill_2d::DEFAULT_GRADATION;
use crate::geometry::spatial_index::Bounds;
use crate::mesher::size_field_2d::split_by_size;

/// Fewest pieces per side of the far field.
pub const MIN_PIECES_PER_SIDE: f64 = 4.0;

/// The far-field spacing around walls spanning `walls` (D = 2 or 3).
#[derive(Clone, Debug)]
pub struct FarFieldSpacing<const D: usize> {
    walls: Bounds<D>,
    first: f64,
    slope: f64,
    cap: f64,
}

impl<const D: usize> FarFieldSpacing<D> {
    /// `longest_wall_edge` = h₀, `side` = the far field's side length.
    pub fn new(walls: Bounds<D>, longest_wall_edge: f64, side: f64) -> FarFieldSpacing<D> {
        let cap = side / MIN_PIECES_PER_SIDE;
        FarFieldSpacing { walls, first: longest_wall_edge.min(cap), slope: DEFAULT_GRADATION - 1.0, cap }
    }

    /// h(x).
    pub fn at(&self, x: [f64; D]) -> f64 {
        (self.first + self.slope * self.walls.distance_squared(x).sqrt()).min(self.cap)
    }

    /// The points splitting segment a–b into pieces following h, a and b excluded, from a to b.
    pub fn split(&self, a: [f64; D], b: [f64; D]) -> Vec<[f64; D]> {
        let along = |t: f64| -> [f64; D] { std::array::from_fn(|k| a[k] + t * (b[k] - a[k])) };
        let length = (0..D).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>().sqrt();
        split_by_size(length, |t| self.at(along(t))).into_iter().map(along).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_grow_with_the_distance_and_their_count_with_its_log() {
        // a unit box of walls with edges of 0.01 inside frames of growing size: the number of
        // pieces on a side stays about the same (∫ ds / (0.2·d) over a side ≈ 10 asinh 1 ≈ 8.8)
        let walls = Bounds { lo: [0.0, 0.0], hi: [1.0, 1.0] };
        let mut counts = Vec::new();
        for k in [20.0, 100.0, 500.0, 5000.0] {
            let half = 0.5 * k;
            let spacing = FarFieldSpacing::new(walls, 0.01, k);
            let (a, b) = ([0.5 - half, 0.5 - half], [0.5 + half, 0.5 - half]);
            let split = spacing.split(a, b);
            let mut previous = a;
            for p in split.iter().chain([&b]) {
                let length = ((p[0] - previous[0]).powi(2) + (p[1] - previous[1]).powi(2)).sqrt();
                let middle = [0.5 * (p[0] + previous[0]), 0.5 * (p[1] + previous[1])];
                let h = spacing.at(middle);
                assert!(length > 0.6 * h && length < 1.6 * h, "piece {length} where h = {h}");
                previous = *p;
            }
            counts.push(split.len() + 1);
        }
        assert!(counts.iter().all(|&n| (7..=12).contains(&n)), "{counts:?}");
    }

    #[test]
    fn a_small_frame_has_at_least_four_pieces_per_side() {
        let walls = Bounds { lo: [0.0, 0.0, 0.0], hi: [1.0, 1.0, 1.0] };
        let spacing = FarFieldSpacing::new(walls, 10.0, 1.5);
        assert_eq!(spacing.split([-0.25, -0.25, -0.25], [1.25, -0.25, -0.25]).len() + 1, 4);
    }
}
