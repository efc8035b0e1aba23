//! bl-target: per layer cell the target widths (2D) or scales (3D), bottom and top, and height.
//!
//! `bl-target INITIAL [-o target.vtu] [--width-rule offset|eq1] [--smoothing-passes P]
//! [--min-width F] [--first-height H] [--growth R] [--retention B]`

// `!(x > 0.0)` is meant: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;
#[path = "common/file_parameters.rs"]
mod file_parameters;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::formats::parameter;
use blmesh::target::{compute_targets, TargetOptions, WidthRule};
use clap::{Parser, ValueEnum};
use common::{CommandError, InFile, Log};
use file_parameters::resolve_parameter;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Rule {
    /// The width of the wall segment offset along its normals by the layer's height (wider over
    /// convex walls, narrower over concave ones), Laplace-smoothed more towards the top
    Offset,
    /// The paper's eq. 1: from the wall length to its Laplace-smoothed value
    Eq1,
}

impl From<Rule> for WidthRule {
    fn from(rule: Rule) -> WidthRule {
        match rule {
            Rule::Offset => WidthRule::Offset,
            Rule::Eq1 => WidthRule::Eq1,
        }
    }
}

impl From<WidthRule> for Rule {
    fn from(rule: WidthRule) -> Rule {
        match rule {
            WidthRule::Offset => Rule::Offset,
            WidthRule::Eq1 => Rule::Eq1,
        }
    }
}

/// Target widths and heights of the layer cells.
#[derive(Parser, Debug)]
#[command(name = "bl-target", version)]
struct Args {
    #[command(flatten)]
    io: stage_io::IoArgs,
    /// How the target width varies with height
    #[arg(long, value_enum, default_value_t = Rule::from(TargetOptions::default().width_rule))]
    width_rule: Rule,
    /// Laplace smoothing passes along the front
    #[arg(long, value_name = "P", default_value_t = TargetOptions::default().smoothing_passes)]
    smoothing_passes: usize,
    /// Smallest target width as a fraction of the wall segment (concave corners); in 3D the
    /// smallest linear scale of a facet's target
    #[arg(long, value_name = "F", default_value_t = TargetOptions::default().min_width)]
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

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-target", quiet: args.io.quiet };
    if !(args.min_width >= 0.0) {
        return Err(CommandError::usage("--min-width must be non-negative"));
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let mut mesh = input.mesh;
    if let (Some(n), Some(&file)) = (args.layers, mesh.parameters.get(parameter::LAYERS)) {
        if n as f64 != file {
            return Err(CommandError::usage(format!(
                "--layers {n}: the initial mesh has {file} layers; rerun bl-initial to change the count"
            )));
        }
    }
    resolve_parameter(log, &mut mesh, parameter::FIRST_HEIGHT, args.first_height);
    resolve_parameter(log, &mut mesh, parameter::GROWTH, args.growth);
    resolve_parameter(log, &mut mesh, parameter::RETENTION, args.retention);
    let options = TargetOptions {
        width_rule: args.width_rule.into(),
        smoothing_passes: args.smoothing_passes,
        min_width: args.min_width,
    };
    let target = compute_targets(&mesh, &options).in_file(&input.name)?;
    if target.cell_data.contains_key(blmesh::formats::names::TARGET_SCALE) {
        log.info(format!("targets for {} layer cells (offset area rule)", count_layer_cells(&target)));
    } else {
        log.info(format!("targets for {} layer cells ({:?} width rule)", count_layer_cells(&target), args.width_rule));
    }
    args.io.write_mesh(&target)
}

fn count_layer_cells(mesh: &blmesh::formats::Mesh) -> usize {
    mesh.cell_int(blmesh::formats::names::REGION).map_or(0, |r| r.iter().filter(|&&c| c == 1 || c == 2).count())
}
