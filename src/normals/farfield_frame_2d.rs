//! The frame made when the input has no far field (DESIGN.md, "Frame of the air mesh"): a square
//! of side K × the walls' largest extent, centred on the walls' bounding box, counter-clockwise
//! (fluid on the left, SPEC.md §2), marker 2. Each side is split to the far-field spacing
//! (`farfield_spacing`: the size the fill's gradation reaches at that distance from the walls),
//! so that its pieces grow with the distance and their number with log K only.

use crate::geometry::spatial_index::Bounds;
use crate::geometry::vec2::P2;
use crate::normals::farfield_spacing::FarFieldSpacing;

/// The frame's corners and side points, counter-clockwise, for walls spanning `[min, max]` whose
/// longest segment is `longest_segment`. `None` when the walls have no extent or K ≤ 1 (the
/// frame would not enclose them).
pub fn frame_around(min: P2, max: P2, k: f64, longest_segment: f64) -> Option<Vec<P2>> {
    let extent = (max[0] - min[0]).max(max[1] - min[1]);
    if !(extent > 0.0) || !(k > 1.0) || !k.is_finite() || !(k * extent).is_finite() || !(longest_segment > 0.0) {
        return None;
    }
    let half = 0.5 * k * extent;
    let centre = [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])];
    let corners = [
        [centre[0] - half, centre[1] - half],
        [centre[0] + half, centre[1] - half],
        [centre[0] + half, centre[1] + half],
        [centre[0] - half, centre[1] + half],
    ];
    let spacing = FarFieldSpacing::new(Bounds { lo: min, hi: max }, longest_segment, k * extent);
    let mut points = Vec::new();
    for side in 0..4 {
        let (a, b) = (corners[side], corners[(side + 1) % 4]);
        points.push(a);
        points.extend(spacing.split(a, b));
    }
    Some(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_is_a_counter_clockwise_square_graded_from_the_middle_of_its_sides() {
        let frame = frame_around([0.0, 0.0], [1.0, 0.5], 20.0, 0.01).unwrap();
        let area: f64 = (0..frame.len())
            .map(|i| {
                let (a, b) = (frame[i], frame[(i + 1) % frame.len()]);
                0.5 * (a[0] * b[1] - a[1] * b[0])
            })
            .sum();
        assert!((area - 400.0).abs() < 1e-9, "{area}");
        // pieces: shortest at the middle of a side (about 0.2 × 9.5), longest at the corners
        let lengths: Vec<f64> = (0..frame.len())
            .map(|i| {
                let (a, b) = (frame[i], frame[(i + 1) % frame.len()]);
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
            })
            .collect();
        let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
        let longest = lengths.iter().copied().fold(0.0, f64::max);
        assert!(shortest > 1.0 && longest < 5.0 && longest > 1.2 * shortest, "{shortest} {longest}");
        assert!(frame.len() < 60, "{} points", frame.len());
        assert!(frame_around([0.0; 2], [0.0; 2], 20.0, 0.01).is_none() && frame_around([0.0; 2], [1.0; 2], 1.0, 0.01).is_none());
    }
}
