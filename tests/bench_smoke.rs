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
        .args([
            "--layers",
            &layers.to_string(),
            "--first-height",
            "0.01",
            "--growth",
            "1.15",
        ])
        .output()
        .expect("run bench_gmsh.py");
    assert!(
        out.status.success(),
        "bench_gmsh.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let gmsh: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(gmsh["status"], "ok", "Gmsh failed on sharp: {gmsh}");
    assert!(
        num(&gmsh, "/fan_points") >= 1.0,
        "sharp has convex corners that get fans: {gmsh}"
    );

    let q = quality(&gmsh_vtu, tmp.path());
    assert_eq!(num(&q, "/layers/requested_layers"), layers as f64);
    // Every real wall segment of bl-normals is one Gmsh wall edge (bl-quality counts real segments
    // in `segments`, the fan columns apart in `virtual_segments`).
    assert_eq!(num(&q, "/layers/segments"), num(&gmsh, "/wall_segments"));
    assert!(
        num(&q, "/layers/virtual_segments") >= num(&gmsh, "/fan_points"),
        "a fan column per fan point at least"
    );
    // The walk found whole columns, never more than requested (it stops at the fill triangles).
    assert!(
        num(&q, "/layers/layers_reached/max") <= layers as f64,
        "{q}"
    );
    assert!(
        num(&q, "/layers/layers_reached/mean") >= 0.9 * layers as f64,
        "{q}"
    );
    // Gmsh's first layer has the requested height, so the walk attributed the right cells.
    let first = num(&q, "/layers/first_height_ratio/median");
    assert!(
        (first - 1.0).abs() < 0.05,
        "first height / requested median {first}"
    );
    assert!(num(&q, "/fill/cells") > 0.0);
}

/// The whole benchmark command on one case (no scaling study, one run): it writes the generated
/// table and the raw JSON, with both meshers scored and the iteration split read from bl-iterate's log.
#[test]
fn bench_driver_writes_results_for_one_case() {
    let tmp = tempfile::tempdir().unwrap();
    let results = tmp.path().join("results");
    let out = std::process::Command::new(python())
        .arg(repo().join("pipelines/bench_driver.py"))
        .args([
            "--python",
            python().to_str().unwrap(),
            "--cases",
            "sharp",
            "--no-scaling",
            "--repeats",
            "1",
        ])
        .args([
            "--work",
            tmp.path().join("work").to_str().unwrap(),
            "--results",
            results.to_str().unwrap(),
        ])
        .output()
        .expect("run bench_driver.py");
    assert!(
        out.status.success(),
        "bench_driver.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("sharp: blmesh/Gmsh total time"),
        "the ratios are printed: {stdout}"
    );

    let raw: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("results.json")).unwrap())
            .unwrap();
    let case = &raw["cases"][0];
    assert_eq!(case["name"], "sharp");
    assert_eq!(case["blmesh"]["status"], "ok");
    assert_eq!(case["gmsh"]["status"], "ok");
    assert_eq!(num(case, "/blmesh/quality/inverted"), 0.0);
    assert_eq!(num(case, "/blmesh/quality/layers_min"), 42.0);
    // One iteration is at least its factorisation + solve; the log has one row per iteration.
    assert!(num(case, "/blmesh/iteration/ratio_to_factorization_solve") >= 1.0);
    assert!(num(case, "/blmesh/iteration/iterations") >= 1.0);
    let stages: f64 = [
        "normals", "initial", "target", "airmesh", "iterate", "retain", "fill",
    ]
    .iter()
    .map(|s| num(case, &format!("/blmesh/stages/{s}/seconds")))
    .sum();
    assert!((stages - num(case, "/blmesh/seconds_total")).abs() < 1e-9);
    assert!(num(case, "/blmesh/peak_mib") > 0.0 && num(case, "/gmsh/process/peak_mib") > 0.0);

    let md = std::fs::read_to_string(results.join("RESULTS.md")).unwrap();
    for heading in [
        "## Machine",
        "## Quality",
        "## Wall time and memory",
        "## bl-iterate per-iteration split",
    ] {
        assert!(md.contains(heading), "RESULTS.md lacks {heading}");
    }
    assert!(md.contains("| sharp | blmesh | ok |") && md.contains("| sharp | gmsh | ok |"));
}

