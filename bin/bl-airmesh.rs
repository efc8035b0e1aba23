//! bl-airmesh: the air mesh between the outer front and the frame.

mod common;

use clap::Parser;
use std::process::ExitCode;

/// the air mesh between the outer front and the frame.
#[derive(Parser, Debug)]
#[command(name = "bl-airmesh", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-airmesh", || {
        let _ = &args.io;
        common::not_built_yet("bl-airmesh", 4)
    })
}
