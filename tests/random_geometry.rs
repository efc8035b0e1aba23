//! Property test on random 2D configurations (issue 7): seeded star-shaped, comb-shaped and nested
//! bodies with narrow gaps (tests/support_random), each written as a .poly and run through all
//! seven stages with limited iterations. On every configuration: no stage fails, bl-quality finds
//! 0 inverted cells (and `--fail-on-inverted` exits 0), the final mesh is conforming and its cells
//! cover the fluid area to 1e-9 relative.
//!
//! Runs 100 seeds by default; `BLMESH_RANDOM_CONFIGS=1000` (and `BLMESH_RANDOM_FIRST_SEED=K`) for
//! the full run (docs/RELIABILITY.md).

mod support_random;

use std::path::Path;
use support_random::*;

/// --layers 5 and --max-iterations 15 unless BLMESH_RANDOM_LAYERS / BLMESH_RANDOM_ITERATIONS say
/// otherwise.
fn params() -> ChainParams {
    ChainParams {
        first_height: 0.01,
        growth: 1.2,
        layers: env_usize("BLMESH_RANDOM_LAYERS", 5),
        max_iterations: env_usize("BLMESH_RANDOM_ITERATIONS", 15),
        threads: None,
    }
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Every property on one seed; Err describes the first one that fails.
fn check_seed(seed: u64, dir: &Path, params: &ChainParams) -> Result<(), String> {
    let config = generate(seed);
    let walls = validate_with_reader(&config)?;
    let input = dir.join(format!("random_{seed}.poly"));
    std::fs::write(&input, to_poly(&config)).unwrap();
    let files = run_chain(&input, dir, params).map_err(|e| e.to_string())?;
    let mesh_file = files.last().unwrap();

    let json = dir.join("quality.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bl-quality"))
        .arg(mesh_file)
        .args(["--json", json.to_str().unwrap(), "--fail-on-inverted"])
        .output()
        .unwrap();
    if !out.status.success() {
        return Err(format!("bl-quality --fail-on-inverted exited {:?}: {}", out.status.code(), String::from_utf8_lossy(&out.stderr)));
    }
    let q: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let inverted = q.pointer("/inverted/total").and_then(|v| v.as_f64()).ok_or("no /inverted/total in the quality report")?;
    if inverted != 0.0 {
        return Err(format!("{inverted} inverted cells"));
    }
    let area = check_conforming(&read_mesh(mesh_file))?;
    let fluid = fluid_area(&walls);
    if (area - fluid).abs() > 1e-9 * fluid {
        return Err(format!("cells cover {area}, the fluid is {fluid}"));
    }
    Ok(())
}

fn check_seeds(seeds: impl Iterator<Item = u64>, params: &ChainParams) {
    let mut failures = Vec::new();
    let mut count = 0;
    for seed in seeds {
        let dir = tempfile::tempdir().unwrap();
        count += 1;
        if let Err(e) = check_seed(seed, dir.path(), params) {
            let config = generate(seed);
            eprintln!("seed {seed} ({}): {e}", config.description);
            failures.push(seed);
        }
    }
    assert!(failures.is_empty(), "{} of {count} random configurations failed, seeds {failures:?} (details above)", failures.len());
}

#[test]
fn random_configurations_mesh_without_inverted_cells() {
    let first = env_usize("BLMESH_RANDOM_FIRST_SEED", 0) as u64;
    let n = env_usize("BLMESH_RANDOM_CONFIGS", 100) as u64;
    check_seeds(first..first + n, &params());
}

// Regression cases: the seeds on which bl-iterate stopped with exit 1, "rest shape of simplex K
// has non-positive or non-finite volume" (a narrowing column's target width extrapolated to 0
// once the layers grew past their initial height; fixed in src/iterate/layer_iteration_2d.rs
// `WidthProfile::at`). 17 of the 1,000 seeds with 10 layers, 18 of the first 20 with 5 layers.
macro_rules! regression {
    ($($name:ident = $seed:expr, $layers:expr;)*) => {$(
        #[test]
        fn $name() {
            check_seeds(std::iter::once($seed), &ChainParams { layers: $layers, ..params() });
        }
    )*};
}

regression! {
    seed_25_two_stars = 25, 10;
    seed_71_star_and_two_nested = 71, 10;
    seed_113_nested_and_two_stars = 113, 10;
    seed_146_star5 = 146, 10;
    seed_275_two_combs_and_star = 275, 10;
    seed_398_nested5 = 398, 10;
    seed_453_nested_and_comb = 453, 10;
    seed_454_two_stars = 454, 10;
    seed_592_two_stars = 592, 10;
    seed_600_star_and_comb = 600, 10;
    seed_647_comb_and_nested = 647, 10;
    seed_684_star5 = 684, 10;
    seed_779_star_and_comb = 779, 10;
    seed_784_star5 = 784, 10;
    seed_846_comb2 = 846, 10;
    seed_955_two_stars_and_nested = 955, 10;
    seed_974_nested5 = 974, 10;
}

regression! {
    five_layers_seed_0_nested = 0, 5;
    five_layers_seed_1_two_stars = 1, 5;
    five_layers_seed_4_two_combs = 4, 5;
}

#[test]
fn generator_is_reproducible_and_valid() {
    for seed in 0..50 {
        let (a, b) = (generate(seed), generate(seed));
        assert_eq!(to_poly(&a), to_poly(&b), "seed {seed} is not reproducible");
        check_geometry(&a).unwrap();
        let walls = validate_with_reader(&a).unwrap();
        assert!(fluid_area(&walls) > 0.0);
    }
    // the generator draws every kind of body, and narrow gaps (between bodies, or between a
    // body and the loops nested in it)
    let all: String = (0..50).map(|s| generate(s).description).collect::<Vec<_>>().join(" ");
    for kind in ["star", "comb", "nested"] {
        assert!(all.contains(kind), "no {kind} body in 50 seeds");
    }
    let narrow = (0..50).filter(|&s| generate(s).loops.len() > 2 && check_geometry(&generate(s)).unwrap() < 0.2).count();
    assert!(narrow >= 10, "only {narrow} of 50 seeds have loops closer than 0.2");
}
