//! Seeded random 2D wall configurations for the reliability tests (issue 7), and a runner for the
//! whole 2D chain of stage binaries on them.
//!
//! A configuration is a far-field box (marker 2) around 1 to 3 bodies (marker 1 walls), placed in
//! disjoint discs with a narrow gap between them. A body is one of
//! - a star-shaped polygon (random angles and radii: sharp convex and concave corners),
//! - a random simple polygon that is not star-shaped (a comb: a base with 2-4 random teeth),
//! - a nested body: a star-shaped body with a star-shaped hole holding another star-shaped body.
//! Every configuration is checked: loops simple (non-adjacent segments at least `MIN_GAP` apart),
//! different loops at least `MIN_GAP` apart, and the .poly read back by the formats crate passes
//! `orient::orient_walls`. The generator is a SplitMix64 stream, so a seed is the whole recipe.
#![allow(dead_code)]

#[path = "../support/mesh_checks.rs"]
mod mesh_checks;
#[allow(unused_imports)] // not every test that includes this module checks meshes
pub use mesh_checks::{check_conforming, fluid_area};

use blmesh::formats::{self, orient, Format, Mesh};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Smallest distance between two non-adjacent wall segments (of one loop or of two loops).
pub const MIN_GAP: f64 = 0.04;
/// Half-width of the far-field box.
pub const FAR_FIELD: f64 = 6.0;

/// SplitMix64 (Steele, Lea & Flood 2014): small, seedable, and identical on every platform.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x5DEE_CE66_D1CE_4E5B)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// Uniform integer in lo..=hi.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// One closed loop of the configuration, vertices in order (orientation is left to the reader).
#[derive(Clone, Debug)]
pub struct Loop {
    pub points: Vec<[f64; 2]>,
    /// .poly segment marker: 1 wall, 2 far field.
    pub marker: i32,
}

#[derive(Clone, Debug)]
pub struct Config {
    pub seed: u64,
    /// What was drawn, for messages ("star(7) + comb(3) + nested").
    pub description: String,
    pub loops: Vec<Loop>,
}

