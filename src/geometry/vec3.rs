//! Small 3D vector helpers (points and directions are `[x, y, z]`), shared by the surface stages
//! and the quality measures.

pub type P3 = [f64; 3];

pub fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: P3, b: P3) -> P3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: P3, s: f64) -> P3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// `a + s·d`.
pub fn add_scaled(a: P3, d: P3, s: f64) -> P3 {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}
pub fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: P3, b: P3) -> P3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub fn norm(a: P3) -> f64 {
    dot(a, a).sqrt()
}
pub fn distance(a: P3, b: P3) -> f64 {
    norm(sub(a, b))
}
/// The mean of some points.
pub fn centroid(points: &[P3]) -> P3 {
    let sum = points.iter().fold([0.0; 3], |s, &p| add(s, p));
    scale(sum, 1.0 / points.len().max(1) as f64)
}
/// Unit vector, or `None` for a zero or non-finite vector.
pub fn unit(a: P3) -> Option<P3> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| scale(a, 1.0 / n))
}
/// Angle between two non-zero vectors in radians, in [0, π] (accurate near 0 and π).
pub fn angle(a: P3, b: P3) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b))
}
/// [`angle`] in degrees, in [0, 180] (0 when either vector is zero).
pub fn angle_between_deg(a: P3, b: P3) -> f64 {
    angle(a, b).to_degrees()
}
/// Spherical interpolation between unit vectors `a` and `b` (not antipodal) at fraction `t`.
pub fn slerp(a: P3, b: P3, t: f64) -> P3 {
    let theta = angle(a, b);
    if theta < 1e-9 {
        return unit(add_scaled(a, sub(b, a), t)).unwrap_or(a);
    }
    let s = theta.sin();
    let (wa, wb) = (((1.0 - t) * theta).sin() / s, (t * theta).sin() / s);
    unit(add(scale(a, wa), scale(b, wb))).unwrap_or(a)
}
/// The right-hand normal (b − a) × (c − a) of a triangle: twice its area times its unit normal.
pub fn triangle_normal(a: P3, b: P3, c: P3) -> P3 {
    cross(sub(b, a), sub(c, a))
}
/// Exact sign of det(b − a, c − a, d − a): positive when d lies on the side of the right-hand
/// normal of (a, b, c) (Shewchuk's predicate; `robust::orient3d` has the opposite sign).
pub fn orient(a: P3, b: P3, c: P3, d: P3) -> f64 {
    let c3 = |p: P3| robust::Coord3D { x: p[0], y: p[1], z: p[2] };
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Ray parameter t > 0 where origin + t·direction meets the triangle (a, b, c), if it does
/// (Möller & Trumbore, "Fast, minimum storage ray/triangle intersection", 1997). Barycentric
/// coordinates down to −1e-12 count, so that a ray through a shared edge or vertex hits; a ray in
/// the triangle's plane does not.
pub fn ray_triangle_hit(origin: P3, direction: P3, [a, b, c]: [P3; 3]) -> Option<f64> {
    const SLACK: f64 = 1e-12;
    let (e1, e2) = (sub(b, a), sub(c, a));
    let p = cross(direction, e2);
    let determinant = dot(e1, p);
    if determinant == 0.0 || !determinant.is_finite() {
        return None;
    }
    let w = sub(origin, a);
    let u = dot(w, p) / determinant;
    let q = cross(w, e1);
    let v = dot(direction, q) / determinant;
    let t = dot(e2, q) / determinant;
    (t > 0.0 && u >= -SLACK && v >= -SLACK && u + v <= 1.0 + SLACK).then_some(t)
}
