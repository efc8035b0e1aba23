//! bl-quality: the quality report of any stage's mesh (issue 2 item 5; keys documented in
//! `src/quality/report.rs`).
//!
//! `bl-quality [INPUT] [--json FILE] [--fail-on-inverted] [-q]` prints a short table on stdout;
//! `--json FILE` writes the report (`--json -`: the JSON on stdout instead of the table);
//! `--fail-on-inverted` exits 1 when any cell is inverted, after writing the report.

mod common;

use blmesh::quality;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Quality report of any stage's mesh: a table on stdout, the full report as JSON.
#[derive(Parser, Debug)]
#[command(name = "bl-quality", version)]
struct Args {
    /// Input mesh; `-` or none reads the intermediate .vtu from stdin.
    input: Option<PathBuf>,
    /// Input format, overriding the extension (vtu, vtk, wrl, poly, dat, stl, obj, gltf, glb).
    #[arg(long, value_name = "FMT")]
    format: Option<String>,
    /// Write the report as JSON to FILE (`-` = stdout, replacing the table).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Exit 1 when any cell is inverted.
    #[arg(long)]
    fail_on_inverted: bool,
    /// No notices on stderr.
    #[arg(short, long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    common::run("bl-quality", || {
        let io = common::IoArgs {
            inputs: args.input.iter().cloned().collect(),
            output: None,
            format: args.format.clone(),
            output_format: None,
            quiet: args.quiet,
        };
        let log = common::Log { program: "bl-quality", quiet: args.quiet };
        let input = io.read_single()?;
        let report = quality::measure(&input.mesh).map_err(|e| common::StageError::input(&input.name, e))?;

        let json_to_stdout = args.json.as_ref().is_some_and(|p| p.as_os_str() == "-");
        match &args.json {
            Some(_) if json_to_stdout => println!("{}", report.to_json()),
            Some(path) => {
                common::write_atomically(path, format!("{}\n", report.to_json()).as_bytes())?;
                log.info(format!("report written to {}", path.display()));
            }
            None => {}
        }
        if !json_to_stdout {
            print!("{}", report.table());
        }
        if args.fail_on_inverted && report.has_inverted() {
            return Err(common::StageError::failed_on(
                &input.name,
                format!("{} inverted cells (first: {:?})", report.inverted.total, report.inverted.first_cells),
            ));
        }
        Ok(())
    })
}