/// Star-shaped polygon around `c`: `n` vertices at sorted random angles, radii in [r_min, r_max].
fn star(rng: &mut Rng, c: [f64; 2], n: usize, r_min: f64, r_max: f64) -> Vec<[f64; 2]> {
    // Angles: evenly spaced with a jitter below half a step, so they stay sorted and distinct.
    let step = TAU / n as f64;
    let phase = rng.range(0.0, TAU);
    (0..n)
        .map(|k| {
            let a = phase + step * (k as f64 + rng.range(-0.35, 0.35));
            let r = rng.range(r_min, r_max);
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

/// A comb inside the disc of radius `r` around `c`, rotated by a random angle: a base bar with
/// 2-4 teeth of random width and height (concave corners that no centre sees: not star-shaped).
fn comb(rng: &mut Rng, c: [f64; 2], r: f64) -> (Vec<[f64; 2]>, usize) {
    let teeth = rng.int(2, 4);
    let width = 1.2 * r;
    let base = rng.range(0.15, 0.3) * r;
    let slot = width / (2 * teeth - 1) as f64;
    let mut local = vec![[-width / 2.0, -0.5 * r], [width / 2.0, -0.5 * r]];
    // Walk the top edge from right to left: tooth, gap, tooth ...
    let mut x = width / 2.0;
    for t in 0..teeth {
        let h = rng.range(0.35, 0.95) * r;
        let w = slot * rng.range(0.6, 1.0);
        local.push([x, -0.5 * r + base + h]);
        local.push([x - w, -0.5 * r + base + h]);
        x -= w;
        if t + 1 < teeth {
            let gap = (width / 2.0 + x) / (teeth - t - 1) as f64 * rng.range(0.3, 0.6);
            local.push([x, -0.5 * r + base]);
            local.push([x - gap, -0.5 * r + base]);
            x -= gap;
        }
    }
    // Close to the base's left end: the last tooth's left side goes straight down.
    let last = local.pop().unwrap();
    local.push([-width / 2.0, last[1]]);
    let angle = rng.range(0.0, TAU);
    let (s, co) = angle.sin_cos();
    (local.into_iter().map(|p| [c[0] + co * p[0] - s * p[1], c[1] + s * p[0] + co * p[1]]).collect(), teeth)
}

/// Draws the configuration of `seed`; None when the draw fails the validity checks (the caller
/// takes the next sub-seed).
fn draw(seed: u64) -> Option<Config> {
    let mut rng = Rng::new(seed);
    let bodies = rng.int(1, 3);
    let mut discs: Vec<([f64; 2], f64)> = Vec::new();
    let mut loops = vec![Loop {
        points: vec![[-FAR_FIELD, -FAR_FIELD], [FAR_FIELD, -FAR_FIELD], [FAR_FIELD, FAR_FIELD], [-FAR_FIELD, FAR_FIELD]],
        marker: 2,
    }];
    let mut parts = Vec::new();
    for _ in 0..bodies {
        // A disc that keeps a narrow gap (0.05 to 0.4) to the previous ones and stays well inside
        // the far field; up to 50 tries.
        let r = rng.range(0.6, 1.6);
        let gap = rng.range(0.05, 0.4);
        let mut centre = None;
        for _ in 0..50 {
            let c = match discs.last() {
                // Next to the previous body, so the gap really is narrow.
                Some(&(p, pr)) => {
                    let a = rng.range(0.0, TAU);
                    [p[0] + (pr + r + gap) * a.cos(), p[1] + (pr + r + gap) * a.sin()]
                }
                None => [rng.range(-1.5, 1.5), rng.range(-1.5, 1.5)],
            };
            let inside = c[0].abs() + r < FAR_FIELD - 1.5 && c[1].abs() + r < FAR_FIELD - 1.5;
            let apart = discs.iter().all(|&(q, qr)| ((c[0] - q[0]).powi(2) + (c[1] - q[1]).powi(2)).sqrt() >= qr + r + gap - 1e-12);
            if inside && apart {
                centre = Some(c);
                break;
            }
        }
        let Some(c) = centre else { break };
        discs.push((c, r));
        match rng.int(0, 2) {
            0 => {
                let n = rng.int(5, 11);
                loops.push(Loop { points: star(&mut rng, c, n, 0.35 * r, r), marker: 1 });
                parts.push(format!("star({n})"));
            }
            1 => {
                let (points, teeth) = comb(&mut rng, c, r);
                loops.push(Loop { points, marker: 1 });
                parts.push(format!("comb({teeth})"));
            }
            _ => {
                // Outer radii in [0.75r, r], hole in [0.4r, 0.55r], inner body in [0.12r, 0.25r]:
                // the three loops are at least 0.15r apart.
                let n = rng.int(5, 9);
                loops.push(Loop { points: star(&mut rng, c, n, 0.75 * r, r), marker: 1 });
                let (hole, inner) = (rng.int(5, 8), rng.int(4, 6));
                loops.push(Loop { points: star(&mut rng, c, hole, 0.4 * r, 0.55 * r), marker: 1 });
                loops.push(Loop { points: star(&mut rng, c, inner, 0.12 * r, 0.25 * r), marker: 1 });
                parts.push(format!("nested({n})"));
            }
        }
    }
    let mut config = Config { seed, description: parts.join(" + "), loops };
    let closest = check_geometry(&config).ok()?;
    config.description += &format!(", loops {closest:.3} apart");
    Some(config)
}

/// The configuration of `seed`: the first of its sub-draws that passes every check.
pub fn generate(seed: u64) -> Config {
    for attempt in 0..100u64 {
        if let Some(mut c) = draw(seed.wrapping_mul(1000).wrapping_add(attempt)) {
            c.seed = seed;
            validate_with_reader(&c).unwrap_or_else(|e| panic!("seed {seed}: generated walls refused by the reader: {e}"));
            return c;
        }
    }
    panic!("seed {seed}: no valid configuration in 100 draws");
}

fn segment_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
    let (d1, d2, d3, d4) = (cross(a, b, c), cross(a, b, d), cross(c, d, a), cross(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0; // proper crossing
    }
    let point_seg = |p: [f64; 2], s: [f64; 2], e: [f64; 2]| {
        let (vx, vy) = (e[0] - s[0], e[1] - s[1]);
        let t = (((p[0] - s[0]) * vx + (p[1] - s[1]) * vy) / (vx * vx + vy * vy)).clamp(0.0, 1.0);
        ((p[0] - s[0] - t * vx).powi(2) + (p[1] - s[1] - t * vy).powi(2)).sqrt()
    };
    point_seg(a, c, d).min(point_seg(b, c, d)).min(point_seg(c, a, b)).min(point_seg(d, a, b))
}

/// Loops simple and apart: every pair of non-adjacent segments at least `MIN_GAP` apart, and no
/// interior angle below ~3° (a spike thinner than that is not a sensible wall). Returns the
/// smallest distance between two different loops.
pub fn check_geometry(config: &Config) -> Result<f64, String> {
    let mut closest = f64::INFINITY;
    let segments: Vec<(usize, usize, [f64; 2], [f64; 2])> = config
        .loops
        .iter()
        .enumerate()
        .flat_map(|(l, lp)| {
            let n = lp.points.len();
            (0..n).map(move |k| (l, k, lp.points[k], lp.points[(k + 1) % n]))
        })
        .collect();
    for (i, &(l1, k1, a, b)) in segments.iter().enumerate() {
        for &(l2, k2, c, d) in &segments[i + 1..] {
            let n = config.loops[l1].points.len();
            if l1 == l2 && (k1 + 1) % n == k2 || l1 == l2 && (k2 + 1) % n == k1 {
                continue;
            }
            let dist = segment_distance(a, b, c, d);
            if l1 != l2 {
                closest = closest.min(dist);
            }
            if dist < MIN_GAP {
                return Err(format!("segments {l1}:{k1} and {l2}:{k2} are {dist:.3} apart"));
            }
        }
    }
    for lp in &config.loops {
        let n = lp.points.len();
        for k in 0..n {
            let (p, q, r) = (lp.points[(k + n - 1) % n], lp.points[k], lp.points[(k + 1) % n]);
            let (u, v) = ([p[0] - q[0], p[1] - q[1]], [r[0] - q[0], r[1] - q[1]]);
            let angle = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]).abs();
            if angle < 0.05 {
                return Err(format!("a {angle:.3} rad spike"));
            }
        }
    }
    Ok(closest)
}

/// Triangle .poly text: vertices numbered from 1, one segment per loop edge with its marker.
pub fn to_poly(config: &Config) -> String {
    let n: usize = config.loops.iter().map(|l| l.points.len()).sum();
    let mut s = format!("# blmesh random configuration, seed {}: {}\n{n} 2 0 0\n", config.seed, config.description);
    let mut v = 1;
    for lp in &config.loops {
        for p in &lp.points {
            let _ = writeln!(s, "{v} {:.17e} {:.17e}", p[0], p[1]);
            v += 1;
        }
    }
    let _ = writeln!(s, "{n} 1");
    let mut first = 1;
    for lp in &config.loops {
        let m = lp.points.len();
        for k in 0..m {
            let _ = writeln!(s, "{} {} {} {}", first + k, first + k, first + (k + 1) % m, lp.marker);
        }
        first += m;
    }
    s.push_str("0\n");
    s
}

/// The generated walls as the toolchain will see them: read by the .poly reader and oriented.
pub fn validate_with_reader(config: &Config) -> Result<Mesh, String> {
    let mut mesh = formats::read(to_poly(config).as_bytes(), Format::Poly).map_err(|e| e.to_string())?;
    orient::orient_walls(&mut mesh).map_err(|e| e.to_string())?;
    Ok(mesh)
}

/// The stage binaries in chain order, with the file each writes.
pub const STAGES: [(&str, &str); 7] = [
    (env!("CARGO_BIN_EXE_bl-normals"), "normals.vtu"),
    (env!("CARGO_BIN_EXE_bl-initial"), "initial.vtu"),
    (env!("CARGO_BIN_EXE_bl-target"), "target.vtu"),
    (env!("CARGO_BIN_EXE_bl-airmesh"), "airmesh.vtu"),
    (env!("CARGO_BIN_EXE_bl-iterate"), "iterated.vtu"),
    (env!("CARGO_BIN_EXE_bl-retain"), "retained.vtu"),
    (env!("CARGO_BIN_EXE_bl-fill"), "mesh.vtu"),
];

/// Parameters of a chain run.
#[derive(Clone, Debug)]
pub struct ChainParams {
    pub first_height: f64,
    pub growth: f64,
    pub layers: usize,
    pub max_iterations: usize,
    /// RAYON_NUM_THREADS for the stages (None: rayon's default).
    pub threads: Option<usize>,
}

/// Why a chain stopped.
#[derive(Debug)]
pub struct StageFailure {
    pub stage: String,
    pub code: Option<i32>,
    pub stderr: String,
}

impl std::fmt::Display for StageFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} exited {:?}: {}", self.stage, self.code, self.stderr.trim())
    }
}

