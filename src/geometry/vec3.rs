//! Small 3D vector helpers (points are `[x, y, z]`), used by the quality measures.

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

/// `a / |a|`, or `None` for a zero vector.
pub fn normalized(a: P3) -> Option<P3> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

/// The mean of some points.
pub fn centroid(points: &[P3]) -> P3 {
    let sum = points.iter().fold([0.0; 3], |s, &p| add(s, p));
    scale(sum, 1.0 / points.len().max(1) as f64)
}

/// Angle between two vectors in degrees, in [0, 180] (0 when either is zero).
pub fn angle_between_deg(a: P3, b: P3) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b)).to_degrees()
}
