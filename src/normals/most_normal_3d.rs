//! The "most normal" marching direction of a wall vertex in 3D (the paper, §3.1: "in 3D, the
//! 'most normal' [29] is introduced"; Aubry & Löhner, "On the 'most normal' normal", Commun.
//! Numer. Meth. Engng 24, 2008): the unit n that maximises the margin min_f n·n_f over the unit
//! normals n_f of the faces around the vertex, i.e. the direction that sees every face as
//! squarely as possible.
//!
//! It is the convex quadratic programme min |x|² subject to n_f·x ≥ 1 for every f, with
//! n = x/|x| and margin = 1/|x| (DESIGN.md, "Most normal"). Its optimum x* is unique (strictly
//! convex objective) and, by the KKT conditions and Carathéodory's theorem, a non-negative
//! combination of at most 3 linearly independent active normals; on the affine set where those
//! constraints hold with equality x* is the point of least norm. So x* is one of the closed-form
//! candidates below, and it is the feasible candidate of least norm:
//!
//! - one active face i: x = n_i (feasible only when every normal equals n_i);
//! - two, i and j: x = (n_i + n_j)/(1 + n_i·n_j), the bisector;
//! - three, i, j and k: x = (n_j × n_k + n_k × n_i + n_i × n_j) / (n_i · (n_j × n_k)), the
//!   unique solution of n_i·x = n_j·x = n_k·x = 1.
//!
//! A feasible candidate of one or two faces is optimal at once (it solves a relaxation of the
//! whole problem), so the search only enumerates triples when no pair works: O(m⁴) for m distinct
//! face normals, a few hundred operations at a vertex of valence 6. Beyond 8 normals an
//! active-set loop over at most 4 of them at a time keeps it near O(m) (see
//! `least_norm_feasible_point`). The result is deterministic (fixed order, ties to the first).
//!
//! The programme is feasible exactly when the face normals lie in an open hemisphere (Gordan's
//! alternative: otherwise 0 is in their convex hull, as at a saddle or a needle tip folded onto
//! itself). Such a vertex has no single marching direction: [`most_normal`] reports it as
//! [`MostNormalError::NotInOpenHemisphere`] and [`vertex_most_normals`] refuses the surface with
//! the vertex's position. (A vertex whose faces are split by convex ridges gets one most normal
//! per side instead, see `surface_sides_3d`; only a side that is itself infeasible is refused.)

use crate::error::StageError;
use crate::geometry::vec3::{self, P3};

/// Normals closer than this (1 − cos of the angle, about 4.5e-8 rad) are one constraint: the
/// triangles of a flat patch differ by rounding only.
const SAME_DIRECTION: f64 = 1e-15;

/// A candidate violating a constraint by less than this (n_f·x ≥ 1 − tolerance) is feasible:
/// rounding in the closed forms is a few units of 1e-16.
const FEASIBILITY_TOLERANCE: f64 = 1e-12;

/// The most normal of a set of faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MostNormal {
    /// Unit direction.
    pub normal: P3,
    /// min_f normal·n_f over the faces, in (0, 1]: the cosine of the largest angle between the
    /// direction and a face normal (1 on a flat patch, 1/√2 on a right-angled ridge, 1/√3 at a
    /// cube's corner).
    pub margin: f64,
}

/// Why a set of faces has no most normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MostNormalError {
    /// No face was given.
    NoFaces,
    /// This face's normal is zero or not finite (a degenerate triangle).
    DegenerateFace(usize),
    /// The face normals do not lie in an open hemisphere (0 is in their convex hull): no
    /// direction sees every face from its front.
    NotInOpenHemisphere,
}

impl std::fmt::Display for MostNormalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MostNormalError::NoFaces => f.write_str("no face"),
            MostNormalError::DegenerateFace(i) => write!(f, "face {i} has no normal (zero area)"),
            MostNormalError::NotInOpenHemisphere => {
                f.write_str("the face normals do not lie in an open hemisphere: no direction sees every face")
            }
        }
    }
}

/// The most normal of faces with the given normals (any non-zero length; they are normalised).
pub fn most_normal(face_normals: &[P3]) -> Result<MostNormal, MostNormalError> {
    if face_normals.is_empty() {
        return Err(MostNormalError::NoFaces);
    }
    let mut distinct: Vec<P3> = Vec::with_capacity(face_normals.len());
    for (i, &n) in face_normals.iter().enumerate() {
        let n = vec3::unit(n).ok_or(MostNormalError::DegenerateFace(i))?;
        if !distinct.iter().any(|&d| vec3::dot(d, n) >= 1.0 - SAME_DIRECTION) {
            distinct.push(n);
        }
    }
    let x = least_norm_feasible_point(&distinct).ok_or(MostNormalError::NotInOpenHemisphere)?;
    let normal = vec3::unit(x).ok_or(MostNormalError::NotInOpenHemisphere)?;
    // The margin is measured on the direction returned, over every face given.
    let margin = face_normals
        .iter()
        .map(|&n| vec3::dot(normal, vec3::unit(n).unwrap_or(n)))
        .fold(f64::INFINITY, f64::min);
    if !(margin > 0.0) {
        return Err(MostNormalError::NotInOpenHemisphere);
    }
    Ok(MostNormal { normal, margin })
}

