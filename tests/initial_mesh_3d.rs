//! The thin initial prism mesh on the bundled surfaces with the parameters (growth 1.15,
//! first height 1e-3 × diagonal and 20 layers; the U-shape 1e-5 × diagonal and 45 layers):
//! every split tet positive and the outer front free of intersections, both re-checked here by
//! brute force, and the box's flat faces marching along their normals.

mod surfaces_3d;

use blmesh::geometry::triangle_intersection_3d::triangles_intersect;
use blmesh::initial::initial_mesh_3d::{build_initial_mesh_3d, InitialMesh3d, InitialOptions3d};
use blmesh::formats::CellType;
use blmesh::layered::cell_topology::WEDGE_SPLIT_TETS;
use blmesh::normals::marching_surface_3d::MarchingSurface;
use blmesh::layered::layer_heights::LayerHeights;
use blmesh::normals::surface_sides_3d::surface_normals;
use blmesh::normals::FanOptions;
use robust::{orient3d, Coord3D};
use std::time::Instant;
use surfaces_3d::{diagonal, surface, P3};

fn build(name: &str, first_height_over_diagonal: f64, layers: usize) -> (surfaces_3d::Surface, InitialMesh3d) {
    let s = surface(name);
    let start = Instant::now();
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    let normals_time = start.elapsed();
    let heights = LayerHeights::new(first_height_over_diagonal * diagonal(&s.points), 1.15, layers, 1.0).unwrap();
    let start = Instant::now();
    let marching = MarchingSurface::from_normals(&s.points, &normals, vec![1; s.triangles.len()]);
    let mesh = build_initial_mesh_3d(&marching, &[], &[], &InitialOptions3d::new(heights)).unwrap();
    eprintln!(
        "{name}: directions {normals_time:?}, initial mesh {:?}: {} layer cells, {} front triangles, H_all {:.3e} of {:.3e} after {} halvings",
        start.elapsed(),
        mesh.cells.len(),
        mesh.front.len(),
        mesh.height,
        mesh.start_height,
        mesh.halvings.len()
    );
    for h in &mesh.halvings {
        eprintln!("  rejected {:.3e}: {}", h.rejected_height, h.defect);
    }
    (s, mesh)
}

fn c3(p: P3) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Every split tet of every facet's wedge positive: det(b − a, c − a, d − a) > 0, i.e. Shewchuk's
/// orient3d < 0 (the strips' and fans' cells are re-checked in tests/fronts_3d.rs).
fn assert_no_fold(name: &str, mesh: &InitialMesh3d) {
    for (w, cell) in mesh.cells.iter().enumerate().filter(|(_, c)| c.kind == CellType::Wedge) {
        let wedge = &cell.corners;
        for t in WEDGE_SPLIT_TETS {
            let [a, b, c, d] = t.map(|k| mesh.points[wedge[k]]);
            assert!(orient3d(c3(a), c3(b), c3(c), c3(d)) < 0.0, "{name}: wedge {w} folds");
        }
    }
}

/// All pairs of front triangles whose boxes overlap, by the exact test: none meets.
fn assert_front_free_by_brute_force(name: &str, mesh: &InitialMesh3d) {
    let boxes: Vec<[P3; 2]> = mesh
        .front
        .iter()
        .map(|t| {
            let p = t.map(|v| mesh.points[v]);
            [std::array::from_fn(|d| p.iter().map(|q| q[d]).fold(f64::INFINITY, f64::min)), std::array::from_fn(|d| p.iter().map(|q| q[d]).fold(f64::NEG_INFINITY, f64::max))]
        })
        .collect();
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if (0..3).all(|d| boxes[i][0][d] <= boxes[j][1][d] && boxes[j][0][d] <= boxes[i][1][d]) {
                assert!(!triangles_intersect(&mesh.points, mesh.front[i], mesh.front[j]), "{name}: front triangles {i} and {j} meet");
            }
        }
    }
}

#[test]
fn box_initial_mesh_is_valid_and_marches_along_the_face_normals() {
    let (s, mesh) = build("box.gltf", 1e-3, 20);
    assert_no_fold("box", &mesh);
    assert_front_free_by_brute_force("box", &mesh);
    let facet_wedges: Vec<_> = mesh.cells.iter().filter(|c| c.source < s.triangles.len()).collect();
    assert_eq!(facet_wedges.len(), 12 * 21);
    for cell in facet_wedges {
        let wedge = &cell.corners;
        let n = surfaces_3d::face_normal(&s.points, s.triangles[cell.source]);
        for k in 0..3 {
            let side = surfaces_3d::sub(mesh.points[wedge[k + 3]], mesh.points[wedge[k]]);
            assert!(surfaces_3d::degrees_between(surfaces_3d::unit(side), n) < 1.0);
        }
    }
}

#[test]
fn ushape_initial_mesh_is_valid() {
    let (_, mesh) = build("ushape.stl", 1e-5, 45);
    assert_no_fold("ushape", &mesh);
    assert_front_free_by_brute_force("ushape", &mesh);
}

#[test]
fn spot_initial_mesh_is_valid() {
    let (_, mesh) = build("spot.obj", 1e-3, 20);
    assert_no_fold("spot", &mesh);
    assert_front_free_by_brute_force("spot", &mesh);
}

/// A fold that does not depend on the height (a box corner's direction turned into the body, so
/// its facets' wedges fold at every height) fails after a few halvings, not 60, with the usual
/// one-line reason naming the cell; a fold that halving removes is still halved away.
#[test]
fn a_fold_at_every_height_fails_early_naming_the_cell() {
    let s = surface("box.gltf");
    let normals = surface_normals(&s.points, &s.triangles, &FanOptions::default()).unwrap();
    let mut marching = MarchingSurface::from_normals(&s.points, &normals, vec![1; s.triangles.len()]);
    let copy = marching.facets[0][0];
    marching.normals[copy] = marching.normals[copy].map(|x| -x);
    let heights = LayerHeights::new(1e-3 * diagonal(&s.points), 1.15, 20, 1.0).unwrap();
    let start = Instant::now();
    let error = build_initial_mesh_3d(&marching, &[], &[], &InitialOptions3d::new(heights)).unwrap_err();
    eprintln!("{:?}: {}", start.elapsed(), error.message);
    assert!(!error.is_bad_input() && !error.message.contains('\n'), "{}", error.message);
    assert!(error.message.starts_with("no valid initial layer after 3 halvings"), "{}", error.message);
    assert!(error.message.contains("the wedge over wall cell 0 folds in layer 0") && error.message.contains("no halving removes it"), "{}", error.message);
    // The U-shape's one halving (a thick-layer fold at its concave corner) is unchanged.
    let (_, mesh) = build("ushape.stl", 1e-5, 45);
    assert!(mesh.halvings.len() == 1, "{:?}", mesh.halvings);
}
