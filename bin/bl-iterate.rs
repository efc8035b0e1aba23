//! bl-iterate: rigid-mapping iterations growing the thin initial layers to their target
//! (paper §4): local/global symmetric-Dirichlet steps over the layers and the air mesh with a
//! flip-free line search, eq. 2 target heights, air mesh rebuilt when it degrades.

mod common;

use blmesh::iterate::{iterate_layers, IterateError, IterateOptions, IterationRecord, LayerWeighting};
use blmesh::iterate::room_cap::RoomMeasure;
use clap::{Parser, ValueEnum};
use common::{IoArgs, Log, StageError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum RoomCap {
    Ray,
    Medial,
    None,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Weighting {
    /// Every layer simplex counts equally (the paper).
    Unweighted,
    /// (Â^0.3 + Â^-0.3)/2 of the normalised target area (the authors' code).
    AreaPower,
}

/// Grows the layers of a bl-airmesh file to their target by rigid-mapping iterations.
#[derive(Parser, Debug)]
#[command(name = "bl-iterate", version)]
struct Args {
    #[command(flatten)]
    io: IoArgs,
    /// Stop after this many iterations even if not converged.
    #[arg(long, default_value_t = 1000)]
    max_iterations: usize,
    /// Converged when the relative energy decrease averaged over 10 iterations is below this.
    #[arg(long, default_value_t = 1e-4)]
    tol: f64,
    /// Air mesh weight η, relative to the layer energy.
    #[arg(long, default_value_t = 1e-3)]
    air_weight: f64,
    /// Keep the target heights static (no eq. 2 adaptation).
    #[arg(long)]
    no_adapt_height: bool,
    /// Keep the target widths of bl-target (by default they are pulled towards the widths the
    /// layers have, as eq. 2 does for the heights).
    #[arg(long)]
    no_adapt_width: bool,
    /// Cap each column's target height at the room it has: `ray` = ½·clearance along its normal
    /// − retention height (issue 4's A), `medial` = the distance to the medial axis instead (less
    /// shear in V-notches, less height where the ray overstates the room), `none` = the paper
    /// (every column aims at the ideal height).
    #[arg(long, value_enum, default_value_t = RoomCap::Ray)]
    room_cap: RoomCap,
    /// Rebuild the air mesh when its worst shape falls below this fraction of its value after the
    /// last rebuild.
    #[arg(long, default_value_t = 0.5)]
    air_rebuild_ratio: f64,
    /// Weight of the first layer's simplices relative to the others (1 = the paper's energy);
    /// holds the first-layer height that y+ depends on.
    #[arg(long, default_value_t = 10.0)]
    first_layer_weight: f64,
    /// Weighting of the layer simplices in the energy.
    #[arg(long, value_enum, default_value_t = Weighting::Unweighted)]
    layer_weighting: Weighting,
    /// Write the iteration history as CSV.
    #[arg(long, value_name = "FILE")]
    log: Option<PathBuf>,
}

fn main() -> ExitCode {
    common::run("bl-iterate", iterate)
}

fn iterate(args: &Args) -> Result<(), StageError> {
    let log = Log { program: "bl-iterate", quiet: args.io.quiet };
    if !(args.tol > 0.0) || !(args.air_weight >= 0.0) || !args.air_weight.is_finite() {
        return Err(StageError::usage("--tol must be > 0 and --air-weight finite and >= 0"));
    }
    if !(args.air_rebuild_ratio >= 0.0 && args.air_rebuild_ratio < 1.0) {
        return Err(StageError::usage("--air-rebuild-ratio must be in [0, 1)"));
    }
    if !(args.first_layer_weight > 0.0) || !args.first_layer_weight.is_finite() {
        return Err(StageError::usage("--first-layer-weight must be finite and > 0"));
    }
    if args.max_iterations == 0 {
        return Err(StageError::usage("--max-iterations must be at least 1"));
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let options = IterateOptions {
        max_iterations: args.max_iterations,
        tolerance: args.tol,
        air_weight: args.air_weight,
        adapt_heights: !args.no_adapt_height,
        adapt_widths: !args.no_adapt_width,
        room_cap: match args.room_cap {
            RoomCap::Ray => Some(RoomMeasure::Ray),
            RoomCap::Medial => Some(RoomMeasure::Medial),
            RoomCap::None => None,
        },
        first_layer_weight: args.first_layer_weight,
        air_rebuild_ratio: args.air_rebuild_ratio,
        layer_weighting: match args.layer_weighting {
            Weighting::Unweighted => LayerWeighting::Unweighted,
            Weighting::AreaPower => LayerWeighting::AreaPower,
        },
        ..IterateOptions::default()
    };
    let mut print = |r: &IterationRecord| {
        log.info(format!(
            "iteration {:4}  energy {:.6e}  step {:.3e} (max {:.2e})  worst cell {:.3e}  height min {:.3} median {:.3}{}",
            r.iteration,
            r.energy,
            r.step,
            r.max_step,
            r.worst_layer_ratio,
            r.min_height_ratio,
            r.median_height_ratio,
            if r.air_rebuilt { "  air rebuilt" } else { "" }
        ))
    };
    let outcome = iterate_layers(&input.mesh, &options, &mut print).map_err(|e| match e {
        IterateError::BadInput(m) => StageError::input(&input.name, m),
        other => StageError::failed_on(&input.name, other),
    })?;
    let seconds: f64 = outcome.history.iter().map(|r| r.seconds_total).sum();
    log.info(format!(
        "{} after {} iterations in {:.2} s, {} air rebuilds; first height scaled on {} segments",
        if outcome.converged { "converged" } else { "not converged (--max-iterations reached)" },
        outcome.history.len(),
        seconds,
        outcome.air_rebuilds,
        outcome.segments_with_scaled_first_height
    ));
    if let Some(path) = &args.log {
        let mut csv = String::from(IterationRecord::CSV_HEADER);
        csv.push('\n');
        for r in &outcome.history {
            csv.push_str(&r.csv_row());
            csv.push('\n');
        }
        common::write_atomically(path, csv.as_bytes())?;
    }
    args.io.write_mesh(&outcome.mesh)
}