/// Up to this many distinct normals the candidates are enumerated at once.
const ENUMERATE_UP_TO: usize = 8;

/// The solution of min |x|² s.t. n·x ≥ 1 for every unit n (pairwise distinct); `None` when it
/// is infeasible. Few normals: [`optimum_over`] all of them. More (a cone's tip, the pole of a
/// latitude–longitude sphere): an active-set loop — solve over the working set (at most 3) plus
/// the most violated constraint, keep the constraints that made that optimum, repeat until none
/// is violated. Each round's optimum is strictly longer (it satisfies one constraint more than
/// the last one did), so no working set comes back and the loop ends, in a few rounds in
/// practice; if rounding keeps it going, everything is enumerated.
fn least_norm_feasible_point(normals: &[P3]) -> Option<P3> {
    let all: Vec<usize> = (0..normals.len()).collect();
    if normals.len() <= ENUMERATE_UP_TO {
        return optimum_over(normals, &all).map(|(x, _)| x);
    }
    let mut working = vec![0];
    let mut x = normals[0];
    for _ in 0..4 * normals.len() {
        let (worst, value) = normals
            .iter()
            .enumerate()
            .map(|(i, &n)| (i, vec3::dot(n, x)))
            .fold((0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best });
        if value >= 1.0 - FEASIBILITY_TOLERANCE {
            return Some(x);
        }
        working.push(worst);
        // Infeasible over these few means infeasible over all.
        (x, working) = optimum_over(normals, &working)?;
    }
    optimum_over(normals, &all).map(|(x, _)| x)
}

/// min |x|² s.t. n_i·x ≥ 1 for i in `subset`: the feasible candidate of least norm over the active
/// sets of size 1, 2 and 3 (module documentation), with the constraints that made it.
fn optimum_over(normals: &[P3], subset: &[usize]) -> Option<(P3, Vec<usize>)> {
    let feasible = |x: P3| subset.iter().all(|&i| vec3::dot(normals[i], x) >= 1.0 - FEASIBILITY_TOLERANCE);
    type Best = Option<(f64, P3, Vec<usize>)>;
    let mut best: Best = None;
    let consider = |x: P3, active: &[usize], best: &mut Best| {
        let size = vec3::dot(x, x);
        if size.is_finite() && best.as_ref().is_none_or(|b| size < b.0) && feasible(x) {
            *best = Some((size, x, active.to_vec()));
        }
    };
    for &i in subset {
        consider(normals[i], &[i], &mut best);
    }
    for (p, &i) in subset.iter().enumerate() {
        for &j in &subset[p + 1..] {
            let c = vec3::dot(normals[i], normals[j]);
            if c > -1.0 {
                consider(vec3::scale(vec3::add(normals[i], normals[j]), 1.0 / (1.0 + c)), &[i, j], &mut best);
            }
        }
    }
    // A feasible single or pair solves a relaxation of the whole problem: it is the optimum.
    if best.is_none() {
        for (p, &i) in subset.iter().enumerate() {
            for (q, &j) in subset.iter().enumerate().skip(p + 1) {
                let i_cross_j = vec3::cross(normals[i], normals[j]);
                for &k in &subset[q + 1..] {
                    let (a, b, c) = (normals[i], normals[j], normals[k]);
                    let det = vec3::dot(c, i_cross_j);
                    if det == 0.0 {
                        continue; // coplanar normals: a pair of them covers this active set
                    }
                    let sum = vec3::add(vec3::add(vec3::cross(b, c), vec3::cross(c, a)), i_cross_j);
                    consider(vec3::scale(sum, 1.0 / det), &[i, j, k], &mut best);
                }
            }
        }
    }
    best.map(|(_, x, active)| (x, active))
}

/// The unit right-hand normal of every triangle (pointing into the fluid on an oriented wall,
/// SPEC.md §2). Refuses a triangle of zero area with its position.
pub fn face_unit_normals(points: &[P3], triangles: &[[usize; 3]]) -> Result<Vec<P3>, StageError> {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v]);
            vec3::unit(vec3::triangle_normal(a, b, c)).ok_or_else(|| {
                StageError::bad_input(format!(
                    "the wall triangle at ({:e}, {:e}, {:e}) has zero area: it has no normal",
                    a[0], a[1], a[2]
                ))
            })
        })
        .collect()
}

/// The triangles around every vertex (empty for a vertex no triangle uses), in triangle order.
pub fn incident_triangles(point_count: usize, triangles: &[[usize; 3]]) -> Vec<Vec<usize>> {
    let mut around = vec![Vec::new(); point_count];
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            around[v].push(t);
        }
    }
    around
}

