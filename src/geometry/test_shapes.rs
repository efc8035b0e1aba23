//! Hand-made boundary loops for the unit tests of the stages.

/// Appends a closed square loop of `per_side` edges per side around `centre` to `points` and
/// `edges`: counter-clockwise (the fluid inside, a far field), or clockwise (a body).
pub fn square(points: &mut Vec<[f64; 2]>, edges: &mut Vec<[usize; 2]>, centre: [f64; 2], half: f64, per_side: usize, clockwise: bool) {
    let first = points.len();
    let corners = [[-half, -half], [half, -half], [half, half], [-half, half]];
    for c in 0..4 {
        let (a, b) = (corners[c], corners[(c + 1) % 4]);
        for k in 0..per_side {
            let t = k as f64 / per_side as f64;
            points.push([centre[0] + a[0] + t * (b[0] - a[0]), centre[1] + a[1] + t * (b[1] - a[1])]);
        }
    }
    let n = points.len() - first;
    for k in 0..n {
        let (a, b) = (first + k, first + (k + 1) % n);
        edges.push(if clockwise { [b, a] } else { [a, b] });
    }
}
