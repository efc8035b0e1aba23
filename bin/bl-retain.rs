//! bl-retain: drops the air mesh and the retention layer.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// drops the air mesh and the retention layer.
#[derive(Parser, Debug)]
#[command(name = "bl-retain", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-retain", || {
        let _ = &args.io;
        common::not_built_yet("bl-retain", 5)
    })
}
