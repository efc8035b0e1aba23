//! bl-quality's measures on hand-made pyramids and hexahedra: inversion by the rules of
//! formats/SPEC.md §3a and equiangle skewness over their faces, checked against angles computed
//! here independently (law of cosines over the SPEC's face lists).

use blmesh::formats::{CellType, Mesh};
use blmesh::quality::{measure, skewness::cell_shape, QualityReport};

type P = [f64; 3];

fn mesh_of(points: &[P], kind: CellType) -> Mesh {
    let mut m = Mesh::new(3);
    m.points = points.to_vec();
    m.push_cell(kind, &(0..points.len()).collect::<Vec<_>>());
    m
}

fn report(m: &Mesh) -> QualityReport {
    measure(m).expect("a consistent mesh is measurable")
}

/// Faces from SPEC.md §3a.
const PYRAMID_FACES: &[&[usize]] = &[&[0, 3, 2, 1], &[0, 1, 4], &[1, 2, 4], &[2, 3, 4], &[3, 0, 4]];
const HEXAHEDRON_FACES: &[&[usize]] =
    &[&[0, 3, 2, 1], &[4, 5, 6, 7], &[0, 1, 5, 4], &[1, 2, 6, 5], &[2, 3, 7, 6], &[3, 0, 4, 7]];

/// Worst equiangle skewness over the faces, angles by the law of cosines.
fn reference_skewness(points: &[P], faces: &[&[usize]]) -> f64 {
    let length = |a: P, b: P| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let mut worst = 0.0f64;
    for face in faces {
        let n = face.len();
        let ideal = if n == 3 { 60.0 } else { 90.0 };
        let angles: Vec<f64> = (0..n)
            .map(|k| {
                let (prev, v, next) = (points[face[(k + n - 1) % n]], points[face[k]], points[face[(k + 1) % n]]);
                let (a, b, c) = (length(v, prev), length(v, next), length(prev, next));
                ((a * a + b * b - c * c) / (2.0 * a * b)).clamp(-1.0, 1.0).acos().to_degrees()
            })
            .collect();
        let max = angles.iter().copied().fold(f64::MIN, f64::max);
        let min = angles.iter().copied().fold(f64::MAX, f64::min);
        worst = worst.max(((max - ideal) / (180.0 - ideal)).max((ideal - min) / ideal));
    }
    worst
}

fn unit_cube() -> Vec<P> {
    (0..8).map(|k| [(k % 4 == 1 || k % 4 == 2) as i32 as f64, (k % 4 >= 2) as i32 as f64, (k / 4) as f64]).collect()
}

fn jitter(points: &[P], seed: u64, amount: f64) -> Vec<P> {
    let mut state = seed;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    points.iter().map(|p| [p[0] + amount * next(), p[1] + amount * next(), p[2] + amount * next()]).collect()
}

#[test]
fn ideal_pyramid_and_cube_have_no_skewness() {
    // All edges 1: a unit square base and four equilateral triangles.
    let mut pyramid: Vec<P> = unit_cube()[..4].to_vec();
    pyramid.push([0.5, 0.5, 0.5f64.sqrt()]);
    let r = report(&mesh_of(&pyramid, CellType::Pyramid));
    assert!(r.skewness["pyramid"].max < 1e-12);
    assert!((r.angles["pyramid"].min_deg - 60.0).abs() < 1e-9 && (r.angles["pyramid"].max_deg - 90.0).abs() < 1e-9);
    assert_eq!((r.inverted.total, r.inverted.by_type["pyramid"]), (0, 0));
    let r = report(&mesh_of(&unit_cube(), CellType::Hexahedron));
    assert!(r.skewness["hexahedron"].max < 1e-12);
    assert_eq!((r.inverted.total, r.inverted.by_type["hexahedron"]), (0, 0));
}

#[test]
fn a_sheared_hexahedron_is_as_skewed_as_its_parallelograms() {
    // The top moved by tan 30° along x: the faces y = 0 and y = 1 have angles 60° and 120°.
    let mut hex = unit_cube();
    for p in &mut hex[4..] {
        p[0] += 30f64.to_radians().tan();
    }
    let r = report(&mesh_of(&hex, CellType::Hexahedron));
    assert!((r.skewness["hexahedron"].max - 1.0 / 3.0).abs() < 1e-12);
    assert!((r.angles["hexahedron"].min_deg - 60.0).abs() < 1e-9);
    assert_eq!(r.inverted.total, 0);
}

#[test]
fn skewness_matches_an_independent_computation() {
    let mut pyramid: Vec<P> = unit_cube()[..4].to_vec();
    pyramid.push([0.5, 0.5, 0.8]);
    for seed in 1..50u64 {
        let hex = jitter(&unit_cube(), seed * 2654435761, 0.5);
        let shape = cell_shape(&mesh_of(&hex, CellType::Hexahedron), 0).unwrap();
        let expected = reference_skewness(&hex, HEXAHEDRON_FACES).min(1.0);
        assert!((shape.skewness - expected).abs() < 1e-9, "hexahedron {seed}: {} vs {expected}", shape.skewness);
        let pyr = jitter(&pyramid, seed * 40503, 0.4);
        let shape = cell_shape(&mesh_of(&pyr, CellType::Pyramid), 0).unwrap();
        let expected = reference_skewness(&pyr, PYRAMID_FACES).min(1.0);
        assert!((shape.skewness - expected).abs() < 1e-9, "pyramid {seed}: {} vs {expected}", shape.skewness);
    }
}

#[test]
fn pyramids_are_judged_by_both_base_diagonals() {
    let base = unit_cube()[..4].to_vec();
    let with_apex = |apex: P, base: &[P]| {
        let mut p = base.to_vec();
        p.push(apex);
        report(&mesh_of(&p, CellType::Pyramid)).inverted.total
    };
    assert_eq!(with_apex([0.5, 0.5, 1.0], &base), 0);
    assert_eq!(with_apex([0.5, 0.5, -1.0], &base), 1, "apex below the base");
    assert_eq!(with_apex([3.0, 0.5, 0.2], &base), 0, "an oblique pyramid is valid");
    assert_eq!(with_apex([0.5, 0.5, 0.0], &base), 1, "a flat pyramid");
    // A dart-shaped base, reflex at 3: the split along the diagonal 1–3 gives two positive tets,
    // the one along 0–2 a negative one.
    let mut dart = base.clone();
    dart[3] = [0.7, 0.5, 0.0];
    assert_eq!(with_apex([0.5, 0.3, 1.0], &dart), 1);
}

#[test]
fn hexahedra_are_judged_by_their_jacobian() {
    let mut mirrored = unit_cube();
    mirrored.swap(1, 3);
    mirrored.swap(5, 7);
    let r = report(&mesh_of(&mirrored, CellType::Hexahedron));
    assert_eq!((r.inverted.total, r.inverted.first_cells.as_slice()), (1, [0].as_slice()));
    // A warped but valid layer cell and a cube with one corner pushed inside the cell.
    let mut warped = unit_cube();
    warped[6] = [1.2, 1.1, 0.7];
    assert_eq!(report(&mesh_of(&warped, CellType::Hexahedron)).inverted.total, 0);
    let mut dented = unit_cube();
    dented[6] = [0.2, 0.2, 0.2];
    assert_eq!(report(&mesh_of(&dented, CellType::Hexahedron)).inverted.total, 1);
}
