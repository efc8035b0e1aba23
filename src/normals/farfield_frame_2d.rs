//! The frame made when the input has no far field (DESIGN.md, "Frame of the air mesh"): a square
//! of side K × the walls' largest extent, centred on the walls' bounding box, counter-clockwise
//! (fluid on the left, SPEC.md §2), marker 2. Each side is split into ⌈K⌉ segments (about one
//! wall extent each) so that the air mesh and the fill see a reasonably spaced outer boundary.

use crate::geometry::vec2::P2;

/// The frame's corners and side points, counter-clockwise, for walls spanning `[min, max]`.
/// `None` when the walls have no extent or K ≤ 1 (the frame would not enclose them).
pub fn frame_around(min: P2, max: P2, k: f64) -> Option<Vec<P2>> {
    let extent = (max[0] - min[0]).max(max[1] - min[1]);
    if !(extent > 0.0) || !(k > 1.0) || !k.is_finite() {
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
    let per_side = (k.ceil() as usize).clamp(1, 1000);
    let mut points = Vec::with_capacity(4 * per_side);
    for side in 0..4 {
        let (a, b) = (corners[side], corners[(side + 1) % 4]);
        for m in 0..per_side {
            let t = m as f64 / per_side as f64;
            points.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    Some(points)
}
