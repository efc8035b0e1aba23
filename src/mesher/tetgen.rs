//! Constrained tetrahedralisation of a piecewise linear complex by Hang Si's TetGen 1.5
//! (https://wias-berlin.de/software/tetgen/1.5/doc/manual/; H. Si, "TetGen, a Delaunay-based
//! quality tetrahedral mesh generator", ACM TOMS 41(2), 2015), run as the separate `tetgen`
//! program in a temporary folder: blmesh never links it (TetGen is AGPL), it writes the `.smesh`
//! (`blmesh_formats::tetgen_io`), runs the program and reads the `.node` / `.ele` back.
//!
//! Always with `-p` (a PLC), `-Y` (every boundary facet kept whole: no Steiner point on it, so the
//! facets are faces of the result), `-z` (0-based numbering), `-Q` (quiet) and `-F` (no `.face` /
//! `.edge` output, never read); `-A` when regions are given, `-a` (without a number) when one of
//! them has a volume bound, `-m` with sizes (written as the `.mtr` beside the `.smesh`), then
//! `-q`, `-a` and the extra switches of [`TetgenOptions`].
//!
//! What comes back is checked: the input points first, bit for bit unchanged and in order (TetGen
//! writes `%.17g`, and blmesh the shortest round-trip decimal, so they are exact), every index in
//! range, every tet strictly positive by the exact orient3d. TetGen 1.5 (Debian's 1.5.0) writes
//! its tets positive by formats/SPEC.md §3a, det(1−0, 2−0, 3−0) > 0 (measured on a cube and on
//! the bundled 3D fronts: every tet); a negative one would be re-ordered (corners 0 and 1 swapped),
//! a flat one is an error.

use crate::error::StageError;
use crate::geometry::vec3::orient;
pub use crate::formats::tetgen_io::TetgenRegion;
use crate::formats::tetgen_io::{read_ele, read_node, write_mtr, write_smesh};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The complex to tetrahedralise.
pub struct TetgenInput<'a> {
    pub points: &'a [[f64; 3]],
    /// Boundary polygons (triangles here), 0-based into `points`.
    pub facets: &'a [Vec<usize>],
    /// One boundary marker per facet.
    pub facet_markers: &'a [i32],
    pub holes: &'a [[f64; 3]],
    pub regions: &'a [TetgenRegion],
    /// Target edge length per input point (`-m` with a `.mtr`).
    pub sizes: Option<&'a [f64]>,
}

/// How to run TetGen.
#[derive(Clone, Debug, PartialEq)]
pub struct TetgenOptions {
    /// The program (`--tetgen PATH`); "tetgen" is looked up on PATH.
    pub program: PathBuf,
    /// `-q`: radius-edge ratio bound (None: no `-q`).
    pub quality: Option<f64>,
    /// `-a`: maximum tet volume.
    pub max_volume: Option<f64>,
    /// Appended after the other switches, split at whitespace (e.g. from `--tetgen-switches`);
    /// each word is one switch group, a leading `-` is added where missing.
    pub extra_switches: String,
}

impl Default for TetgenOptions {
    fn default() -> Self {
        TetgenOptions { program: PathBuf::from("tetgen"), quality: None, max_volume: None, extra_switches: String::new() }
    }
}

/// The tetrahedralisation.
#[derive(Clone, Debug, PartialEq)]
pub struct TetgenOutput {
    /// The input points first, unchanged and in order, then TetGen's added points.
    pub points: Vec<[f64; 3]>,
    /// Positive by formats/SPEC.md §3a (det(1−0, 2−0, 3−0) > 0).
    pub tets: Vec<[usize; 4]>,
    /// The region attribute of every tet (with regions, `-A`).
    pub region_attributes: Option<Vec<f64>>,
}

/// A fresh folder under the system's temporary folder, removed with everything in it on drop.
struct ScratchDir(PathBuf);

