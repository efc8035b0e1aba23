//! bl-airmesh: the air mesh between the outer front (top of the retention layer) and the frame
//! (the far field carried in the file).
//!
//! `bl-airmesh [LAYERS.vtu] [-o air.vtu] [-q]`

mod common;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::air::air_mesh_2d::{air_quality, build_air_mesh};
use blmesh::formats::Region;
use clap::Parser;
use common::{CommandError, InFile, Log};
use std::process::ExitCode;

/// The air mesh between the outer front and the frame (constrained Delaunay, no new vertex).
#[derive(Parser, Debug)]
#[command(name = "bl-airmesh", version)]
struct Args {
    #[command(flatten)]
    io: stage_io::IoArgs,
}

fn main() -> ExitCode {
    common::run("bl-airmesh", stage)
}

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-airmesh", quiet: args.io.quiet };
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let mesh = build_air_mesh(&input.mesh).in_file(&input.name)?;
    let regions = mesh.regions().unwrap_or_default();
    let air: Vec<[usize; 3]> = (0..mesh.cell_count())
        .filter(|&i| regions[i] == Some(Region::Air))
        .map(|i| [mesh.cell(i)[0], mesh.cell(i)[1], mesh.cell(i)[2]])
        .collect();
    let q = air_quality(&mesh.points, &air);
    log.info(format!(
        "{} air triangles, smallest angle {:.3}°, smallest shape quality {:.3e}",
        air.len(),
        q.min_angle_deg,
        q.min_shape
    ));
    args.io.write_mesh(&mesh)
}
