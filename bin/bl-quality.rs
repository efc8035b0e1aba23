//! bl-quality: quality report of any stage's mesh.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// quality report of any stage's mesh.
#[derive(Parser, Debug)]
#[command(name = "bl-quality", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-quality", || {
        let _ = &args.io;
        common::not_built_yet("bl-quality", 2)
    })
}
