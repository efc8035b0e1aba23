//! Whether two closed segments of a plane share a point, exactly (Shewchuk's `orient2d`, the
//! `robust` crate). The one such test of the code base: the readers' wall checks, the 3D triangle
//! tests' coplanar case and bl-initial's 2D layer check all call it.

use robust::{orient2d, Coord};

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether the closed segments ab and cd meet. The orientations are compared by sign, not by their
/// product, which underflows to 0 for tiny coordinates.
pub fn closed_segments_meet(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let (o1, o2) = (sign(orient2d(a, b, c)), sign(orient2d(a, b, d)));
    let (o3, o4) = (sign(orient2d(c, d, a)), sign(orient2d(c, d, b)));
    if o1 * o2 < 0 && o3 * o4 < 0 {
        return true;
    }
    let within = |a: Coord<f64>, b: Coord<f64>, p: Coord<f64>| {
        a.x.min(b.x) <= p.x && p.x <= a.x.max(b.x) && a.y.min(b.y) <= p.y && p.y <= a.y.max(b.y)
    };
    (o1 == 0 && within(a, b, c)) || (o2 == 0 && within(a, b, d)) || (o3 == 0 && within(c, d, a)) || (o4 == 0 && within(c, d, b))
}
