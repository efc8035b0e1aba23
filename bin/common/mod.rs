//! The command-line convention shared by the eight `bl-*` binaries (issue 2, item 6):
//!
//! `bl-X [INPUT...] [-o OUTPUT] [-q]`. INPUT `-` or absent = stdin, OUTPUT absent = stdout; pipes
//! carry the intermediate `.vtu`, files are typed by extension (`--format` / `--output-format`
//! override). Stages that write a mesh refuse a terminal on stdout. Exit 0 ok, 1 the algorithm
//! failed, 2 bad input or usage; every error is one line `bl-X: FILE: what is wrong`. Outputs are
//! written to a temporary file beside the target and renamed, so a failed or killed run never
//! leaves a partial file.
//!
//! Each binary includes this module with `mod common;`; not every binary uses every helper.
#![allow(dead_code)]

use blmesh::formats::{self, Format, Mesh};
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Name used for standard input and output in messages.
pub const STDIN: &str = "<stdin>";
pub const STDOUT: &str = "<stdout>";

/// Why a stage stopped: exit code 1 (the algorithm failed) or 2 (bad input or usage).
#[derive(Debug)]
pub struct StageError {
    pub exit_code: u8,
    /// The file the message is about, if any.
    pub file: Option<String>,
    pub message: String,
}

impl StageError {
    /// Bad input in `file` (exit 2).
    pub fn input(file: impl Into<String>, message: impl std::fmt::Display) -> StageError {
        StageError { exit_code: 2, file: Some(file.into()), message: message.to_string() }
    }
    /// Bad usage: a wrong flag or parameter (exit 2).
    pub fn usage(message: impl std::fmt::Display) -> StageError {
        StageError { exit_code: 2, file: None, message: message.to_string() }
    }
    /// The algorithm failed on valid input (exit 1).
    pub fn failed(message: impl std::fmt::Display) -> StageError {
        StageError { exit_code: 1, file: None, message: message.to_string() }
    }
    /// The algorithm failed on the given input file (exit 1).
    pub fn failed_on(file: impl Into<String>, message: impl std::fmt::Display) -> StageError {
        StageError { exit_code: 1, file: Some(file.into()), message: message.to_string() }
    }
}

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

/// One input read: its display name and its mesh.
pub struct Input {
    pub name: String,
    pub mesh: Mesh,
}

fn parse_format(name: &str) -> Result<Format, StageError> {
    Format::from_name(name).ok_or_else(|| StageError::usage(format!("unknown format '{name}'")))
}

impl IoArgs {
    /// Reads every input (stdin when there is none). Each mesh is validated.
    pub fn read_inputs(&self) -> Result<Vec<Input>, StageError> {
        let forced = self.format.as_deref().map(parse_format).transpose()?;
        if self.inputs.is_empty() {
            return Ok(vec![read_one(None, forced)?]);
        }
        let stdin_count = self.inputs.iter().filter(|p| p.as_os_str() == "-").count();
        if stdin_count > 1 {
            return Err(StageError::usage("stdin (-) given more than once"));
        }
        self.inputs
            .iter()
            .map(|p| read_one(if p.as_os_str() == "-" { None } else { Some(p) }, forced))
            .collect()
    }

    /// Reads exactly one input.
    pub fn read_single(&self) -> Result<Input, StageError> {
        if self.inputs.len() > 1 {
            return Err(StageError::usage(format!(
                "expects one input, got {}",
                self.inputs.len()
            )));
        }
        Ok(self.read_inputs()?.remove(0))
    }

    /// Name of the output for messages.
    pub fn output_name(&self) -> String {
        self.output.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| STDOUT.into())
    }

    /// Format the output will be written in.
    pub fn output_format(&self) -> Result<Format, StageError> {
        if let Some(f) = &self.output_format {
            return parse_format(f);
        }
        match &self.output {
            None => Ok(Format::Vtu),
            Some(p) => Format::from_path(p).ok_or_else(|| {
                StageError::usage(format!(
                    "{}: unknown output extension (use .vtu, .vtk, .msh, .su2 or --output-format)",
                    p.display()
                ))
            }),
        }
    }

    /// Fails early (before any work) when the output would go to a terminal or has an unknown
    /// type. Call it at the start of a stage that writes a mesh.
    pub fn check_output(&self) -> Result<(), StageError> {
        self.output_format()?;
        if self.output.is_none() && std::io::stdout().is_terminal() {
            return Err(StageError::usage(
                "refusing to write a mesh to a terminal: give -o FILE or pipe the output",
            ));
        }
        Ok(())
    }

    /// Validates and writes `mesh` to the output (temp file + rename, or stdout).
    pub fn write_mesh(&self, mesh: &Mesh) -> Result<(), StageError> {
        mesh.validate()
            .map_err(|e| StageError::failed(format!("internal error, output mesh invalid: {e}")))?;
        let format = self.output_format()?;
        let bytes = formats::write(mesh, format)
            .map_err(|e| StageError::failed_on(self.output_name(), e))?;
        match &self.output {
            Some(path) => write_atomically(path, &bytes),
            None => {
                self.check_output()?;
                let mut out = std::io::stdout().lock();
                out.write_all(&bytes)
                    .and_then(|_| out.flush())
                    .map_err(|e| StageError::failed_on(STDOUT, e))
            }
        }
    }
}

