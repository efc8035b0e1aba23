//! bl-initial: the thin initial layer mesh along the normals.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// the thin initial layer mesh along the normals.
#[derive(Parser, Debug)]
#[command(name = "bl-initial", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-initial", || {
        let _ = &args.io;
        common::not_built_yet("bl-initial", 3)
    })
}
