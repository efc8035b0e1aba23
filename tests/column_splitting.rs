//! Column splitting (bl-retain) on generated layer meshes: the columns facing a narrow slot are
//! halved from the front down to the wall, leaving a conforming layer mesh without hanging nodes,
//! the same layer area and wall polyline, and a front the fill can mesh.

#[path = "fixture/layered.rs"]
mod layered;
#[path = "support/mesh_checks.rs"]
#[allow(dead_code)]
mod mesh_checks;

use blmesh::air::air_mesh_2d::build_air_mesh;
use blmesh::fill::fill_2d::{fill, FillOptions};
use blmesh::formats::{names, CellType, Mesh, Region};
use blmesh::retain::column_splitting::split_long_front_columns;
use blmesh::retain::retain_2d::retain;
use layered::Layering;
use std::collections::HashMap;

fn cells_of(m: &Mesh, region: Region) -> Vec<usize> {
    let r = m.regions().unwrap();
    (0..m.cell_count()).filter(|&i| r[i] == Some(region)).collect()
}

fn lines(m: &Mesh, region: Region) -> Vec<[usize; 2]> {
    cells_of(m, region).iter().map(|&c| [m.cell(c)[0], m.cell(c)[1]]).collect()
}

fn length(m: &Mesh, e: [usize; 2]) -> f64 {
    let (a, b) = (m.points[e[0]], m.points[e[1]]);
    (b[0] - a[0]).hypot(b[1] - a[1])
}

fn layer_area(m: &Mesh) -> f64 {
    cells_of(m, Region::WallLayer).iter().map(|&c| layered::cell_area(m, m.cell(c))).sum()
}

/// Every edge of a layer cell is shared by two layer cells, or lies on the wall or the front,
/// where it is one line and one cell's edge; each front line tops exactly one layer cell, run
/// against it (fluid on its left).
fn assert_conforming_layers(m: &Mesh) {
    let mut directed: HashMap<[usize; 2], usize> = HashMap::new();
    for c in cells_of(m, Region::WallLayer) {
        let v = m.cell(c);
        assert!(layered::cell_area(m, v) > 0.0, "layer cell {c} is not positive");
        for k in 0..v.len() {
            *directed.entry([v[k], v[(k + 1) % v.len()]]).or_default() += 1;
        }
    }
    let wall = lines(m, Region::Wall);
    let front = lines(m, Region::Front);
    for (&[a, b], &n) in &directed {
        assert_eq!(n, 1, "edge {a}-{b} used twice in one direction");
        if directed.contains_key(&[b, a]) {
            continue;
        }
        let on_wall = wall.contains(&[a, b]) || wall.contains(&[b, a]);
        let on_front = front.contains(&[b, a]);
        assert!(on_wall || on_front, "edge {a}-{b} bounds one layer cell only: a hanging node");
    }
    for e in &front {
        assert_eq!(directed.get(&[e[1], e[0]]), Some(&1), "front line {e:?} is not the top of one layer cell");
    }
}

#[test]
fn slot_columns_are_halved_without_hanging_nodes() {
    // two unit squares 0.1 apart, front edges 0.1 long; the layers leave a gap of about 0.07
    let lay = layered::layered(&layered::two_squares(), &Layering::default());
    let mut mesh = retain(&build_air_mesh(&lay.mesh).unwrap()).unwrap();
    let before = mesh.clone();
    let outcome = split_long_front_columns(&mut mesh, 1.0).unwrap();
    mesh.validate().unwrap();

    // the slot's 10 + 10 columns (and those at its mouths, which face the other square's corner)
    // are split once, 0.05 / 0.07 being below the ratio afterwards; nothing away from the slot
    assert!(outcome.columns_split >= 20 && outcome.rounds == 1, "{outcome:?}");
    let front_before = lines(&before, Region::Front);
    let front_after = lines(&mesh, Region::Front);
    assert_eq!(front_after.len(), front_before.len() + outcome.columns_split);
    let mid = |e: &[usize; 2]| 0.5 * (mesh.points[e[0]][0] + mesh.points[e[1]][0]);
    for e in front_after.iter().filter(|e| !front_before.contains(e)) {
        assert!(mid(e).abs() < 0.2, "front edge {e:?} split away from the slot: {:?} {:?}", mesh.points[e[0]], mesh.points[e[1]]);
    }
    for e in &front_after {
        let mid_y = 0.5 * (mesh.points[e[0]][1] + mesh.points[e[1]][1]);
        if mid(e).abs() < 0.1 && mid_y.abs() < 0.45 {
            assert!((length(&mesh, *e) - 0.05).abs() < 1e-12, "slot front edge {e:?} not halved");
        }
    }
    // the split quads are halves: same layer area, same wall polyline
    assert!((layer_area(&mesh) - layer_area(&before)).abs() <= 1e-12 * layer_area(&before));
    let wall_length = |m: &Mesh| lines(m, Region::Wall).iter().map(|&e| length(m, e)).sum::<f64>();
    assert!((wall_length(&mesh) - wall_length(&before)).abs() <= 1e-12 * wall_length(&before));
    let split_walls = lines(&mesh, Region::Wall).len() - lines(&before, Region::Wall).len();
    assert_eq!(split_walls, outcome.columns_split, "every split column (none is a fan's) halves its wall segment");
    assert_conforming_layers(&mesh);
    // the new right halves carry new sources, one per split column; columns stay distinct
    let source = mesh.cell_int(names::SOURCE).unwrap();
    let fronts = cells_of(&mesh, Region::Front);
    let mut sources: Vec<i32> = fronts.iter().map(|&c| source[c]).collect();
    sources.sort_unstable();
    sources.dedup();
    assert_eq!(sources.len(), fronts.len(), "one source per front line");

    // splitting again with the same ratio changes nothing, and the fill meshes the result
    let mut again = mesh.clone();
    assert_eq!(split_long_front_columns(&mut again, 1.0).unwrap().columns_split, 0);
    assert_eq!(again, mesh);
    let options = FillOptions::default();
    let (filled, report) = fill(&mesh, &options).unwrap();
    filled.validate().unwrap();
    assert!(report.triangles > 0);
    // conforming, and it covers the far-field box (8 × 6) less the two unit squares
    let area = mesh_checks::check_conforming(&filled).unwrap();
    assert!((area - 46.0).abs() < 1e-9, "{area}");
    let triangles = filled.cell_types.iter().filter(|&&t| t == CellType::Triangle).count();
    assert!(triangles >= report.triangles);
}

#[test]
fn no_ratio_or_wide_gaps_split_nothing() {
    let lay = layered::layered(&layered::circle(), &Layering::default());
    let mesh = retain(&build_air_mesh(&lay.mesh).unwrap()).unwrap();
    for ratio in [0.0, 1.0] {
        let mut same = mesh.clone();
        let outcome = split_long_front_columns(&mut same, ratio).unwrap();
        assert_eq!(outcome.columns_split, 0, "ratio {ratio}: the circle faces only the far field 4 away");
        assert_eq!(same, mesh);
    }
}
