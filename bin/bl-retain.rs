//! bl-retain: drops the air mesh and the retention layer, merges coincident virtual wall copies
//! and writes the cavity boundary (the top front) as front lines.
//!
//! `bl-retain [ITERATED.vtu] [-o retained.vtu] [-q]`

mod common;

use blmesh::formats::Region;
use blmesh::retain::{narrowest_passage, retain};
use clap::Parser;
use common::{Log, StageError};
use std::process::ExitCode;

/// Drops the air mesh and the retention layer; writes the layers and the cavity boundary.
#[derive(Parser, Debug)]
#[command(name = "bl-retain", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    common::run("bl-retain", stage)
}

fn stage(args: &Args) -> Result<(), StageError> {
    let log = Log { program: "bl-retain", quiet: args.io.quiet };
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let mesh = retain(&input.mesh).map_err(|e| StageError::input(&input.name, e))?;
    let regions = mesh.regions().unwrap_or_default();
    let count = |r: Region| regions.iter().filter(|&&x| x == Some(r)).count();
    log.info(format!(
        "{} layer cells, {} wall lines, {} front lines, {} points (from {}); narrowest passage {:.4e}",
        count(Region::WallLayer),
        count(Region::Wall),
        count(Region::Front),
        mesh.point_count(),
        input.mesh.point_count(),
        narrowest_passage(&mesh)
    ));
    args.io.write_mesh(&mesh)
}
