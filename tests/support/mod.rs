//! Helpers shared by the end-to-end tests: run a stage binary, validate its output with the
//! independent pyvista checker (tests/check.py), read bl-quality's JSON.
#![allow(dead_code)]

pub mod mesh_checks;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn case(name: &str) -> PathBuf {
    repo().join("tests/data").join(name)
}

/// The Python that has pyvista and gmsh: $BLMESH_PYTHON (set by scripts/test) or .venv.
pub fn python() -> PathBuf {
    let p = std::env::var_os("BLMESH_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv/bin/python"));
    assert!(
        p.exists(),
        "no Python with pyvista at {}: run scripts/setup-python.sh",
        p.display()
    );
    p
}

/// Runs `bin` (a stage's executable path) with `args`; returns its output.
pub fn run(bin: &str, args: &[&str]) -> Output {
    Command::new(bin)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {bin}: {e}"))
}

/// Runs a stage that must succeed; panics with its stderr otherwise.
pub fn run_ok(bin: &str, args: &[&str]) -> Output {
    let out = run(bin, args);
    assert!(
        out.status.success(),
        "{} {:?} failed ({}): {}",
        bin,
        args,
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// tests/check.py on a stage file: loads with pyvista, no inverted/degenerate cell, the stage's
/// arrays present.
pub fn check_stage_file(file: &Path, stage: &str) {
    let out = Command::new(python())
        .arg(repo().join("tests/check.py"))
        .arg(file)
        .args(["--stage", stage])
        .output()
        .expect("run tests/check.py");
    assert!(
        out.status.success(),
        "check.py {} --stage {stage}: {}{}",
        file.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// bl-quality --json on `file`, parsed.
pub fn quality(file: &Path, dir: &Path) -> serde_json::Value {
    let json = dir.join(format!(
        "{}.quality.json",
        file.file_stem().unwrap().to_string_lossy()
    ));
    run_ok(
        env!("CARGO_BIN_EXE_bl-quality"),
        &[file.to_str().unwrap(), "--json", json.to_str().unwrap()],
    );
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

/// A JSON number at a /-separated path (panics with the path when absent).
pub fn num(v: &serde_json::Value, path: &str) -> f64 {
    v.pointer(path)
        .and_then(|x| x.as_f64())
        .unwrap_or_else(|| panic!("no number at {path} in {v}"))
}