/// The scaling study's fitted exponent: least squares on log–log recovers a power law exactly and
/// fits the best slope through noisy points.
#[test]
fn scaling_exponent_is_the_log_log_least_squares_slope() {
    let script = "import sys; sys.path.insert(0, sys.argv[1]); from bench_driver import least_squares_slope as f; \
                  print(f([1e3, 2e3, 4e3, 8e3], [0.5 * x**1.5 for x in [1e3, 2e3, 4e3, 8e3]])); \
                  print(f([1, 2, 4, 8], [1, 2.2, 3.8, 8.4]))";
    let out = std::process::Command::new(python())
        .args(["-c", script, repo().join("pipelines").to_str().unwrap()])
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let values: Vec<f64> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    assert!(
        (values[0] - 1.5).abs() < 1e-12,
        "exact power law: {}",
        values[0]
    );
    // log2 of (1, 2.2, 3.8, 8.4) against (0, 1, 2, 3): slope by hand.
    let ly: Vec<f64> = [1.0f64, 2.2, 3.8, 8.4].iter().map(|v| v.log2()).collect();
    let mean_y = ly.iter().sum::<f64>() / 4.0;
    let expected = [0.0, 1.0, 2.0, 3.0]
        .iter()
        .zip(&ly)
        .map(|(x, y)| (x - 1.5) * (y - mean_y))
        .sum::<f64>()
        / 5.0;
    assert!(
        (values[1] - expected).abs() < 1e-12,
        "{} vs {expected}",
        values[1]
    );
}

/// The benchmark's 3D path on the box (pipelines/bench_3d.py through `bench_driver.py --3d`, no size
/// study): blmesh's chain and Gmsh's extrusion and plugin on the same 12 wall facets, both scored by
/// bl-quality; the 3D section of RESULTS.md is generated.
#[test]
fn bench_driver_3d_box_scores_both_meshers() {
    let tmp = tempfile::tempdir().unwrap();
    let results = tmp.path().join("results");
    let out = std::process::Command::new(python())
        .arg(repo().join("pipelines/bench_driver.py"))
        .args(["--python", python().to_str().unwrap(), "--3d", "--cases", "box", "--no-scaling"])
        .args([
            "--work",
            tmp.path().join("work").to_str().unwrap(),
            "--results",
            results.to_str().unwrap(),
        ])
        .output()
        .expect("run bench_driver.py --3d");
    assert!(
        out.status.success(),
        "bench_driver.py --3d: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let raw: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("results.json")).unwrap())
            .unwrap();
    let case = &raw["cases_3d"][0];
    assert_eq!(case["name"], "box");
    assert_eq!(case["blmesh"]["status"], "ok", "{}", case["blmesh"]);
    assert_eq!(num(case, "/blmesh/quality/inverted"), 0.0);
    assert_eq!(num(case, "/blmesh/quality/layers_min"), 20.0);
    assert!(num(case, "/blmesh/iteration/iterations") >= 1.0);
    assert!(num(case, "/blmesh/peak_mib") > 0.0);

    let gmsh = case["gmsh"].as_array().unwrap();
    let extrude = gmsh.iter().find(|g| g["method"] == "extrude").unwrap();
    assert_eq!(extrude["status"], "ok", "{extrude}");
    assert_eq!(extrude["fill_ok"], true);
    // The box has 12 wall facets: Gmsh's 20 prisms on each are all found by the walk from the wall,
    // and bl-quality counts them per facet.
    assert_eq!(num(extrude, "/wall_facets"), 12.0);
    assert_eq!(num(extrude, "/layer_cells"), 240.0);
    assert_eq!(num(extrude, "/quality/segments"), 12.0);
    assert_eq!(num(extrude, "/quality/layers_min"), 20.0);
    assert_eq!(num(extrude, "/quality/inverted"), 0.0);
    assert_eq!(
        num(extrude, "/quality/cells_by_type/wedge"),
        num(extrude, "/prisms")
    );
    // Plugin(BoundaryLayer) of Gmsh 4.15 meshes the volume but makes no prism in 3D.
    let plugin = gmsh.iter().find(|g| g["method"] == "plugin").unwrap();
    assert_eq!(plugin["status"], "ok", "{plugin}");
    assert_eq!(num(plugin, "/prisms"), 0.0);

    let md = std::fs::read_to_string(results.join("RESULTS.md")).unwrap();
    assert!(md.contains("## 3D: blmesh against Gmsh"));
    assert!(md.contains("| box | blmesh | ok | ok |") && md.contains("| box | Gmsh extrude, N = 20 | ok | ok |"));
}

/// The 3D size study's refinement: every triangle split into 4 with shared midpoints, so the
/// surface stays closed (every edge in two triangles) with 4× the triangles.
#[test]
fn obj_refinement_quadruples_and_stays_closed() {
    let tmp = tempfile::tempdir().unwrap();
    let script = "import sys, collections; sys.path.insert(0, sys.argv[1]); from bench_3d import refine_obj; \
                  n = refine_obj(sys.argv[2], sys.argv[3], 1); \
                  f = [l.split()[1:] for l in open(sys.argv[3]) if l.startswith('f ')]; \
                  e = collections.Counter(frozenset(p) for t in f for p in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))); \
                  print(n, len(f), set(e.values()))";
    let out = std::process::Command::new(python())
        .args([
            "-c",
            script,
            repo().join("pipelines").to_str().unwrap(),
            case("3d/spot.obj").to_str().unwrap(),
            tmp.path().join("spot4.obj").to_str().unwrap(),
        ])
        .output()
        .expect("run python");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "23424 23424 {2}");
}
