//! bl-iterate: rigid-mapping iterations growing the layers to their target.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// rigid-mapping iterations growing the layers to their target.
#[derive(Parser, Debug)]
#[command(name = "bl-iterate", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-iterate", || {
        let _ = &args.io;
        common::not_built_yet("bl-iterate", 4)
    })
}
