//! End to end on the real 2D cases: every stage binary in turn (files between them, as the
//! pipelines/Makefile runs them), each output validated by tests/check.py (pyvista) and measured
//! by bl-quality; the final mesh checked for conformity and for areas adding up.

mod support;

use blmesh::formats::{self, Format, Mesh};
use std::path::{Path, PathBuf};
use support::mesh_checks::{check_conforming, fluid_area};
use support::*;

struct Case {
    file: &'static str,
    /// `--layers` (None: from the wall spacing).
    layers: Option<usize>,
    /// The case's largest admissible max quad skewness after iterating (issue 4:
    /// max(0.85, (90 − φ/2)/90 + 0.03), φ = smallest fluid-side wall corner angle: IMR 23.1°,
    /// bunny 70.8°, crmhl 143°, twocube and sharp none below 180°).
    max_skewness: f64,
    /// Also mesh without splitting columns (bl-retain --split-ratio 0): it must hold the same
    /// invariants and be worse for the fill.
    compare_unsplit: bool,
}

struct Stages {
    dir: PathBuf,
}

impl Stages {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
    fn s(&self, name: &str) -> String {
        self.path(name).to_str().unwrap().to_string()
    }
}

fn read(path: &Path) -> Mesh {
    formats::read(&std::fs::read(path).unwrap(), Format::from_path(path).unwrap()).unwrap()
}

