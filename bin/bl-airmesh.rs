//! bl-airmesh: the air mesh between the outer front (top of the retention layer) and the frame
//! (the far field carried in the file).
//!
//! `bl-airmesh [LAYERS.vtu] [-o air.vtu] [-q] [--tetgen PATH] [--radius-edge R] [--tetgen-switches S]`

mod common;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::air::{air_mesh_3d, build_air, AirOptions};
use blmesh::mesher::tetgen::TetgenOptions;
use clap::Parser;
use common::{CommandError, InFile, Log};
use std::path::PathBuf;
use std::process::ExitCode;

/// The air mesh between the outer front and the frame: in 2D the constrained Delaunay
/// triangulation (no new vertex), in 3D TetGen's tetrahedra (every front and far-field triangle
/// kept as a face, points added inside the air only).
#[derive(Parser, Debug)]
#[command(name = "bl-airmesh", version)]
struct Args {
    #[command(flatten)]
    io: stage_io::IoArgs,
    /// 3D: the TetGen program (Debian's `tetgen`), run as a separate process.
    #[arg(long, value_name = "PATH", default_value = "tetgen")]
    tetgen: PathBuf,
    /// 3D: TetGen's radius-edge ratio bound for the air tets (-q); 0 adds no quality points.
    #[arg(long, value_name = "R", default_value_t = air_mesh_3d::RADIUS_EDGE)]
    radius_edge: f64,
    /// 3D: further TetGen switches, appended to -pYzQF and the bound (e.g. "-O7").
    #[arg(long, value_name = "S", default_value = "", allow_hyphen_values = true)]
    tetgen_switches: String,
}

fn main() -> ExitCode {
    common::run("bl-airmesh", stage)
}

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-airmesh", quiet: args.io.quiet };
    if !(args.radius_edge == 0.0 || args.radius_edge >= 1.0) {
        return Err(CommandError::usage("--radius-edge must be 0 (no bound) or a number ≥ 1"));
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let options = AirOptions {
        tetgen: TetgenOptions {
            program: args.tetgen.clone(),
            quality: (args.radius_edge > 0.0).then_some(args.radius_edge),
            max_volume: None,
            extra_switches: args.tetgen_switches.clone(),
        },
    };
    let (mesh, report) = build_air(&input.mesh, &options).in_file(&input.name)?;
    log.info(report.to_string());
    args.io.write_mesh(&mesh)
}
