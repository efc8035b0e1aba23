//! Properties of the 2D air mesh on generated layer meshes: a circle, two close squares (a slot),
//! a letter-like body with a notch and an enclosed pocket.

#[path = "fixture/layered.rs"]
mod layered;

use blmesh::air::air_mesh_2d::{air_quality, air_triangles, build_air_mesh, AirTopology};
use blmesh::error::StageError;
use blmesh::formats::{CellType, Region};
use layered::{Layered, Layering, Shape};
use std::collections::HashSet;

fn xy(p: [f64; 3]) -> [f64; 2] {
    [p[0], p[1]]
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    )
}

/// Checks every property of the air mesh of `shape`; returns (air triangles, min angle).
fn check_air(shape: &Shape) -> (usize, f64) {
    let Layered { mesh: layers, top_fronts, farfield_start } = layered::layered(shape, &Layering::default());
    let mesh = build_air_mesh(&layers).expect("air mesh");
    mesh.validate().unwrap();
    let regions = mesh.regions().unwrap();
    let air: Vec<[usize; 3]> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air))
        .map(|i| {
            assert_eq!(mesh.cell_types[i], CellType::Triangle);
            let c = mesh.cell(i);
            [c[0], c[1], c[2]]
        })
        .collect();
    assert!(!air.is_empty());
    // The layer mesh's cells come first, unchanged; nothing but air is appended; no new point.
    assert_eq!(mesh.cell_count(), layers.cell_count() + air.len());
    assert_eq!(mesh.point_count(), layers.point_count());
    assert_eq!(mesh.cell_int("layer").unwrap()[layers.cell_count()], -1);
    assert_eq!(mesh.cell_int("source").unwrap()[layers.cell_count()], -1);

    // Every air triangle counter-clockwise with strictly positive area.
    for t in &air {
        assert!(orient(xy(mesh.points[t[0]]), xy(mesh.points[t[1]]), xy(mesh.points[t[2]])) > 0.0, "{t:?}");
    }
    // Its centroid is in the fluid: outside every body (wall loops) and outside the layers (front loops).
    for t in &air {
        let c = [0, 1].map(|k| t.iter().map(|&i| mesh.points[i][k]).sum::<f64>() / 3.0);
        assert_eq!(layered::fluid_winding(&shape.walls, &shape.farfield, c), 1, "air inside a body at {c:?}");
        assert_eq!(layered::fluid_winding(&top_fronts, &shape.farfield, c), 1, "air inside the layers at {c:?}");
    }
    // Air + layers + bodies = the frame.
    let air_area: f64 = air.iter().map(|t| layered::cell_area(&mesh, t)).sum();
    let layer_area: f64 = (0..layers.cell_count())
        .filter(|&i| matches!(regions[i], Some(Region::WallLayer | Region::Retention)))
        .map(|i| layered::cell_area(&mesh, mesh.cell(i)))
        .sum();
    let body_area: f64 = -shape.walls.iter().map(|w| layered::signed_area(w)).sum::<f64>();
    let frame_area = layered::signed_area(&shape.farfield);
    let total = air_area + layer_area + body_area;
    assert!(((total - frame_area) / frame_area).abs() < 1e-9, "air {air_area} + layers {layer_area} + bodies {body_area} vs frame {frame_area}");

    // The air lives exactly on the front and frame vertices: all of them used, no other.
    let used: HashSet<usize> = air.iter().flatten().copied().collect();
    let level = mesh.point_int("level").unwrap();
    let top_level = *level.iter().max().unwrap();
    let expected: HashSet<usize> =
        (0..mesh.point_count()).filter(|&i| level[i] == top_level || i >= farfield_start).collect();
    assert_eq!(used, expected);

    let q = air_quality(&mesh.points, &air);
    assert!(q.min_area > 0.0 && q.min_shape > 0.0 && q.min_angle_deg > 0.0);
    (air.len(), q.min_angle_deg)
}

#[test]
fn circle_air_mesh() {
    let (n, min_angle) = check_air(&layered::circle());
    eprintln!("circle: {n} air triangles, min angle {min_angle:.3}°");
}

#[test]
fn slot_between_two_squares_gets_air() {
    let shape = layered::two_squares();
    check_air(&shape);
    // Some air triangle lies in the slot between the bodies (|x| < 0.05, |y| < 0.5).
    let Layered { mesh: layers, .. } = layered::layered(&shape, &Layering::default());
    let mesh = build_air_mesh(&layers).unwrap();
    let regions = mesh.regions().unwrap();
    let in_slot = (0..mesh.cell_count()).filter(|&i| regions[i] == Some(Region::Air)).any(|i| {
        let c = [0, 1].map(|k| mesh.cell(i).iter().map(|&v| mesh.points[v][k]).sum::<f64>() / 3.0);
        c[0].abs() < 0.02 && c[1].abs() < 0.4
    });
    assert!(in_slot);
}