fn run_case(spec: &Case) {
    let input = case(spec.file);
    let case = spec;
    let tmp = tempfile::tempdir().unwrap();
    let st = Stages { dir: tmp.path().to_path_buf() };
    let inp = input.to_str().unwrap();

    run_ok(env!("CARGO_BIN_EXE_bl-normals"), &[inp, "-q", "-o", &st.s("normals.vtu")]);
    check_stage_file(&st.path("normals.vtu"), "normals");

    let layers = case.layers.map(|n| n.to_string());
    let mut args = vec![st.s("normals.vtu"), "-q".into(), "--first-height".into(), "0.01".into(), "--growth".into(), "1.15".into()];
    if let Some(n) = &layers {
        args.extend(["--layers".into(), n.clone()]);
    }
    args.extend(["-o".into(), st.s("initial.vtu")]);
    run_ok(env!("CARGO_BIN_EXE_bl-initial"), &args.iter().map(String::as_str).collect::<Vec<_>>());
    check_stage_file(&st.path("initial.vtu"), "initial");
    let q = quality(&st.path("initial.vtu"), tmp.path());
    assert_eq!(num(&q, "/inverted/total"), 0.0);

    run_ok(env!("CARGO_BIN_EXE_bl-target"), &[&st.s("initial.vtu"), "-q", "-o", &st.s("target.vtu")]);
    check_stage_file(&st.path("target.vtu"), "target");

    run_ok(env!("CARGO_BIN_EXE_bl-airmesh"), &[&st.s("target.vtu"), "-q", "-o", &st.s("airmesh.vtu")]);
    check_stage_file(&st.path("airmesh.vtu"), "airmesh");

    let log = st.s("iterate.csv");
    run_ok(env!("CARGO_BIN_EXE_bl-iterate"), &[&st.s("airmesh.vtu"), "-q", "-o", &st.s("iterated.vtu"), "--log", &log]);
    check_stage_file(&st.path("iterated.vtu"), "iterate");
    let q = quality(&st.path("iterated.vtu"), tmp.path());
    let iterated = read(&st.path("iterated.vtu"));
    let n = iterated.parameters["layers"] as f64;
    assert_eq!(num(&q, "/inverted/total"), 0.0, "inverted cells after iterating");
    assert_eq!(num(&q, "/layers/layers_reached/min"), n, "a segment lost layers");
    assert_eq!(num(&q, "/layers/layers_reached/max"), n);
    let skew = num(&q, "/skewness/quad/max");
    assert!(skew <= case.max_skewness, "{}: max quad skewness {skew} > {}", case.file, case.max_skewness);
    let p99 = num(&q, "/skewness/quad/p99");
    assert!(p99 <= 0.6, "{}: 99th percentile of quad skewness {p99} > 0.6", case.file);
    let thinnest = num(&q, "/layers/target_height_ratio/min");
    assert!(thinnest >= 0.3, "{}: a layer is {thinnest} of its target height (< 0.3)", case.file);
    // issue 4's height criteria against the room each segment has (A), and the first height
    assert!(num(&q, "/available_height/ratio/median") >= 0.95, "{}: median height / A {}", case.file, num(&q, "/available_height/ratio/median"));
    assert!(num(&q, "/available_height/ratio/p5") >= 0.7, "{}: 5th percentile height / A {}", case.file, num(&q, "/available_height/ratio/p5"));
    let within = num(&q, "/layers/first_height_ratio/within_10_percent");
    assert!(within >= 0.95, "{}: first height within 10% on {within}", case.file);
    // every iteration of the log kept every simplex positive
    let csv = std::fs::read_to_string(&log).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "non_positive").unwrap();
    assert!(csv.lines().skip(1).all(|l| l.split(',').nth(col) == Some("0")));
    // converged by the default criterion, not stopped at the default --max-iterations (1000)
    let iterations = csv.lines().count() - 1;
    assert!(iterations < 1000, "{}: not converged in {iterations} iterations", case.file);

    run_ok(env!("CARGO_BIN_EXE_bl-retain"), &[&st.s("iterated.vtu"), "-q", "-o", &st.s("retained.vtu")]);
    check_stage_file(&st.path("retained.vtu"), "retain");

    run_ok(env!("CARGO_BIN_EXE_bl-fill"), &[&st.s("retained.vtu"), "-q", "-o", &st.s("mesh.vtu")]);
    check_stage_file(&st.path("mesh.vtu"), "fill");
    let q = quality(&st.path("mesh.vtu"), tmp.path());
    assert_eq!(num(&q, "/inverted/total"), 0.0, "inverted cells in the final mesh");
    let mesh = read(&st.path("mesh.vtu"));
    let area = check_conforming(&mesh).unwrap_or_else(|e| panic!("{}: {e}", case.file));
    let normals = read(&st.path("normals.vtu"));
    let fluid = fluid_area(&normals);
    assert!((area - fluid).abs() <= 1e-9 * fluid, "{}: cells cover {area}, the fluid is {fluid}", case.file);

    // issue 5: fill angles >= 20° except at front vertices sharper than 40° on the fluid side
    let below = |q: &serde_json::Value| num(q, "/fill/below_20_deg") - num(q, "/fill/below_20_deg_exempt");
    assert_eq!(below(&q), 0.0, "{}: {} fill angles below 20° away from sharp front vertices", case.file, below(&q));

    if case.compare_unsplit {
        // without column splitting at narrow passages: still conforming, same area, nothing
        // inverted, every segment with all its layers, but fewer segments and worse fill angles
        let args = [st.s("iterated.vtu"), "-q".into(), "--split-ratio".into(), "0".into(), "-o".into(), st.s("unsplit.vtu")];
        run_ok(env!("CARGO_BIN_EXE_bl-retain"), &args.iter().map(String::as_str).collect::<Vec<_>>());
        check_stage_file(&st.path("unsplit.vtu"), "retain");
        run_ok(env!("CARGO_BIN_EXE_bl-fill"), &[&st.s("unsplit.vtu"), "-q", "-o", &st.s("mesh-unsplit.vtu")]);
        check_stage_file(&st.path("mesh-unsplit.vtu"), "fill");
        let unsplit = quality(&st.path("mesh-unsplit.vtu"), tmp.path());
        assert_eq!(num(&unsplit, "/inverted/total"), 0.0);
        assert_eq!(num(&unsplit, "/layers/layers_reached/min"), n);
        assert!(num(&unsplit, "/layers/segments") < num(&q, "/layers/segments"), "nothing was split");
        assert!(below(&unsplit) > below(&q), "unsplit: {} fill angles below 20°, split {}", below(&unsplit), below(&q));
        let mesh = read(&st.path("mesh-unsplit.vtu"));
        let area = check_conforming(&mesh).unwrap_or_else(|e| panic!("{} unsplit: {e}", case.file));
        assert!((area - fluid).abs() <= 1e-9 * fluid, "{} unsplit: cells cover {area}, the fluid is {fluid}", case.file);
    }
}

#[test]
fn imr() {
    run_case(&Case { file: "2d/IMR.wrl", layers: Some(29), max_skewness: 0.90, compare_unsplit: false });
}

#[test]
fn crmhl() {
    run_case(&Case { file: "2d/crmhl.wrl", layers: Some(18), max_skewness: 0.85, compare_unsplit: true });
}

#[test]
fn twocube() {
    run_case(&Case { file: "2d/twocube.wrl", layers: Some(41), max_skewness: 0.85, compare_unsplit: false });
}

#[test]
fn sharp() {
    run_case(&Case { file: "2d/sharp.wrl", layers: Some(42), max_skewness: 0.85, compare_unsplit: false });
}

#[test]
fn bunny() {
    run_case(&Case { file: "2d/bunny.wrl", layers: None, max_skewness: 0.85, compare_unsplit: false });
}
