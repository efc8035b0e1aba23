//! Scale invariance of the 2D chain: the same case with its coordinates and every length
//! parameter multiplied by s gives the same mesh multiplied by s. Every stage binary runs in turn
//! (files between them, as pipelines/Makefile runs them) on the case at s = 1 and at s.
//!
//! For s = 2^13 and 2^-13, which scale every double exactly, each stage's output must be the
//! unit one scaled: the same cells and cell/point arrays, the coordinates and the length arrays
//! (target heights and widths, the first and initial heights) equal bit for bit after dividing by
//! s. For s = 1e4 and 1e-4 (rounded once in the input) the final meshes must have the same cell
//! counts and bl-quality figures to 4 digits.

mod support;

use blmesh::formats::{self, Array, Format, Mesh};
use std::path::{Path, PathBuf};
use support::*;

/// A 2D case as pipelines/Makefile runs it.
struct Case {
    file: &'static str,
    layers: usize,
    normals_flags: &'static [&'static str],
}

const IMR: Case = Case { file: "2d/IMR.wrl", layers: 29, normals_flags: &[] };
const NACA: Case = Case { file: "2d/naca2412.dat", layers: 20, normals_flags: &["--farfield", "20"] };

const FIRST_HEIGHT: f64 = 0.01;
const STAGES: [&str; 7] = ["normals", "initial", "target", "airmesh", "iterated", "retained", "mesh"];

/// Cell and point arrays and parameters that are lengths (scale with s); all others are
/// dimensionless or integers and must not change.
const LENGTH_ARRAYS: [&str; 2] = ["target_height", "target_width"];
const LENGTH_PARAMETERS: [&str; 2] = ["first_height", "initial_height"];