#[test]
fn enclosed_pocket_is_filled() {
    let shape = layered::letter_with_pocket();
    check_air(&shape);
    let Layered { mesh: layers, .. } = layered::layered(&shape, &Layering::default());
    let mesh = build_air_mesh(&layers).unwrap();
    let regions = mesh.regions().unwrap();
    // Air area inside the pocket's wall loop (winding +1 wrt the hole loop).
    let hole = &shape.walls[1];
    let pocket_air: f64 = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air))
        .filter(|&i| {
            let c = [0, 1].map(|k| mesh.cell(i).iter().map(|&v| mesh.points[v][k]).sum::<f64>() / 3.0);
            layered::winding(hole, c) == 1
        })
        .map(|i| layered::cell_area(&mesh, mesh.cell(i)))
        .sum();
    // The hole is 1 × 0.9; its layers take a thin strip along the wall.
    assert!(pocket_air > 0.8 && pocket_air < 0.9, "pocket air area {pocket_air}");
}

#[test]
fn rebuilding_replaces_the_air_and_follows_moved_points() {
    let Layered { mesh: layers, .. } = layered::layered(&layered::circle(), &Layering::default());
    let once = build_air_mesh(&layers).unwrap();
    let twice = build_air_mesh(&once).unwrap();
    assert_eq!(once, twice);
    // Grow the layers: move the top front outward by 0.3 and rebuild from the positions only.
    let topology = AirTopology::from_mesh(&layers).unwrap();
    let level = layers.point_int("level").unwrap();
    let top = *level.iter().max().unwrap();
    let mut moved: Vec<[f64; 2]> = layers.points.iter().map(|p| [p[0], p[1]]).collect();
    for (i, p) in moved.iter_mut().enumerate() {
        if level[i] == top {
            p[0] *= 1.3;
            p[1] *= 1.3;
        }
    }
    let air = air_triangles(&moved, &topology).unwrap();
    let area: f64 = air
        .iter()
        .map(|t| 0.5 * orient(moved[t[0]], moved[t[1]], moved[t[2]]))
        .sum();
    let front: Vec<[f64; 2]> = (0..moved.len()).filter(|&i| level[i] == top).map(|i| moved[i]).collect();
    let expected = 130.0 + layered::signed_area(&front); // frame 13 × 10, front loop is clockwise
    assert!((area - expected).abs() < 1e-9 * 130.0, "{area} vs {expected}");
}

#[test]
fn bad_inputs_are_errors() {
    let Layered { mesh: layers, .. } = layered::layered(&layered::circle(), &Layering::default());
    // No far field.
    let mut no_frame = layers.clone();
    let regions = no_frame.regions().unwrap();
    blmesh::layered::mesh_cells::retain_cells(&mut no_frame, |i| regions[i] != Some(Region::FarField));
    assert_eq!(
        build_air_mesh(&no_frame),
        Err(StageError::bad_input("the mesh carries no far-field lines (region 7): run bl-normals with --farfield"))
    );
    // No retention layer.
    let mut bare = layers.clone();
    blmesh::layered::mesh_cells::retain_cells(&mut bare, |i| regions[i] != Some(Region::Retention));
    let err = build_air_mesh(&bare).unwrap_err();
    assert!(err.is_bad_input() && err.message.starts_with("not a layered mesh"), "{err}");
    // Fronts of two overlapping bodies cross.
    let shape = Shape {
        walls: vec![layered::circle_body([0.0, 0.0], 1.0, 40), layered::circle_body([1.5, 0.0], 1.0, 40)],
        farfield: layered::rect(-5.0, -5.0, 5.0, 5.0),
    };
    let crossing = layered::layered(&shape, &Layering::default()).mesh;
    let err = build_air_mesh(&crossing).unwrap_err();
    assert!(err.is_bad_input() && err.message.starts_with("air mesh: "), "{err}");
    // 3D input.
    let mut three = layers.clone();
    three.dimension = 3;
    assert_eq!(build_air_mesh(&three), Err(StageError::bad_input("the air mesh needs a 2D mesh, got dimension 3")));
}

#[test]
fn near_coincident_front_points_are_refused() {
    let Layered { mesh: mut layers, .. } = layered::layered(&layered::circle(), &Layering::default());
    let level = layers.point_int("level").unwrap().to_vec();
    let top: Vec<usize> = (0..layers.point_count()).filter(|&i| level[i] == 4).collect();
    // Move one top point to within 1e-14 of its neighbour.
    let (a, b) = (top[0], top[1]);
    layers.points[b] = [layers.points[a][0] + 1e-14, layers.points[a][1], 0.0];
    let err = build_air_mesh(&layers).unwrap_err();
    assert!(err.is_bad_input() && err.message.contains("near-coincident"), "{err}");
}
