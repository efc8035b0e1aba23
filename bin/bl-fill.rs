//! bl-fill: isotropic fill between the top front and the far field.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// isotropic fill between the top front and the far field.
#[derive(Parser, Debug)]
#[command(name = "bl-fill", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-fill", || {
        let _ = &args.io;
        common::not_built_yet("bl-fill", 5)
    })
}