/// The case's input file with every coordinate multiplied by `s` (written in Rust's shortest
/// round-trip form, so a power of two scales the parsed doubles exactly).
fn scaled_input(case: &Case, s: f64, dir: &Path) -> PathBuf {
    let source = support::case(case.file);
    let text = std::fs::read_to_string(&source).unwrap();
    let scale = |token: &str| -> Option<String> { token.parse::<f64>().ok().map(|v| format!("{:e}", v * s)) };
    let out: String = if case.file.ends_with(".dat") {
        // the title line, then "x y" rows
        text.lines()
            .enumerate()
            .map(|(i, line)| {
                let tokens: Vec<&str> = line.split_whitespace().collect();
                let numbers: Option<Vec<String>> = tokens.iter().map(|t| scale(t)).collect();
                match numbers {
                    Some(n) if i > 0 && n.len() == 2 => n.join(" "),
                    _ => line.to_string(),
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    } else {
        // VRML: the numbers of the `point [ ... ]` blocks
        let mut in_points = false;
        let mut lines = Vec::new();
        for line in text.lines() {
            if line.contains("point [") {
                in_points = true;
                lines.push(line.to_string());
                continue;
            }
            if in_points && line.contains(']') {
                in_points = false;
            }
            if in_points {
                let trailing_comma = line.trim_end().ends_with(',');
                let numbers: Vec<String> =
                    line.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty()).map(|t| scale(t).unwrap()).collect();
                lines.push(format!("{}{}", numbers.join(" "), if trailing_comma { "," } else { "" }));
            } else {
                lines.push(line.to_string());
            }
        }
        lines.join("\n")
    };
    let name = Path::new(case.file).file_name().unwrap();
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    path
}

/// Runs every 2D stage on `input` with the first height `first_height`; returns each stage's
/// output file in `STAGES` order.
fn run_chain(case: &Case, input: &Path, first_height: f64, dir: &Path) -> Vec<PathBuf> {
    let out = |name: &str| dir.join(format!("{name}.vtu"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let mut normals = vec![s(input), "-q".into(), "-o".into(), s(&out("normals"))];
    normals.extend(case.normals_flags.iter().map(|f| f.to_string()));
    let first = format!("{first_height:e}");
    let layers = case.layers.to_string();
    let initial = [s(&out("normals")), "-q".into(), "--first-height".into(), first, "--growth".into(), "1.15".into(), "--layers".into(), layers, "-o".into(), s(&out("initial"))];
    let runs: Vec<(&str, Vec<String>)> = vec![
        (env!("CARGO_BIN_EXE_bl-normals"), normals),
        (env!("CARGO_BIN_EXE_bl-initial"), initial.to_vec()),
        (env!("CARGO_BIN_EXE_bl-target"), vec![s(&out("initial")), "-q".into(), "-o".into(), s(&out("target"))]),
        (env!("CARGO_BIN_EXE_bl-airmesh"), vec![s(&out("target")), "-q".into(), "-o".into(), s(&out("airmesh"))]),
        (env!("CARGO_BIN_EXE_bl-iterate"), vec![s(&out("airmesh")), "-q".into(), "-o".into(), s(&out("iterated"))]),
        (env!("CARGO_BIN_EXE_bl-retain"), vec![s(&out("iterated")), "-q".into(), "-o".into(), s(&out("retained"))]),
        (env!("CARGO_BIN_EXE_bl-fill"), vec![s(&out("retained")), "-q".into(), "-o".into(), s(&out("mesh"))]),
    ];
    for (bin, args) in &runs {
        run_ok(bin, &args.iter().map(String::as_str).collect::<Vec<_>>());
    }
    STAGES.iter().map(|name| out(name)).collect()
}

fn read(path: &Path) -> Mesh {
    formats::read(&std::fs::read(path).unwrap(), Format::from_path(path).unwrap()).unwrap()
}

/// `scaled` is `unit` multiplied by the power of two `s`, bit for bit; the first difference.
fn exactly_scaled(unit: &Mesh, scaled: &Mesh, s: f64) -> Result<(), String> {
    if unit.cell_types != scaled.cell_types || unit.offsets != scaled.offsets || unit.connectivity != scaled.connectivity {
        return Err(format!("different cells: {} vs {}", unit.cell_count(), scaled.cell_count()));
    }
    if unit.points.len() != scaled.points.len() {
        return Err(format!("{} vs {} points", unit.points.len(), scaled.points.len()));
    }
    let differing = (0..unit.points.len()).filter(|&i| unit.points[i].map(|x| x * s) != scaled.points[i]).count();
    if let Some(i) = (0..unit.points.len()).find(|&i| unit.points[i].map(|x| x * s) != scaled.points[i]) {
        return Err(format!(
            "{differing} of {} points differ, first point {i}: {:?} × s vs {:?}",
            unit.points.len(),
            unit.points[i],
            scaled.points[i].map(|x| x / s)
        ));
    }
    let arrays = |u: &std::collections::BTreeMap<String, Array>, v: &std::collections::BTreeMap<String, Array>, kind: &str| {
        if u.keys().ne(v.keys()) {
            return Err(format!("{kind} arrays {:?} vs {:?}", u.keys().collect::<Vec<_>>(), v.keys().collect::<Vec<_>>()));
        }
        for (name, a) in u {
            let factor = if LENGTH_ARRAYS.contains(&name.as_str()) { s } else { 1.0 };
            let same = match (a, &v[name]) {
                (Array::Int { components: c, values: x }, Array::Int { components: d, values: y }) => c == d && x == y,
                (Array::Float { components: c, values: x }, Array::Float { components: d, values: y }) => {
                    c == d && x.len() == y.len() && x.iter().zip(y).all(|(p, q)| (p * factor).to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()))
                }
                _ => false,
            };
            if !same {
                return Err(format!("{kind} array {name} differs"));
            }
        }
        Ok(())
    };
    arrays(&unit.cell_data, &scaled.cell_data, "cell")?;
    arrays(&unit.point_data, &scaled.point_data, "point")?;
    for (key, value) in &unit.parameters {
        let factor = if LENGTH_PARAMETERS.contains(&key.as_str()) { s } else { 1.0 };
        if scaled.parameters.get(key).map(|v| v.to_bits()) != Some((value * factor).to_bits()) {
            return Err(format!("parameter {key}: {value} × {factor} vs {:?}", scaled.parameters.get(key)));
        }
    }
    Ok(())
}

/// Runs the case at 1 and at the power of two `s`; every stage's output must scale exactly.
fn check_exact(case: &Case, s: f64) {
    let unit_dir = tempfile::tempdir().unwrap();
    let scaled_dir = tempfile::tempdir().unwrap();
    let unit = run_chain(case, &support::case(case.file), FIRST_HEIGHT, unit_dir.path());
    let input = scaled_input(case, s, scaled_dir.path());
    let scaled = run_chain(case, &input, FIRST_HEIGHT * s, scaled_dir.path());
    for (k, stage) in STAGES.iter().enumerate() {
        if let Err(e) = exactly_scaled(&read(&unit[k]), &read(&scaled[k]), s) {
            panic!("{} scaled by {s}: {stage} output is not the unit one scaled: {e}", case.file);
        }
    }
}

/// bl-quality's figures of `file`: every number of the report with its path.
fn quality_figures(file: &Path, dir: &Path) -> Vec<(String, f64)> {
    fn walk(v: &serde_json::Value, path: String, out: &mut Vec<(String, f64)>) {
        match v {
            serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| walk(x, format!("{path}/{k}"), out)),
            serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| walk(x, format!("{path}/{i}"), out)),
            serde_json::Value::Number(n) => out.push((path, n.as_f64().unwrap())),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(&quality(file, dir), String::new(), &mut out);
    out
}

/// Report figures that are lengths (or positions): compared after dividing by s.
fn is_length(path: &str) -> bool {
    ["/ideal_total_height", "_at/", "/narrowest_passage/distance", "/narrowest_passage/between/"].iter().any(|k| path.contains(k))
}

/// Report figures that are not about the mesh's quality: which cells are where (indices).
fn is_index(path: &str) -> bool {
    path.contains("/first_cells/") || path.contains("/narrowest_passage/cells/")
}

/// Runs the case at 1 and at `s` (not a power of two): the final meshes have the same cell counts
/// and the same quality figures to 4 digits.
fn check_rounded(case: &Case, s: f64) {
    let unit_dir = tempfile::tempdir().unwrap();
    let scaled_dir = tempfile::tempdir().unwrap();
    let unit = run_chain(case, &support::case(case.file), FIRST_HEIGHT, unit_dir.path());
    let input = scaled_input(case, s, scaled_dir.path());
    let scaled = run_chain(case, &input, FIRST_HEIGHT * s, scaled_dir.path());
    for k in 0..STAGES.len() {
        let (u, v) = (read(&unit[k]), read(&scaled[k]));
        assert_eq!(u.cell_types, v.cell_types, "{} × {s}: {} cells differ", case.file, STAGES[k]);
        assert_eq!(u.points.len(), v.points.len(), "{} × {s}: {} points differ", case.file, STAGES[k]);
    }
    let (u, v) = (quality_figures(unit.last().unwrap(), unit_dir.path()), quality_figures(scaled.last().unwrap(), scaled_dir.path()));
    assert_eq!(u.iter().map(|f| &f.0).collect::<Vec<_>>(), v.iter().map(|f| &f.0).collect::<Vec<_>>());
    let mut wrong = Vec::new();
    for ((path, a), (_, b)) in u.iter().zip(&v) {
        if is_index(path) {
            continue;
        }
        let b = if is_length(path) { b / s } else { *b };
        // 4 digits: relative to the figure, or to 1 for figures in [0, 1] near zero (a skewness
        // of 1e-16 is round-off either way)
        if (a - b).abs() > 1e-4 * a.abs().max(b.abs()).max(1.0) {
            wrong.push(format!("{path}: {a} vs {b}"));
        }
    }
    assert!(wrong.is_empty(), "{} × {s}: quality figures differ:\n{}", case.file, wrong.join("\n"));
}

#[test]
fn imr_scaled_by_powers_of_two_is_the_same_mesh() {
    check_exact(&IMR, 8192.0);
    check_exact(&IMR, 1.0 / 8192.0);
}

#[test]
fn naca2412_scaled_by_powers_of_two_is_the_same_mesh() {
    check_exact(&NACA, 8192.0);
    check_exact(&NACA, 1.0 / 8192.0);
}

#[test]
fn imr_scaled_by_powers_of_ten_has_the_same_counts_and_quality() {
    check_rounded(&IMR, 1e4);
    check_rounded(&IMR, 1e-4);
}

#[test]
fn naca2412_scaled_by_powers_of_ten_has_the_same_counts_and_quality() {
    check_rounded(&NACA, 1e4);
    check_rounded(&NACA, 1e-4);
}
