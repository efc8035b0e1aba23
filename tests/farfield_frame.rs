//! A generated far field costs O(log K): naca2412 through the whole 2D chain with
//! `bl-normals --farfield K` for K = 20, 100 and 500. The frame's pieces follow the fill's size
//! field (normals::farfield_spacing), so the frame has about as many lines at every K, and each
//! factor of 5 in K adds about the same number of fill triangles (an annulus of the graded fill
//! per factor), instead of the count growing with K.

mod support;

use blmesh::formats::{self, Format, Mesh, Region};
use std::path::Path;
use support::*;

fn read(path: &Path) -> Mesh {
    formats::read(&std::fs::read(path).unwrap(), Format::from_path(path).unwrap()).unwrap()
}

fn count(mesh: &Mesh, region: Region) -> usize {
    mesh.regions().unwrap().iter().filter(|r| **r == Some(region)).count()
}

/// (frame lines after bl-normals, fill triangles, fluid area) of naca2412 in a frame of K chords.
fn mesh_in_frame(k: f64, dir: &Path) -> (usize, usize, f64, f64) {
    let s = |name: &str| dir.join(format!("{name}.vtu")).to_str().unwrap().to_string();
    let input = case("2d/naca2412.dat");
    let k = k.to_string();
    let runs: [(&str, Vec<String>); 7] = [
        (env!("CARGO_BIN_EXE_bl-normals"), vec![input.to_str().unwrap().into(), "--farfield".into(), k, "-o".into(), s("normals")]),
        (
            env!("CARGO_BIN_EXE_bl-initial"),
            ["--first-height", "0.01", "--growth", "1.15", "--layers", "20"].iter().map(|a| a.to_string()).chain([s("normals"), "-o".into(), s("initial")]).collect(),
        ),
        (env!("CARGO_BIN_EXE_bl-target"), vec![s("initial"), "-o".into(), s("target")]),
        (env!("CARGO_BIN_EXE_bl-airmesh"), vec![s("target"), "-o".into(), s("airmesh")]),
        (env!("CARGO_BIN_EXE_bl-iterate"), vec![s("airmesh"), "-o".into(), s("iterated")]),
        (env!("CARGO_BIN_EXE_bl-retain"), vec![s("iterated"), "-o".into(), s("retained")]),
        (env!("CARGO_BIN_EXE_bl-fill"), vec![s("retained"), "-o".into(), s("mesh")]),
    ];
    for (bin, args) in &runs {
        let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
        args.push("-q");
        run_ok(bin, &args);
    }
    let normals = read(&dir.join("normals.vtu"));
    let mesh = read(&dir.join("mesh.vtu"));
    let area = support::mesh_checks::check_conforming(&mesh).unwrap();
    let fluid = support::mesh_checks::fluid_area(&normals);
    (count(&normals, Region::FarField), count(&mesh, Region::Fill), area, fluid)
}

#[test]
fn the_fill_grows_with_log_k() {
    let mut results = Vec::new();
    for k in [20.0, 100.0, 500.0] {
        let tmp = tempfile::tempdir().unwrap();
        let (frame, fill, area, fluid) = mesh_in_frame(k, tmp.path());
        assert!((area - fluid).abs() <= 1e-9 * fluid, "K = {k}: cells cover {area}, the fluid is {fluid}");
        results.push((k, frame, fill));
    }
    let [(_, f20, t20), (_, f100, t100), (_, f500, t500)] = results[..] else { unreachable!() };
    // the frame: about the same number of pieces at every K (today's rule had 4·⌈K⌉)
    assert!(f20.max(f100).max(f500) <= f20.min(f100).min(f500) + 8, "frame lines {f20}, {f100}, {f500}");
    assert!(f500 < 60, "{f500} frame lines at K = 500");
    // the fill: each factor of 5 in K adds about the same (the graded annulus), and K = 500 costs
    // at most 1.7 × K = 20 (it was 9×)
    let (first, second) = (t100 as f64 - t20 as f64, t500 as f64 - t100 as f64);
    assert!(first > 0.0 && second <= 1.25 * first, "fill triangles {t20}, {t100}, {t500}: not logarithmic in K");
    assert!(t500 as f64 <= 1.7 * t20 as f64, "fill triangles {t20} at K = 20, {t500} at K = 500");
}
