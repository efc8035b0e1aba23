//! Stable stand-in for the cargo-fuzz targets (issue 7): every file of fuzz/corpus/read_X plus
//! deterministically mutated versions of them (fuzz/src/lib.rs `mutate`: bit flips, truncations,
//! insertions, splices) through the same checks as the fuzz targets (`check_bytes`: the reader,
//! `Mesh::validate`, `orient_walls`, a .vtu round trip), which must never panic.
//!
//! `BLMESH_FUZZ_ITERATIONS` (default 2000) mutated inputs per format, `BLMESH_FUZZ_SEED` picks
//! the stream. A crashing input is written to target/fuzz_smoke_crashes/ and named in the failure.

#[path = "../fuzz/src/lib.rs"]
mod fuzz_harness;

use blmesh_formats::Format;
use fuzz_harness::{check_bytes, mutate, Rng};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files.iter().map(|f| std::fs::read(f).unwrap()).collect()
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn smoke(target: &str, format: Format) {
    let seeds = corpus(target);
    assert!(!seeds.is_empty(), "empty corpus for {target}");
    let iterations = env_u64("BLMESH_FUZZ_ITERATIONS", 2000);
    let mut rng = Rng(env_u64("BLMESH_FUZZ_SEED", 7) ^ target.len() as u64 ^ (format as u64) << 32);
    let mut crashes = Vec::new();
    let inputs = seeds.iter().cloned().chain((0..iterations).map(|_| {
        let a = &seeds[rng.below(seeds.len())];
        let b = &seeds[rng.below(seeds.len())];
        mutate(a, b, &mut rng)
    }));
    for (k, input) in inputs.enumerate() {
        if let Err(panic) = catch_unwind(AssertUnwindSafe(|| check_bytes(&input, format))) {
            let what = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
            let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fuzz_smoke_crashes");
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("{target}-{k}"));
            std::fs::write(&file, &input).unwrap();
            crashes.push(format!("{}: {what}", file.display()));
        }
    }
    assert!(crashes.is_empty(), "{target}: {} inputs panicked:\n{}", crashes.len(), crashes.join("\n"));
}

#[test]
fn fuzz_smoke_wrl() {
    smoke("read_wrl", Format::Wrl);
}
#[test]
fn fuzz_smoke_poly() {
    smoke("read_poly", Format::Poly);
}
#[test]
fn fuzz_smoke_dat() {
    smoke("read_dat", Format::Dat);
}
#[test]
fn fuzz_smoke_stl() {
    smoke("read_stl", Format::Stl);
}
#[test]
fn fuzz_smoke_obj() {
    smoke("read_obj", Format::Obj);
}
#[test]
fn fuzz_smoke_gltf() {
    smoke("read_gltf", Format::Gltf);
}
#[test]
fn fuzz_smoke_glb() {
    smoke("read_glb", Format::Glb);
}
#[test]
fn fuzz_smoke_vtu() {
    smoke("read_vtu", Format::Vtu);
}
#[test]
fn fuzz_smoke_vtk() {
    smoke("read_vtk", Format::Vtk);
}

/// Inputs the fuzzers crashed on whose bug was not in a reader (they read fine, so they are not in
/// the bad-input corpus): fuzz/regressions/, format by extension, through the same checks.
#[test]
fn fuzz_regressions() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let format = Format::from_path(&path).unwrap_or_else(|| panic!("{}: unknown extension", path.display()));
        let bytes = std::fs::read(&path).unwrap();
        if catch_unwind(AssertUnwindSafe(|| check_bytes(&bytes, format))).is_err() {
            panic!("{} panics again", path.display());
        }
        count += 1;
    }
    assert!(count >= 1);
}
