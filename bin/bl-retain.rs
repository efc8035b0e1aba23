//! bl-retain: drops the air mesh and the retention layer, merges coincident virtual wall copies
//! and writes the cavity boundary (the top front) as front lines (2D) or front triangles and
//! strip quads (3D).
//!
//! `bl-retain [ITERATED.vtu] [-o retained.vtu] [-q]`

mod common;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::formats::Region;
use blmesh::retain::column_splitting::{split_long_front_columns, DEFAULT_SPLIT_RATIO};
use blmesh::quality::passage::narrowest_passage;
use blmesh::retain::retain;
use clap::Parser;
use common::{CommandError, InFile, Log};
use std::process::ExitCode;

/// Drops the air mesh and the retention layer; writes the layers and the cavity boundary.
#[derive(Parser, Debug)]
#[command(name = "bl-retain", version)]
struct Args {
    #[command(flatten)]
    io: stage_io::IoArgs,
    /// Split (from the top down to the wall, so no hanging node) every layer column whose top
    /// edge is longer than RATIO times the gap in front of it, so that the fill keeps its angles
    /// in narrow passages (front edges over a gap g make fill angles of about atan(g / edge)).
    /// 0: never split. 2D only.
    #[arg(long, value_name = "RATIO", default_value_t = DEFAULT_SPLIT_RATIO)]
    split_ratio: f64,
}

fn main() -> ExitCode {
    common::run("bl-retain", stage)
}

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-retain", quiet: args.io.quiet };
    if !(args.split_ratio >= 0.0) || !args.split_ratio.is_finite() {
        return Err(CommandError::usage("--split-ratio must be finite and >= 0"));
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let mut mesh = retain(&input.mesh).in_file(&input.name)?;
    if mesh.dimension == 3 {
        if args.split_ratio != DEFAULT_SPLIT_RATIO {
            return Err(CommandError::input(&input.name, "--split-ratio: column splitting is 2D only, and this is a 3D mesh"));
        }
        let regions = mesh.regions().unwrap_or_default();
        let count = |r: Region| regions.iter().filter(|&&x| x == Some(r)).count();
        let quads = (0..mesh.cell_count())
            .filter(|&i| regions[i] == Some(Region::Front) && mesh.cell_types[i] == blmesh::formats::CellType::Quad)
            .count();
        log.info(format!(
            "{} layer cells, {} wall facets, {} front faces ({} strip quads), {} points (from {})",
            count(Region::WallLayer),
            count(Region::Wall),
            count(Region::Front),
            quads,
            mesh.point_count(),
            input.mesh.point_count()
        ));
        return args.io.write_mesh(&mesh);
    }
    let splits = split_long_front_columns(&mut mesh, args.split_ratio).in_file(&input.name)?;
    if splits.columns_split > 0 {
        log.info(format!(
            "narrow passages: {} columns split in {} rounds (front edges longer than {} x their gap)",
            splits.columns_split, splits.rounds, args.split_ratio
        ));
    }
    let regions = mesh.regions().unwrap_or_default();
    let count = |r: Region| regions.iter().filter(|&&x| x == Some(r)).count();
    log.info(format!(
        "{} layer cells, {} wall lines, {} front lines, {} points (from {}); narrowest passage {:.4e}",
        count(Region::WallLayer),
        count(Region::Wall),
        count(Region::Front),
        mesh.point_count(),
        input.mesh.point_count(),
        narrowest_passage(&mesh).and_then(|p| p.distance).unwrap_or(f64::INFINITY)
    ));
    args.io.write_mesh(&mesh)
}
