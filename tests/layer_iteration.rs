//! The 2D layer iteration (src/iterate/, bl-iterate's engine) on thin layered meshes from the shared
//! fixture: bodies in a far-field box, targets from bl-target's rule, a CDT air mesh. Asserted:
//! the positivity guarantee every iteration (corner triangles and air, exact predicates), monotone
//! energy within each iteration, convergence by the default criterion, and the layers reaching
//! their targets where there is room and thinning (never inverting) where there is not.

#[path = "fixture/layered.rs"]
mod layered;

use blmesh::air::air_mesh_2d::build_air_mesh;
use blmesh::formats::{names, parameter, CellType, Mesh, Region};
use blmesh::target::{compute_targets, TargetOptions};
use blmesh::iterate::{iterate_layers, IterateOptions, IterateOutcome};
use blmesh::iterate::room_cap::RoomMeasure;
use blmesh::solver::{Dim, SimplexDim};
use layered::{Layering, Shape};

/// The fixture's layered mesh with every column shrunk towards its wall point by `shrink`
/// (the thin initial mesh), parameters, targets and air.
fn thin_mesh(shape: &Shape, lay: &Layering, shrink: f64) -> Mesh {
    let mut mesh = layered::layered(shape, lay).mesh;
    let column = mesh.point_int(names::COLUMN).unwrap().to_vec();
    let level = mesh.point_int(names::LEVEL).unwrap().to_vec();
    let mut base = std::collections::HashMap::new();
    for v in 0..mesh.point_count() {
        if level[v] == 0 {
            base.insert(column[v], mesh.points[v]);
        }
    }
    for v in 0..mesh.point_count() {
        if level[v] > 0 {
            let w = base[&column[v]];
            for r in 0..2 {
                mesh.points[v][r] = w[r] + shrink * (mesh.points[v][r] - w[r]);
            }
        }
    }
    mesh.parameters.insert(parameter::FIRST_HEIGHT.into(), lay.first);
    mesh.parameters.insert(parameter::GROWTH.into(), lay.growth);
    mesh.parameters.insert(parameter::RETENTION.into(), lay.retention);
    let mesh = compute_targets(&mesh, &TargetOptions::default()).unwrap();
    build_air_mesh(&mesh).unwrap()
}

/// Exact count of non-positive corner triangles of layer quads, layer triangles and air triangles.
fn non_positive(mesh: &Mesh) -> usize {
    let regions = mesh.regions().unwrap();
    let p = |v: usize| [mesh.points[v][0], mesh.points[v][1]];
    let tri = |a: usize, b: usize, c: usize| !(<Dim<2>>::exact_orientation(&[p(a), p(b), p(c)]) > 0.0) as usize;
    let mut bad = 0;
    for (c, region) in regions.iter().enumerate() {
        let v = mesh.cell(c);
        match (region, mesh.cell_types[c]) {
            (Some(Region::WallLayer | Region::Retention), CellType::Quad) => {
                bad += tri(v[0], v[1], v[2]) + tri(v[0], v[2], v[3]) + tri(v[0], v[1], v[3]) + tri(v[1], v[2], v[3]);
            }
            (Some(Region::WallLayer | Region::Retention | Region::Air), CellType::Triangle) => bad += tri(v[0], v[1], v[2]),
            _ => {}
        }
    }
    bad
}

fn run(mesh: &Mesh, max_iterations: usize) -> IterateOutcome {
    run_with(mesh, IterateOptions { max_iterations, ..Default::default() })
}

fn run_with(mesh: &Mesh, options: IterateOptions) -> IterateOutcome {
    let mut iterations = 0;
    let outcome = iterate_layers(mesh, &options, &mut |record| {
        iterations += 1;
        assert_eq!(record.non_positive, 0);
        assert!(record.relative_decrease >= 0.0, "energy rose: {record:?}");
    })
    .unwrap();
    assert_eq!(iterations, outcome.history.len());
    assert_eq!(non_positive(&outcome.mesh), 0);
    outcome.mesh.validate().unwrap();
    outcome
}

fn describe(name: &str, s: &IterateOutcome) {
    let last = s.history.last().unwrap();
    let time: f64 = s.history.iter().map(|r| r.seconds_total).sum();
    eprintln!(
        "{name}: {} iterations (converged {}), {} air rebuilds, {:.2} s, height ratio median {:.3} min {:.3}, energy {:.4e}",
        s.history.len(), s.converged, s.air_rebuilds, time, last.median_height_ratio, last.min_height_ratio, last.energy
    );
}

#[test]
fn a_circle_grows_its_full_layers() {
    let lay = Layering { layers: 8, first: 0.01, growth: 1.2, retention: 1.0 };
    let mesh = thin_mesh(&layered::circle(), &lay, 0.02);
    assert_eq!(non_positive(&mesh), 0);
    let summary = run(&mesh, 400);
    let out = &summary.mesh;
    describe("circle", &summary);
    assert!(summary.converged);
    let last = summary.history.last().unwrap();
    assert!(last.median_height_ratio > 0.95 && last.min_height_ratio > 0.9, "{last:?}");
    assert_eq!(summary.segments_with_scaled_first_height, 0);
    // The adapted first-layer targets keep the requested first height.
    let regions = out.regions().unwrap();
    let layer = out.cell_int(names::LAYER).unwrap();
    let height = out.cell_float(names::TARGET_HEIGHT).unwrap();
    for c in 0..out.cell_count() {
        if regions[c] == Some(Region::WallLayer) && layer[c] == 0 {
            assert!((height[c] - 0.01).abs() < 1e-12);
        }
    }
    assert_eq!(out.parameters.get(parameter::ITERATION).map(|&i| i as usize), Some(summary.history.len()));
}

