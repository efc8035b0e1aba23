//! bl-normals: marching normals (and virtual fan segments) on the walls.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// marching normals (and virtual fan segments) on the walls.
#[derive(Parser, Debug)]
#[command(name = "bl-normals", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-normals", || {
        let _ = &args.io;
        common::not_built_yet("bl-normals", 3)
    })
}