/// The most normal of every vertex over its incident triangles (`None` for a vertex no triangle
/// uses). Refuses a vertex whose faces do not lie in an open hemisphere, with its position.
pub fn vertex_most_normals(points: &[P3], triangles: &[[usize; 3]]) -> Result<Vec<Option<MostNormal>>, StageError> {
    let normals = face_unit_normals(points, triangles)?;
    let around = incident_triangles(points.len(), triangles);
    around
        .iter()
        .enumerate()
        .map(|(v, faces)| {
            if faces.is_empty() {
                return Ok(None);
            }
            let face_normals: Vec<P3> = faces.iter().map(|&f| normals[f]).collect();
            most_normal(&face_normals).map(Some).map_err(|e| {
                let p = points[v];
                StageError::bad_input(format!("wall vertex at ({:e}, {:e}, {:e}): {e}", p[0], p[1], p[2]))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: P3, b: P3) -> bool {
        vec3::norm(vec3::sub(a, b)) < 1e-12
    }

    #[test]
    fn flat_patch_is_its_normal() {
        let n = [0.0, 0.0, 2.0];
        let m = most_normal(&[n, n, n]).unwrap();
        assert!(close(m.normal, [0.0, 0.0, 1.0]));
        assert_eq!(m.margin, 1.0);
    }

    #[test]
    fn right_angled_ridge_and_cube_corner() {
        let m = most_normal(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]).unwrap();
        let s = 0.5f64.sqrt();
        assert!(close(m.normal, [s, s, 0.0]));
        assert!((m.margin - s).abs() < 1e-15);
        let m = most_normal(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
        let t = 1.0 / 3f64.sqrt();
        assert!(close(m.normal, [t, t, t]));
        assert!((m.margin - t).abs() < 1e-15);
    }

    #[test]
    fn an_inner_normal_does_not_count() {
        // (1,1,1)/√3 makes a larger angle with nothing than the two x/y faces' bisector does.
        let t = 1.0 / 3f64.sqrt();
        let m = most_normal(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [t, t, t]]).unwrap();
        let s = 0.5f64.sqrt();
        assert!(close(m.normal, [s, s, 0.0]));
    }

    #[test]
    fn many_faces_take_the_active_set_path_and_agree_with_enumeration() {
        // A cone's tip with 400 faces tilted 30° off the axis.
        let tilt = 30f64.to_radians();
        let cone: Vec<P3> = (0..400)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 400.0;
                [tilt.sin() * a.cos(), tilt.sin() * a.sin(), tilt.cos()]
            })
            .collect();
        let m = most_normal(&cone).unwrap();
        assert!(close(m.normal, [0.0, 0.0, 1.0]) && (m.margin - tilt.cos()).abs() < 1e-12, "{m:?}");
        // Random sets of 9 to 40 directions spread over a cap: the loop's optimum is the
        // enumeration's, feasible or not.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for trial in 0..500 {
            let count = 9 + trial % 32;
            let spread = 0.3 + 1.5 * uniform();
            let normals: Vec<P3> = (0..count)
                .map(|_| {
                    let (a, z) = (std::f64::consts::TAU * uniform(), 1.0 - spread * uniform());
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    [r * a.cos(), r * a.sin(), z]
                })
                .collect();
            let all: Vec<usize> = (0..count).collect();
            let by_loop = least_norm_feasible_point(&normals);
            let by_enumeration = optimum_over(&normals, &all).map(|(x, _)| x);
            match (by_loop, by_enumeration) {
                (Some(a), Some(b)) => assert!(vec3::norm(vec3::sub(a, b)) < 1e-9 * vec3::norm(b), "trial {trial}: {a:?} {b:?}"),
                (None, None) => {}
                other => panic!("trial {trial}: {other:?}"),
            }
        }
    }

    #[test]
    fn saddles_and_opposite_faces_are_infeasible() {
        assert_eq!(most_normal(&[[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]), Err(MostNormalError::NotInOpenHemisphere));
        let ring: Vec<P3> = (0..3).map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 3.0;
            [a.cos(), a.sin(), 0.0]
        }).collect();
        assert_eq!(most_normal(&ring), Err(MostNormalError::NotInOpenHemisphere));
        // Tilted just above the equator: feasible with a tiny margin.
        let lifted: Vec<P3> = ring.iter().map(|n| [n[0], n[1], 1e-6]).collect();
        let m = most_normal(&lifted).unwrap();
        assert!(close(m.normal, [0.0, 0.0, 1.0]));
        assert!(m.margin > 0.0 && m.margin < 2e-6);
        assert_eq!(most_normal(&[]), Err(MostNormalError::NoFaces));
        assert_eq!(most_normal(&[[1.0, 0.0, 0.0], [0.0; 3]]), Err(MostNormalError::DegenerateFace(1)));
    }
}
