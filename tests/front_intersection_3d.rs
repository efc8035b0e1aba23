//! The exact triangle–triangle test and the BVH self-intersection search: against brute force
//! and an independent separating-axis test in integer arithmetic on random triangle soups,
//! against the formats crate's own surface check on perturbed closed surfaces, and on the
//! bundled cases and their offset fronts.

mod support_random;
mod surfaces_3d;

use blmesh::formats::{self, orient, Array, CellType, Mesh};
use blmesh::geometry::triangle_intersection_3d::triangles_intersect;
use blmesh::initial::front_intersection_3d::{first_defect, first_defect_between, intersecting_pairs, SurfaceDefect};
use blmesh::normals::surface_sides_3d::surface_normals;
use blmesh::normals::FanOptions;
use std::time::Instant;
use support_random::Rng;
use surfaces_3d::{surface, P3};

// ---------------------------------------------------------------- an independent oracle

type I3 = [i64; 3];

fn isub(a: I3, b: I3) -> I3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn icross(a: I3, b: I3) -> I3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn idot(a: I3, b: I3) -> i64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Closed triangles with integer corners meet iff no axis separates them strictly, among both
/// normals, the 9 cross products of an edge of each, and the 6 in-plane edge normals n × e
/// (needed when they are coplanar). Exact in integers.
fn separating_axis_meet(s: [I3; 3], t: [I3; 3]) -> bool {
    let edges = |p: [I3; 3]| [isub(p[1], p[0]), isub(p[2], p[1]), isub(p[0], p[2])];
    let (es, et) = (edges(s), edges(t));
    let (ns, nt) = (icross(es[0], es[1]), icross(et[0], et[1]));
    let mut axes = vec![ns, nt];
    for a in es {
        for b in et {
            axes.push(icross(a, b));
        }
        axes.push(icross(ns, a));
    }
    for b in et {
        axes.push(icross(nt, b));
    }
    !axes.iter().filter(|a| **a != [0, 0, 0]).any(|&axis| {
        let range = |p: [I3; 3]| {
            let d = p.map(|q| idot(q, axis));
            (*d.iter().min().unwrap(), *d.iter().max().unwrap())
        };
        let ((s_lo, s_hi), (t_lo, t_hi)) = (range(s), range(t));
        s_hi < t_lo || t_hi < s_lo
    })
}

// ---------------------------------------------------------------- random soups

/// `count` non-degenerate triangles over a pool of `pool` points on a 4 × 4 × 4 grid: coplanar
/// pairs, shared vertices and edges, and touching corners are all frequent.
fn soup(rng: &mut Rng, pool: usize, count: usize) -> (Vec<I3>, Vec<[usize; 3]>) {
    let grid: Vec<I3> = (0..pool).map(|_| [rng.int(0, 3) as i64, rng.int(0, 3) as i64, rng.int(0, 3) as i64]).collect();
    let mut triangles = Vec::new();
    while triangles.len() < count {
        let t = [rng.int(0, pool - 1), rng.int(0, pool - 1), rng.int(0, pool - 1)];
        let [a, b, c] = t.map(|v| grid[v]);
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && icross(isub(b, a), isub(c, a)) != [0, 0, 0] {
            triangles.push(t);
        }
    }
    (grid, triangles)
}

#[test]
fn random_soups_agree_with_brute_force_and_separating_axes() {
    let mut rng = Rng::new(12);
    let (mut unshared_pairs, mut meeting) = (0usize, 0usize);
    for trial in 0..300 {
        let (grid, triangles) = soup(&mut rng, 14, 30);
        let points: Vec<P3> = grid.iter().map(|p| p.map(|x| x as f64)).collect();
        let mut brute = Vec::new();
        for i in 0..triangles.len() {
            for j in i + 1..triangles.len() {
                let meets = triangles_intersect(&points, triangles[i], triangles[j]);
                if meets {
                    brute.push((i, j));
                }
                let shared = triangles[i].iter().filter(|v| triangles[j].contains(v)).count();
                if shared == 0 {
                    unshared_pairs += 1;
                    meeting += meets as usize;
                    let oracle = separating_axis_meet(triangles[i].map(|v| grid[v]), triangles[j].map(|v| grid[v]));
                    assert_eq!(meets, oracle, "trial {trial}: triangles {:?} {:?}", triangles[i].map(|v| grid[v]), triangles[j].map(|v| grid[v]));
                }
            }
        }
        assert_eq!(intersecting_pairs(&points, &triangles), brute, "trial {trial}");
        let first = first_defect(&points, &triangles);
        assert_eq!(first, brute.first().map(|&(i, j)| SurfaceDefect::Intersecting(i, j)), "trial {trial}");
        // Between two halves: only the pairs across them, numbered as in the concatenation.
        let (left, right) = triangles.split_at(15);
        let across = brute.iter().find(|&&(i, j)| i < 15 && j >= 15).copied();
        let between = first_defect_between(&points, left, right);
        let expected = across.map(|_| {
            let (i, j) = brute.iter().filter(|&&(i, j)| i < 15 && j >= 15).min().copied().unwrap();
            SurfaceDefect::Intersecting(i, j)
        });
        assert_eq!(between, expected, "trial {trial}");
    }
    eprintln!("{unshared_pairs} unshared pairs checked against separating axes, {meeting} of them meeting");
    assert!(meeting > unshared_pairs / 10 && meeting < unshared_pairs * 9 / 10);
}