/// Runs every stage on `input`, each writing its file into `dir`; returns the files in order.
pub fn run_chain(input: &Path, dir: &Path, p: &ChainParams) -> Result<Vec<PathBuf>, StageFailure> {
    let mut files = Vec::new();
    let mut previous = input.to_path_buf();
    for (bin, name) in STAGES {
        let out = dir.join(name);
        let mut cmd = Command::new(bin);
        cmd.arg(&previous).arg("-q").arg("-o").arg(&out);
        if let Some(t) = p.threads {
            cmd.env("RAYON_NUM_THREADS", t.to_string());
        }
        if bin.ends_with("bl-initial") {
            cmd.args(["--first-height", &p.first_height.to_string(), "--growth", &p.growth.to_string()]);
            cmd.args(["--layers", &p.layers.to_string()]);
        }
        if bin.ends_with("bl-iterate") {
            cmd.args(["--max-iterations", &p.max_iterations.to_string()]);
        }
        let output = cmd.output().unwrap_or_else(|e| panic!("cannot run {bin}: {e}"));
        let stage = Path::new(bin).file_name().unwrap().to_string_lossy().into_owned();
        if !output.status.success() {
            return Err(StageFailure { stage, code: output.status.code(), stderr: String::from_utf8_lossy(&output.stderr).into() });
        }
        files.push(out.clone());
        previous = out;
    }
    Ok(files)
}

pub fn read_mesh(path: &Path) -> Mesh {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    formats::read(&bytes, Format::from_path(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
