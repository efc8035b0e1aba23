//! Determinism (issue 7): the same input and parameters give byte-identical output files at every
//! stage. The chain runs twice into two directories (IMR with limited iterations, one random
//! configuration) and every stage file, the iteration log and the quality report are compared
//! byte for byte. The second run uses a different rayon thread count, so a reduction whose order
//! depends on the scheduling would show.

mod support_random;

use std::path::{Path, PathBuf};
use std::process::Command;
use support_random::*;

/// Runs the chain with RAYON_NUM_THREADS = `threads`; returns every file it wrote.
fn run(input: &Path, dir: &Path, p: &ChainParams, threads: usize) -> Vec<PathBuf> {
    let p = ChainParams { threads: Some(threads), ..p.clone() };
    let mut files = run_chain(input, dir, &p).unwrap_or_else(|e| panic!("{}: {e}", input.display()));
    let json = dir.join("quality.json");
    let out = Command::new(env!("CARGO_BIN_EXE_bl-quality"))
        .arg(files.last().unwrap())
        .args(["--json", json.to_str().unwrap()])
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "bl-quality: {}", String::from_utf8_lossy(&out.stderr));
    files.push(json);
    // the .msh writer too
    let msh = dir.join("mesh.msh");
    let out = Command::new(env!("CARGO_BIN_EXE_bl-fill"))
        .arg(dir.join("retained.vtu"))
        .args(["-q", "-o", msh.to_str().unwrap()])
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "bl-fill .msh: {}", String::from_utf8_lossy(&out.stderr));
    files.push(msh);
    files
}

fn assert_identical_runs(input: &Path, p: &ChainParams) {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let first = run(input, a.path(), p, 2);
    let second = run(input, b.path(), p, 1);
    for (x, y) in first.iter().zip(&second) {
        let (bx, by) = (std::fs::read(x).unwrap(), std::fs::read(y).unwrap());
        let name = x.file_name().unwrap().to_string_lossy();
        assert!(!bx.is_empty(), "{name} is empty");
        if bx != by {
            let at = bx.iter().zip(&by).position(|(u, v)| u != v).unwrap_or(bx.len().min(by.len()));
            panic!("{}: {name} differs between two runs ({} vs {} bytes, first difference at byte {at})", input.display(), bx.len(), by.len());
        }
    }
}

#[test]
fn imr_is_byte_identical() {
    let input = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/2d/IMR.wrl");
    assert_identical_runs(&input, &ChainParams { first_height: 0.01, growth: 1.15, layers: 29, max_iterations: 20, threads: None });
}

#[test]
fn random_configuration_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("random.poly");
    std::fs::write(&input, to_poly(&generate(DETERMINISM_SEED))).unwrap();
    assert_identical_runs(&input, &ChainParams { first_height: 0.01, growth: 1.2, layers: 5, max_iterations: 15, threads: None });
}

/// A seed whose configuration meshes through every stage (tests/random_geometry.rs).
const DETERMINISM_SEED: u64 = 3;
