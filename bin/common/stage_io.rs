//! The input/output flags of the seven stages that write a mesh (every binary but bl-quality),
//! included by each of them with `#[path = "common/stage_io.rs"] mod stage_io;`.

use crate::common::{self, CommandError, Input};
use blmesh::formats::{self, Format, Mesh};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Name used for standard output in messages.
const STDOUT: &str = "<stdout>";

/// Input/output flags every stage takes.
#[derive(clap::Args, Debug, Clone)]
pub struct IoArgs {
    /// Input files; `-` or none reads the intermediate .vtu from stdin.
    pub inputs: Vec<PathBuf>,
    /// Output file (format by extension); none writes the intermediate .vtu to stdout.
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    pub output: Option<PathBuf>,
    /// Input format, overriding the extension (vtu, vtk, wrl, poly, dat, stl, obj, gltf, glb).
    #[arg(long, value_name = "FMT")]
    pub format: Option<String>,
    /// Output format, overriding the extension (vtu, vtk, msh, su2).
    #[arg(long, value_name = "FMT")]
    pub output_format: Option<String>,
    /// No progress on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

impl IoArgs {
    /// Reads exactly one input (stdin when there is none), validated.
    pub fn read_single(&self) -> Result<Input, CommandError> {
        common::read_single(&self.inputs, self.format.as_deref())
    }

    /// Name of the output for messages.
    fn output_name(&self) -> String {
        self.output.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| STDOUT.into())
    }

    /// Format the output will be written in.
    fn output_format(&self) -> Result<Format, CommandError> {
        if let Some(f) = &self.output_format {
            return common::parse_format(f);
        }
        match &self.output {
            None => Ok(Format::Vtu),
            Some(p) => Format::from_path(p).ok_or_else(|| {
                CommandError::usage(format!(
                    "{}: unknown output extension (use .vtu, .vtk, .msh, .su2 or --output-format)",
                    p.display()
                ))
            }),
        }
    }

    /// Fails early (before any work) when the output would go to a terminal or has an unknown
    /// type. Call it at the start of a stage that writes a mesh.
    pub fn check_output(&self) -> Result<(), CommandError> {
        self.output_format()?;
        if self.output.is_none() && std::io::stdout().is_terminal() {
            return Err(CommandError::usage(
                "refusing to write a mesh to a terminal: give -o FILE or pipe the output",
            ));
        }
        Ok(())
    }

    /// Validates and writes `mesh` to the output (temp file + rename, or stdout).
    pub fn write_mesh(&self, mesh: &Mesh) -> Result<(), CommandError> {
        mesh.validate().map_err(|e| CommandError {
            exit_code: 1,
            file: None,
            message: format!("internal error, output mesh invalid: {e}"),
        })?;
        let format = self.output_format()?;
        let bytes = formats::write(mesh, format).map_err(|e| CommandError::failed_on(self.output_name(), e))?;
        match &self.output {
            Some(path) => common::write_atomically(path, &bytes),
            None => {
                self.check_output()?;
                let mut out = std::io::stdout().lock();
                out.write_all(&bytes).and_then(|_| out.flush()).map_err(|e| CommandError::failed_on(STDOUT, e))
            }
        }
    }
}
