//! Small 2D vector helpers shared by the front stages (points are `[x, y]`).

pub type P2 = [f64; 2];

pub fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}
pub fn add(a: P2, b: P2) -> P2 {
    [a[0] + b[0], a[1] + b[1]]
}
pub fn scale(a: P2, s: f64) -> P2 {
    [a[0] * s, a[1] * s]
}
/// `a + s·d`.
pub fn add_scaled(a: P2, d: P2, s: f64) -> P2 {
    [a[0] + s * d[0], a[1] + s * d[1]]
}
pub fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// z of the 3D cross product: positive when b is counter-clockwise from a.
pub fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
pub fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}
pub fn distance(a: P2, b: P2) -> f64 {
    norm(sub(a, b))
}
/// The left normal (−t_y, t_x) of a direction: the fluid side of a wall line (SPEC.md §2).
pub fn left_normal(t: P2) -> P2 {
    [-t[1], t[0]]
}
/// Unit vector, or `None` for a zero or non-finite vector.
pub fn unit(a: P2) -> Option<P2> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| [a[0] / n, a[1] / n])
}
/// `a` rotated counter-clockwise by `angle` radians.
pub fn rotate(a: P2, angle: f64) -> P2 {
    let (s, c) = angle.sin_cos();
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}
/// Signed angle from direction `a` to direction `b`, counter-clockwise positive, in (−π, π].
pub fn signed_angle(a: P2, b: P2) -> f64 {
    cross(a, b).atan2(dot(a, b))
}
/// Exact orientation of (a, b, c): positive when counter-clockwise (Shewchuk's predicate).
pub fn orient(a: P2, b: P2, c: P2) -> f64 {
    robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    )
}
/// Twice the signed area of a closed polygon (shoelace), positive when counter-clockwise.
pub fn signed_area2(points: &[P2]) -> f64 {
    let n = points.len();
    (0..n).map(|i| cross(points[i], points[(i + 1) % n])).sum()
}