// ---------------------------------------------------------------- closed surfaces

fn as_mesh(points: &[P3], triangles: &[[usize; 3]]) -> Mesh {
    let mut mesh = Mesh::new(3);
    mesh.points = points.to_vec();
    for t in triangles {
        mesh.push_cell(CellType::Triangle, t);
    }
    let n = triangles.len();
    mesh.cell_data.insert(formats::names::MARKER.into(), Array::Int { components: 1, values: vec![1; n] });
    mesh
}

/// The formats crate's reader check (its own exact narrow phase) says the surface intersects.
fn formats_says_intersecting(points: &[P3], triangles: &[[usize; 3]]) -> Option<bool> {
    match orient::orient_walls(&mut as_mesh(points, triangles)) {
        Ok(()) => Some(false),
        Err(e) if e.to_string().contains("self-intersecting") => Some(true),
        Err(_) => None,
    }
}

#[test]
fn the_bundled_surfaces_do_not_intersect_and_a_vertex_pushed_through_does() {
    for name in surfaces_3d::CASES {
        let s = surface(name);
        let start = Instant::now();
        let defect = first_defect(&s.points, &s.triangles);
        eprintln!("{name}: {} triangles checked in {:?}", s.triangles.len(), start.elapsed());
        assert_eq!(defect, None, "{name}");

        // The vertex of largest x moved just in front of the face of smallest x: the spikes
        // from its neighbours cross the body.
        let far_vertex = (0..s.points.len()).max_by(|&a, &b| s.points[a][0].total_cmp(&s.points[b][0])).unwrap();
        let centroid = |t: [usize; 3]| -> P3 { std::array::from_fn(|d| t.iter().map(|&v| s.points[v][d]).sum::<f64>() / 3.0) };
        let far_face = s.triangles.iter().copied().min_by(|&a, &b| centroid(a)[0].total_cmp(&centroid(b)[0])).unwrap();
        let normal = surfaces_3d::face_normal(&s.points, far_face);
        let size = s.points.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max) - s.points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let mut pushed = s.points.clone();
        pushed[far_vertex] = std::array::from_fn(|d| centroid(far_face)[d] + 1e-3 * size * normal[d]);
        assert!(matches!(first_defect(&pushed, &s.triangles), Some(SurfaceDefect::Intersecting(..))), "{name}: pushed vertex not found");
        assert_eq!(formats_says_intersecting(&pushed, &s.triangles), Some(true));
    }
}

#[test]
fn perturbed_surfaces_agree_with_the_readers_check() {
    let mut rng = Rng::new(7);
    let mut disagreements = Vec::new();
    let (mut trials, mut intersecting) = (0, 0);
    for name in ["box.gltf", "ushape.stl"] {
        let s = surface(name);
        for _ in 0..40 {
            let mut points = s.points.clone();
            // A few vertices moved by up to 60% of the body's size: some cross, most do not.
            for _ in 0..rng.int(1, 3) {
                let v = rng.int(0, points.len() - 1);
                let size = if name == "box.gltf" { 1.0 } else { 4.0 };
                for coordinate in points[v].iter_mut() {
                    *coordinate += rng.range(-0.6, 0.6) * size;
                }
            }
            let mine = match first_defect(&points, &s.triangles) {
                Some(SurfaceDefect::Degenerate(_)) => continue,
                defect => defect.is_some(),
            };
            let Some(theirs) = formats_says_intersecting(&points, &s.triangles) else { continue };
            trials += 1;
            intersecting += mine as usize;
            if mine != theirs {
                disagreements.push((name, mine, theirs));
            }
        }
    }
    eprintln!("{trials} perturbed surfaces, {intersecting} intersecting");
    assert!(disagreements.is_empty(), "{disagreements:?}");
    assert!(intersecting > 5 && intersecting + 5 < trials);
}

#[test]
fn offset_fronts_over_the_copies_do_not_intersect() {
    for name in surfaces_3d::CASES {
        let s = surface(name);
        let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
        let lo: P3 = std::array::from_fn(|d| s.points.iter().map(|p| p[d]).fold(f64::INFINITY, f64::min));
        let hi: P3 = std::array::from_fn(|d| s.points.iter().map(|p| p[d]).fold(f64::NEG_INFINITY, f64::max));
        let diagonal = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum::<f64>().sqrt();
        let triangles = normals.front_triangles();
        for h in [1e-6 * diagonal, 1e-4 * diagonal] {
            let top: Vec<P3> = normals
                .copies
                .iter()
                .map(|c| std::array::from_fn(|d| s.points[c.vertex][d] + h * c.normal[d]))
                .collect();
            let start = Instant::now();
            let defect = first_defect(&top, &triangles);
            eprintln!("{name}: front of {} triangles at h = {h:.2e} checked in {:?}", triangles.len(), start.elapsed());
            assert_eq!(defect, None, "{name} at h = {h}");
            // The walls beneath it: no contact either.
            let mut both = s.points.clone();
            both.extend_from_slice(&top);
            let lifted: Vec<[usize; 3]> = triangles.iter().map(|t| t.map(|c| c + s.points.len())).collect();
            assert_eq!(first_defect_between(&both, &s.triangles, &lifted), None, "{name} at h = {h}");
        }
    }
}