#[test]
fn layers_thin_in_a_narrow_slot_without_inverting() {
    // Two squares 0.1 apart; each side asks for ≈ 0.14 of layers: they must share the slot.
    let lay = Layering { layers: 8, first: 0.006, growth: 1.25, retention: 1.0 };
    let mesh = thin_mesh(&layered::two_squares(), &lay, 0.02);
    assert_eq!(non_positive(&mesh), 0);
    let summary = run(&mesh, 400);
    describe("two squares", &summary);
    assert!(summary.converged);
    let last = summary.history.last().unwrap();
    // Outside the slot the columns grow; inside they are held back.
    assert!(last.min_height_ratio < 0.5, "{last:?}");
    assert!(last.median_height_ratio > 0.6, "{last:?}");
}

#[test]
fn a_letter_with_a_pocket_and_a_notch_stays_positive() {
    let lay = Layering { layers: 6, first: 0.01, growth: 1.2, retention: 1.0 };
    let mesh = thin_mesh(&layered::letter_with_pocket(), &lay, 0.02);
    assert_eq!(non_positive(&mesh), 0);
    let summary = run(&mesh, 400);
    describe("letter", &summary);
    assert!(summary.converged);
    assert!(summary.history.last().unwrap().median_height_ratio > 0.8);
}

#[test]
fn every_room_cap_and_width_choice_stays_positive_and_converges() {
    // the letter has a pocket and a notch: where the room measures differ most
    let lay = Layering { layers: 6, first: 0.01, growth: 1.2, retention: 1.0 };
    let mesh = thin_mesh(&layered::letter_with_pocket(), &lay, 0.02);
    let base = IterateOptions { max_iterations: 400, ..Default::default() };
    let variants = [
        ("paper aim (no cap)", IterateOptions { room_cap: None, ..base.clone() }),
        ("medial room", IterateOptions { room_cap: Some(RoomMeasure::Medial), ..base.clone() }),
        ("static widths", IterateOptions { adapt_widths: false, ..base.clone() }),
    ];
    for (name, options) in variants {
        let summary = run_with(&mesh, options);
        describe(name, &summary);
        assert!(summary.converged, "{name}");
        assert!(summary.history.last().unwrap().median_height_ratio > 0.7, "{name}");
    }
}

#[test]
fn the_room_cap_holds_a_slot_s_columns_to_their_half_of_it() {
    // Two squares 0.1 apart, each side asking for ≈ 0.14: with the cap (A = ½·0.1 − retention
    // height) no slot column is aimed past the slot's middle, so none is pushed into the other
    // side's layers; without it every column aims at the full 0.14.
    let lay = Layering { layers: 8, first: 0.006, growth: 1.25, retention: 1.0 };
    let mesh = thin_mesh(&layered::two_squares(), &lay, 0.02);
    let capped = run_with(&mesh, IterateOptions { max_iterations: 400, ..Default::default() });
    let uncapped = run_with(&mesh, IterateOptions { max_iterations: 400, room_cap: None, ..Default::default() });
    let shortest_column_target = |out: &IterateOutcome| {
        let regions = out.mesh.regions().unwrap();
        let layer = out.mesh.cell_int(names::LAYER).unwrap();
        let height = out.mesh.cell_float(names::TARGET_HEIGHT).unwrap();
        // the slot's columns have the smallest summed targets
        let source = out.mesh.cell_int(names::SOURCE).unwrap();
        let mut totals = std::collections::BTreeMap::new();
        for c in 0..out.mesh.cell_count() {
            if regions[c] == Some(Region::WallLayer) && (layer[c] as usize) < lay.layers {
                *totals.entry(source[c]).or_insert(0.0) += height[c];
            }
        }
        totals.values().copied().fold(f64::INFINITY, f64::min)
    };
    let (with_cap, without) = (shortest_column_target(&capped), shortest_column_target(&uncapped));
    eprintln!("slot column target: capped {with_cap:.4}, uncapped {without:.4}");
    assert!(with_cap < 0.05, "capped slot target {with_cap} reaches past the slot's middle");
    assert!(without > with_cap, "the cap changed nothing: {without} vs {with_cap}");
}

#[test]
fn missing_targets_are_an_error() {
    let lay = Layering::default();
    let mut mesh = layered::layered(&layered::circle(), &lay).mesh;
    let error = iterate_layers(&mesh, &IterateOptions::default(), &mut |_| {}).unwrap_err();
    assert!(error.to_string().contains("bl-initial"), "{error}");
    mesh.parameters.insert(parameter::FIRST_HEIGHT.into(), lay.first);
    mesh.parameters.insert(parameter::GROWTH.into(), lay.growth);
    mesh.parameters.insert(parameter::RETENTION.into(), lay.retention);
    let error = iterate_layers(&mesh, &IterateOptions::default(), &mut |_| {}).unwrap_err();
    assert!(error.to_string().contains("bl-target"), "{error}");
}