fn read_one(path: Option<&PathBuf>, forced: Option<Format>) -> Result<Input, StageError> {
    let (name, bytes, format) = match path {
        None => {
            let mut bytes = Vec::new();
            std::io::stdin()
                .lock()
                .read_to_end(&mut bytes)
                .map_err(|e| StageError::input(STDIN, e))?;
            (STDIN.to_string(), bytes, forced.unwrap_or(Format::Vtu))
        }
        Some(p) => {
            let name = p.display().to_string();
            let format = match forced {
                Some(f) => f,
                None => Format::from_path(p).ok_or_else(|| {
                    StageError::input(&name, "unknown file extension (use --format)")
                })?,
            };
            let bytes = std::fs::read(p).map_err(|e| StageError::input(&name, e))?;
            (name, bytes, format)
        }
    };
    if bytes.is_empty() {
        return Err(StageError::input(name, "empty file"));
    }
    let mesh = formats::read(&bytes, format).map_err(|e| StageError::input(&name, e))?;
    mesh.validate().map_err(|e| StageError::input(&name, e))?;
    Ok(Input { name, mesh })
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), StageError> {
    let name = path.display().to_string();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".blmesh-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| StageError::failed_on(&name, e))?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| StageError::failed_on(&name, e))?;
    tmp.persist(path).map_err(|e| StageError::failed_on(&name, e.error))?;
    Ok(())
}

/// Progress and notices on stderr, silenced by `-q`.
#[derive(Clone, Copy)]
pub struct Log {
    pub program: &'static str,
    pub quiet: bool,
}

impl Log {
    pub fn info(&self, message: impl std::fmt::Display) {
        if !self.quiet {
            eprintln!("{}: {message}", self.program);
        }
    }
}

/// Takes a parameter from the command line if given (saying on stderr when it overrides the
/// file's value), else from the file's parameters; records the result in the mesh.
pub fn resolve_parameter(
    log: Log,
    mesh: &mut Mesh,
    key: &str,
    flag: Option<f64>,
) -> Option<f64> {
    let from_file = mesh.parameters.get(key).copied();
    let value = match (flag, from_file) {
        (Some(v), Some(old)) if v != old => {
            log.info(format!("--{} {v} overrides the file's {old}", key.replace('_', "-")));
            Some(v)
        }
        (Some(v), _) => Some(v),
        (None, old) => old,
    };
    if let Some(v) = value {
        mesh.parameters.insert(key.to_string(), v);
    }
    value
}

/// A stage's `main`: parses its arguments (`T`), runs `stage`, prints a failure as one line
/// `program: FILE: message` and maps it to the exit code. A panic is a bug; it is still reported
/// as one line (exit 1) instead of a backtrace.
pub fn run<T: clap::Parser>(program: &'static str, stage: impl FnOnce(&T) -> Result<(), StageError>) -> ExitCode {
    let args = match parse_args::<T>(program) {
        Ok(args) => args,
        Err(code) => return code,
    };
    std::panic::set_hook(Box::new(move |info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let place = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("{program}: internal error (a bug, please report it): {what}{place}");
    }));
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| stage(&args))) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            match &e.file {
                Some(f) => eprintln!("{program}: {f}: {}", e.message),
                None => eprintln!("{program}: {}", e.message),
            }
            ExitCode::from(e.exit_code)
        }
        Err(_) => ExitCode::from(1),
    }
}

/// Parses the command line. A usage error becomes one line `program: what is wrong` with exit 2
/// (clap's own report spans several lines); `--help` and `--version` print as usual, exit 0.
fn parse_args<T: clap::Parser>(program: &'static str) -> Result<T, ExitCode> {
    T::try_parse().map_err(|e| {
        use clap::error::ErrorKind;
        match e.kind() {
            ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let _ = e.print();
                ExitCode::SUCCESS
            }
            _ => {
                let text = e.to_string();
                let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("bad usage");
                eprintln!("{program}: {} (see --help)", first.trim_start_matches("error: ").trim());
                ExitCode::from(2)
            }
        }
    })
}
