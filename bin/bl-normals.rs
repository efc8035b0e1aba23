//! bl-normals: marching normals (and virtual fan segments) on the walls.
//!
//! `bl-normals WALLS [-o front.vtu] [--farfield K] [--max-segment L] [--fan-angle DEG] [--fan-step DEG]`

// `!(x > 0.0)` is meant: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use blmesh::formats;
use blmesh::normals::{compute_front, FanOptions, NormalsOptions};
use clap::Parser;
use common::{Log, StageError};
use std::process::ExitCode;

/// Marching normals (and virtual fan segments at sharp convex corners) on the walls.
#[derive(Parser, Debug)]
#[command(name = "bl-normals", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
    /// When the input has no far field: make a square frame K × the walls' largest extent [default: 20]
    #[arg(long, value_name = "K")]
    farfield: Option<f64>,
    /// Split wall segments longer than L (input units)
    #[arg(long, value_name = "L")]
    max_segment: Option<f64>,
    /// Smallest convex turning angle (degrees) that gets extra normals
    #[arg(long, value_name = "DEG", default_value_t = 60.0)]
    fan_angle: f64,
    /// Largest angle (degrees) between neighbouring normals of a fan
    #[arg(long, value_name = "DEG", default_value_t = 45.0)]
    fan_step: f64,
}

fn main() -> ExitCode {
    common::run("bl-normals", stage)
}

fn stage(args: &Args) -> Result<(), StageError> {
    let log = Log { program: "bl-normals", quiet: args.io.quiet };
    if !(args.fan_step > 0.0) {
        return Err(StageError::usage("--fan-step must be positive"));
    }
    // Checked even when the input has its own far field (then the flag is ignored): a bad value
    // is a usage error either way.
    if !args.fan_angle.is_finite() {
        return Err(StageError::usage("--fan-angle must be a finite angle"));
    }
    if let Some(k) = args.farfield {
        if !(k > 1.0 && k.is_finite()) {
            return Err(StageError::usage(format!("--farfield {k} must be a finite factor above 1")));
        }
    }
    args.io.check_output()?;
    // Several wall files (e.g. one .dat per airfoil element) are merged, then oriented so that
    // the fluid is on the left of every line (SPEC.md §2).
    let inputs = args.io.read_inputs()?;
    let name = inputs.iter().map(|i| i.name.as_str()).collect::<Vec<_>>().join(", ");
    let mut walls = if inputs.len() == 1 {
        inputs.into_iter().next().map(|i| i.mesh).unwrap_or_default()
    } else {
        formats::orient::merge_walls(inputs.into_iter().map(|i| i.mesh).collect())
            .map_err(|e| StageError::input(&name, e))?
    };
    formats::orient::orient_walls(&mut walls).map_err(|e| StageError::input(&name, e))?;
    let input = common::Input { name, mesh: walls };
    let options = NormalsOptions {
        farfield: args.farfield.unwrap_or(20.0),
        max_segment: args.max_segment,
        fan: FanOptions { fan_angle: args.fan_angle.to_radians(), fan_step: args.fan_step.to_radians() },
    };
    let (front, report) = compute_front(&input.mesh, &options).map_err(|e| StageError::input(&input.name, e))?;
    let virtual_segments: usize = report.fans.iter().map(|f| f.virtual_segments).sum();
    let turns = report.fans.iter().map(|f| f.turn.to_degrees());
    let (lo, hi) = turns.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| (lo.min(t), hi.max(t)));
    log.info(format!(
        "{} wall loops, {} wall vertices, {virtual_segments} virtual segments at {} corners{}",
        report.loops,
        report.wall_vertices,
        report.fans.len(),
        if report.fans.is_empty() { String::new() } else { format!(" (turning {lo:.1}° to {hi:.1}°)") }
    ));
    if report.frame_made {
        log.info(format!("no far field in the input: made a frame {} × the walls' extent", options.farfield));
    } else if args.farfield.is_some() {
        log.info("the input has a far field: --farfield ignored");
    }
    args.io.write_mesh(&front)
}
