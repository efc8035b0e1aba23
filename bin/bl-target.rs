//! bl-target: per layer cell the target widths (bottom, top) and height.
//!
//! `bl-target INITIAL [-o target.vtu] [--width-rule offset|eq1] [--smoothing-passes P]
//! [--min-width F] [--first-height H] [--growth R] [--retention B]`

// `!(x > 0.0)` is meant: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use blmesh::formats::parameter;
use blmesh::target::{compute_targets, TargetOptions, WidthRule};
use clap::{Parser, ValueEnum};
use common::{resolve_parameter, Log, StageError};
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Rule {
    /// The wall segment offset by the layer's height, smoothed towards the top (DESIGN.md)
    Offset,
    /// The paper's eq. 1: from the wall length to its Laplace-smoothed value
    Eq1,
}

/// Target widths and heights of the layer cells.
#[derive(Parser, Debug)]
#[command(name = "bl-target", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
    /// How the target width varies with height
    #[arg(long, value_enum, default_value = "offset")]
    width_rule: Rule,
    /// Laplace smoothing passes along the front
    #[arg(long, value_name = "P", default_value_t = 10)]
    smoothing_passes: usize,
    /// Smallest target width as a fraction of the wall segment (concave corners)
    #[arg(long, value_name = "F", default_value_t = 0.1)]
    min_width: f64,
    /// Override the file's first-layer height α
    #[arg(long, value_name = "H")]
    first_height: Option<f64>,
    /// Override the file's growth ratio γ
    #[arg(long, value_name = "R")]
    growth: Option<f64>,
    /// Override the file's retention ratio β
    #[arg(long, value_name = "BETA")]
    retention: Option<f64>,
    /// Must match the file's layer count (the layout fixes it; rerun bl-initial to change it)
    #[arg(long, value_name = "N")]
    layers: Option<usize>,
}

fn main() -> ExitCode {
    common::run("bl-target", stage)
}

fn stage(args: &Args) -> Result<(), StageError> {
    let log = Log { program: "bl-target", quiet: args.io.quiet };
    if !(args.min_width >= 0.0) {
        return Err(StageError::usage("--min-width must be non-negative"));
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let mut mesh = input.mesh;
    if let (Some(n), Some(&file)) = (args.layers, mesh.parameters.get(parameter::LAYERS)) {
        if n as f64 != file {
            return Err(StageError::usage(format!(
                "--layers {n}: the initial mesh has {file} layers; rerun bl-initial to change the count"
            )));
        }
    }
    resolve_parameter(log, &mut mesh, parameter::FIRST_HEIGHT, args.first_height);
    resolve_parameter(log, &mut mesh, parameter::GROWTH, args.growth);
    resolve_parameter(log, &mut mesh, parameter::RETENTION, args.retention);
    let options = TargetOptions {
        width_rule: match args.width_rule {
            Rule::Offset => WidthRule::Offset,
            Rule::Eq1 => WidthRule::Eq1,
        },
        smoothing_passes: args.smoothing_passes,
        min_width: args.min_width,
    };
    let target = compute_targets(&mesh, &options).map_err(|e| StageError::input(&input.name, e))?;
    log.info(format!("targets for {} layer cells ({:?} width rule)", count_layer_cells(&target), args.width_rule));
    args.io.write_mesh(&target)
}

fn count_layer_cells(mesh: &blmesh::formats::Mesh) -> usize {
    mesh.cell_int(blmesh::formats::names::REGION).map_or(0, |r| r.iter().filter(|&&c| c == 1 || c == 2).count())
}
