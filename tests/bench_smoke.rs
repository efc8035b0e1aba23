//! Smoke test of the benchmark's Gmsh side (pipelines/bench_gmsh.py, issue 6): Gmsh meshes the walls
//! of bl-normals' output and its mesh, converted to the blmesh data model, is scored by bl-quality
//! with layer figures — the harness, not its timings.

mod support;

use support::*;

#[test]
fn gmsh_mesh_of_sharp_is_scored_with_layer_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let normals = tmp.path().join("normals.vtu");
    let gmsh_vtu = tmp.path().join("gmsh.vtu");
    let report = tmp.path().join("gmsh.json");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    run_ok(
        env!("CARGO_BIN_EXE_bl-normals"),
        &["-q", &s(&case("2d/sharp.wrl")), "-o", &s(&normals)],
    );

    let layers = 6;
    let out = std::process::Command::new(python())
        .arg(repo().join("pipelines/bench_gmsh.py"))
        .args([s(&normals), s(&gmsh_vtu), "--json".into(), s(&report)])
        .args(["--layers", &layers.to_string(), "--first-height", "0.01", "--growth", "1.15"])
        .output()
        .expect("run bench_gmsh.py");
    assert!(out.status.success(), "bench_gmsh.py: {}", String::from_utf8_lossy(&out.stderr));
    let gmsh: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(gmsh["status"], "ok", "Gmsh failed on sharp: {gmsh}");
    assert!(num(&gmsh, "/fan_points") >= 1.0, "sharp has convex corners that get fans: {gmsh}");

    let q = quality(&gmsh_vtu, tmp.path());
    assert_eq!(num(&q, "/layers/requested_layers"), layers as f64);
    // Every real wall segment of bl-normals is one Gmsh wall edge (bl-quality counts real segments
    // in `segments`, the fan columns apart in `virtual_segments`).
    assert_eq!(num(&q, "/layers/segments"), num(&gmsh, "/wall_segments"));
    assert!(num(&q, "/layers/virtual_segments") >= num(&gmsh, "/fan_points"), "a fan column per fan point at least");
    // The walk found whole columns, never more than requested (it stops at the fill triangles).
    assert!(num(&q, "/layers/layers_reached/max") <= layers as f64, "{q}");
    assert!(num(&q, "/layers/layers_reached/mean") >= 0.9 * layers as f64, "{q}");
    // Gmsh's first layer has the requested height, so the walk attributed the right cells.
    let first = num(&q, "/layers/first_height_ratio/median");
    assert!((first - 1.0).abs() < 0.05, "first height / requested median {first}");
    assert!(num(&q, "/fill/cells") > 0.0);
}
