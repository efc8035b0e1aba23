//! bl-target: the target rectangle of every layer cell.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// the target rectangle of every layer cell.
#[derive(Parser, Debug)]
#[command(name = "bl-target", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-target", || {
        let _ = &args.io;
        common::not_built_yet("bl-target", 3)
    })
}