impl ScratchDir {
    fn new() -> Result<ScratchDir, StageError> {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let base = std::env::temp_dir();
        loop {
            let n = NEXT.fetch_add(1, Ordering::Relaxed);
            let dir = base.join(format!("blmesh-tetgen-{}-{n}", std::process::id()));
            match std::fs::create_dir(&dir) {
                Ok(()) => return Ok(ScratchDir(dir)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(StageError::failed(format!("cannot create a temporary folder in {}: {e}", base.display())))
                }
            }
        }
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The switches for `input` and `options`, without the file name.
fn switches(input: &TetgenInput, options: &TetgenOptions, quiet: bool) -> Vec<String> {
    let mut first = String::from("-pYzF");
    if quiet {
        first.push('Q');
    }
    if !input.regions.is_empty() {
        first.push('A');
    }
    if input.regions.iter().any(|r| r.max_volume.is_some()) {
        first.push('a');
    }
    if input.sizes.is_some() {
        first.push('m');
    }
    if let Some(q) = options.quality {
        first.push_str(&format!("q{q}"));
    }
    if let Some(a) = options.max_volume {
        first.push_str(&format!("a{a}"));
    }
    let mut all = vec![first];
    for word in options.extra_switches.split_whitespace() {
        all.push(if word.starts_with('-') { word.to_string() } else { format!("-{word}") });
    }
    all
}

/// The one line saying how to get the program.
fn missing_program(program: &Path) -> StageError {
    StageError::failed(format!(
        "the TetGen program '{}' was not found: apt-get install tetgen, or pass --tetgen PATH",
        program.display()
    ))
}

fn run(program: &Path, args: &[String], dir: &Path, line_buffered: bool) -> std::io::Result<Output> {
    let mut command = if line_buffered {
        // TetGen aborts on failure (an uncaught exception): stdout sent to a pipe is block-buffered
        // and lost, so its diagnostics are only seen with line buffering (coreutils' stdbuf).
        let mut c = Command::new("stdbuf");
        c.arg("-oL").arg(program);
        c
    } else {
        Command::new(program)
    };
    command.args(args).arg("input.smesh").current_dir(dir).stdin(Stdio::null()).output()
}

/// TetGen's last message in `stdout`: its last unindented line with the indented lines that
/// follow it (the details), on one line.
fn last_message(stdout: &str) -> Option<String> {
    let lines: Vec<&str> = stdout.lines().filter(|l| !l.trim().is_empty()).collect();
    let start = lines.iter().rposition(|l| !l.starts_with(char::is_whitespace)).unwrap_or(0);
    let message: Vec<&str> = lines.get(start..)?.iter().map(|l| l.trim()).collect();
    (!message.is_empty()).then(|| message.join(" "))
}

/// Runs TetGen on `input`: the checked tetrahedralisation, or a one-line error (the program
/// missing, TetGen's own last message when it fails, or what is wrong with its output).
pub fn tetrahedralize(input: &TetgenInput, options: &TetgenOptions) -> Result<TetgenOutput, StageError> {
    let n = input.points.len();
    if let Some(sizes) = input.sizes {
        if sizes.len() != n {
            return Err(StageError::bad_input(format!("{} sizes for {n} points", sizes.len())));
        }
    }
    let scratch = ScratchDir::new()?;
    let dir = &scratch.0;
    let smesh = dir.join("input.smesh");
    write_smesh(&smesh, input.points, input.facets, input.facet_markers, input.holes, input.regions)
        .map_err(|e| StageError::bad_input(format!("TetGen input: {e}")))?;
    if let Some(sizes) = input.sizes {
        write_mtr(&dir.join("input.mtr"), sizes).map_err(|e| StageError::bad_input(format!("TetGen sizes: {e}")))?;
    }
    let args = switches(input, options, true);
    let output = run(&options.program, &args, dir, false).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => missing_program(&options.program),
        _ => StageError::failed(format!("cannot run the TetGen program '{}': {e}", options.program.display())),
    })?;
    let (node, ele) = (dir.join("input.1.node"), dir.join("input.1.ele"));
    if !output.status.success() || !node.exists() || !ele.exists() {
        // -Q also silences the diagnostics: run once more without it to tell why
        let loud = switches(input, options, false);
        let again = run(&options.program, &loud, dir, true).or_else(|_| run(&options.program, &loud, dir, false));
        let message = again
            .ok()
            .and_then(|o| last_message(&String::from_utf8_lossy(&o.stdout)))
            .or_else(|| last_message(&String::from_utf8_lossy(&output.stderr)))
            .unwrap_or_else(|| "no message".into());
        return Err(StageError::failed(format!("TetGen failed ({}): {message}", output.status)));
    }
    let points = read_node(&node).map_err(|e| StageError::failed(format!("TetGen output: {e}")))?;
    let (mut tets, region_attributes) = read_ele(&ele).map_err(|e| StageError::failed(format!("TetGen output: {e}")))?;
    if points.len() < n {
        return Err(StageError::failed(format!("TetGen output: {} points for {n} input points", points.len())));
    }
    if let Some(i) = (0..n).find(|&i| points[i].map(f64::to_bits) != input.points[i].map(f64::to_bits)) {
        return Err(StageError::failed(format!(
            "TetGen output: input point {i} {:?} came back as {:?}",
            input.points[i], points[i]
        )));
    }
    for t in tets.iter_mut() {
        if let Some(&v) = t.iter().find(|&&v| v >= points.len()) {
            return Err(StageError::failed(format!("TetGen output: tetrahedron {t:?} uses point {v} of {}", points.len())));
        }
        let volume = orient(points[t[0]], points[t[1]], points[t[2]], points[t[3]]);
        if volume < 0.0 {
            t.swap(0, 1);
        } else if volume == 0.0 {
            return Err(StageError::failed(format!("TetGen output: tetrahedron {t:?} is flat")));
        }
    }
    Ok(TetgenOutput { points, tets, region_attributes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layered::cell_topology::TET_FACES;
    use std::collections::HashMap;

    /// The unit cube's corners and its 12 triangles, right-hand normals outwards.
    fn cube() -> (Vec<[f64; 3]>, Vec<Vec<usize>>) {
        let points = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let facets = quads.iter().flat_map(|q| [vec![q[0], q[1], q[2]], vec![q[0], q[2], q[3]]]).collect();
        (points, facets)
    }

    fn volume(p: &[[f64; 3]], t: [usize; 4]) -> f64 {
        let d = |i: usize| [p[t[i]][0] - p[t[0]][0], p[t[i]][1] - p[t[0]][1], p[t[i]][2] - p[t[0]][2]];
        let (a, b, c) = (d(1), d(2), d(3));
        (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
    }

    fn cube_input<'a>(points: &'a [[f64; 3]], facets: &'a [Vec<usize>], markers: &'a [i32]) -> TetgenInput<'a> {
        TetgenInput { points, facets, facet_markers: markers, holes: &[], regions: &[], sizes: None }
    }

    #[test]
    fn a_cube_becomes_positive_tets_that_fill_it_with_every_facet_a_face() {
        let (points, facets) = cube();
        let markers = vec![1; facets.len()];
        for quality in [None, Some(1.2)] {
            let options = TetgenOptions { quality, max_volume: Some(0.01), ..TetgenOptions::default() };
            let out = tetrahedralize(&cube_input(&points, &facets, &markers), &options).unwrap();
            assert_eq!(out.points[..8], points[..]);
            // -Y keeps the facets whole, so added points are strictly inside
            assert!(out.points[8..].iter().all(|p| p.iter().all(|&x| x > 0.0 && x < 1.0)), "{:?}", &out.points[8..]);
            assert_eq!(out.region_attributes, None);
            let mut sum = 0.0;
            for &t in &out.tets {
                assert!(orient(out.points[t[0]], out.points[t[1]], out.points[t[2]], out.points[t[3]]) > 0.0, "{t:?}");
                let v = volume(&out.points, t);
                assert!(v > 0.0);
                sum += v;
            }
            assert!((sum - 1.0).abs() < 1e-12, "volumes add up to {sum}");
            // SPEC §3a's outward faces: every boundary facet (normal outwards) is the outward face
            // of exactly one tet, with its orientation; every inner face is shared by two opposite ones
            let key = |f: [usize; 3]| {
                let r = (0..3).min_by_key(|&k| f[k]).unwrap();
                [f[r], f[(r + 1) % 3], f[(r + 2) % 3]]
            };
            let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
            for t in &out.tets {
                for f in TET_FACES {
                    *faces.entry(key(f.map(|k| t[k]))).or_default() += 1;
                }
            }
            for f in &facets {
                assert_eq!(faces.get(&key([f[0], f[1], f[2]])), Some(&1), "facet {f:?} is an outward tet face");
                assert_eq!(faces.get(&key([f[0], f[2], f[1]])), None, "facet {f:?} reversed");
            }
            for (f, &count) in &faces {
                let boundary = facets.iter().any(|g| key([g[0], g[1], g[2]]) == *f);
                if !boundary {
                    assert_eq!((count, faces.get(&key([f[0], f[2], f[1]]))), (1, Some(&1)), "inner face {f:?}");
                }
            }
        }
    }

    #[test]
    fn regions_give_attributes_and_sizes_refine() {
        let (points, facets) = cube();
        let markers = vec![1; facets.len()];
        let regions = [TetgenRegion { point: [0.5, 0.5, 0.5], attribute: 3, max_volume: None }];
        let input = TetgenInput { regions: &regions, ..cube_input(&points, &facets, &markers) };
        let out = tetrahedralize(&input, &TetgenOptions::default()).unwrap();
        let attributes = out.region_attributes.unwrap();
        assert_eq!(attributes.len(), out.tets.len());
        assert!(attributes.iter().all(|&a| a == 3.0));
        let sizes = vec![0.3; 8];
        let coarse = tetrahedralize(&cube_input(&points, &facets, &markers), &TetgenOptions { quality: Some(1.5), ..Default::default() })
            .unwrap();
        let refined = tetrahedralize(
            &TetgenInput { sizes: Some(&sizes), ..cube_input(&points, &facets, &markers) },
            &TetgenOptions { quality: Some(1.5), extra_switches: "V".into(), ..Default::default() },
        );
        let refined = refined.unwrap();
        assert!(refined.tets.len() >= coarse.tets.len());
        let bad = TetgenInput { sizes: Some(&sizes[..3]), ..cube_input(&points, &facets, &markers) };
        assert!(tetrahedralize(&bad, &TetgenOptions::default()).is_err_and(|e| e.is_bad_input()));
    }

    #[test]
    fn a_missing_program_says_how_to_install_it() {
        let (points, facets) = cube();
        let markers = vec![1; facets.len()];
        let options = TetgenOptions { program: "/nonexistent/tetgen".into(), ..Default::default() };
        let e = tetrahedralize(&cube_input(&points, &facets, &markers), &options).unwrap_err();
        assert!(!e.is_bad_input());
        assert!(!e.message.contains('\n'));
        assert!(e.message.contains("apt-get install tetgen, or pass --tetgen PATH") && e.message.contains("/nonexistent/tetgen"), "{e}");
    }

    #[test]
    fn crossing_facets_fail_with_tetgens_message() {
        let points = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0.2, 0.2, -1.], [0.3, 0.2, 1.], [0.2, 0.3, 1.]];
        let facets = [vec![0, 1, 2], vec![3, 4, 5]];
        let input = TetgenInput { points: &points, facets: &facets, facet_markers: &[1, 1], holes: &[], regions: &[], sizes: None };
        let e = tetrahedralize(&input, &TetgenOptions::default()).unwrap_err();
        assert!(!e.message.contains('\n'));
        assert!(e.message.starts_with("TetGen failed") && e.message.contains("intersect"), "{e}");
    }

    #[test]
    fn a_truncated_ele_is_an_error_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("blmesh-fake-tetgen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join("fake-tetgen");
        std::fs::write(
            &fake,
            "#!/bin/sh\nprintf '4 3 0 0\\n0 0 0 0\\n1 1 0 0\\n2 0 1 0\\n3 0 0 1\\n' > input.1.node\nprintf '2 4 0\\n0 0 1 2 3\\n' > input.1.ele\n",
        )
        .unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
        let points = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
        let facets = [vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![0, 3, 2]];
        let input = TetgenInput { points: &points, facets: &facets, facet_markers: &[1; 4], holes: &[], regions: &[], sizes: None };
        let e = tetrahedralize(&input, &TetgenOptions { program: fake, ..Default::default() }).unwrap_err();
        assert!(e.message.contains("input.1.ele") && e.message.contains("truncated"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
