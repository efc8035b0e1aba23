//! The external-filler path of bl-fill (issue 5): `--export poly` → Shewchuk's Triangle (PyPI
//! `triangle`, pipelines/triangle_fill.py, -pYq20: no Steiner point on any segment) → `--import`,
//! on sharp.wrl. The merged mesh must be valid, with Triangle's 20° minimum angle.

mod support;

use support::*;

#[test]
fn triangle_fills_the_cavity_bl_fill_exports() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |name: &str| tmp.path().join(name).to_str().unwrap().to_string();
    let input = case("2d/sharp.wrl");
    run_ok(env!("CARGO_BIN_EXE_bl-normals"), &[input.to_str().unwrap(), "-q", "-o", &p("n.vtu")]);
    run_ok(
        env!("CARGO_BIN_EXE_bl-initial"),
        &[&p("n.vtu"), "-q", "--first-height", "0.01", "--growth", "1.15", "--layers", "42", "-o", &p("i.vtu")],
    );
    run_ok(env!("CARGO_BIN_EXE_bl-target"), &[&p("i.vtu"), "-q", "-o", &p("t.vtu")]);
    run_ok(env!("CARGO_BIN_EXE_bl-airmesh"), &[&p("t.vtu"), "-q", "-o", &p("a.vtu")]);
    run_ok(env!("CARGO_BIN_EXE_bl-iterate"), &[&p("a.vtu"), "-q", "-o", &p("it.vtu")]);
    run_ok(env!("CARGO_BIN_EXE_bl-retain"), &[&p("it.vtu"), "-q", "-o", &p("r.vtu")]);
    run_ok(env!("CARGO_BIN_EXE_bl-fill"), &[&p("r.vtu"), "-q", "--export", "poly", &p("cavity.poly")]);
    let out = std::process::Command::new(python())
        .arg(repo().join("pipelines/triangle_fill.py"))
        .args([p("cavity.poly"), p("cavity.1")])
        .output()
        .unwrap();
    assert!(out.status.success(), "triangle_fill.py: {}", String::from_utf8_lossy(&out.stderr));
    run_ok(
        env!("CARGO_BIN_EXE_bl-fill"),
        &[&p("r.vtu"), "-q", "--import", &p("cavity.1.node"), &p("cavity.1.ele"), "-o", &p("mesh.vtu")],
    );
    let mesh = tmp.path().join("mesh.vtu");
    check_stage_file(&mesh, "fill");
    let q = quality(&mesh, tmp.path());
    assert_eq!(num(&q, "/inverted/total"), 0.0);
    assert!(num(&q, "/fill/cells") > 100.0);
    assert!(num(&q, "/fill/min_angle_deg") >= 20.0, "Triangle's -q20 fill: {}", num(&q, "/fill/min_angle_deg"));
    assert_eq!(num(&q, "/layers/layers_reached/min"), 42.0);
}
