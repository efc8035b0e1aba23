//! The command-line convention shared by the eight `bl-*` binaries:
//!
//! `bl-X [INPUT...] [-o OUTPUT] [-q]`. INPUT `-` or absent = stdin, OUTPUT absent = stdout; pipes
//! carry the intermediate `.vtu`, files are typed by extension (`--format` / `--output-format`
//! override). Stages that write a mesh refuse a terminal on stdout. Exit 0 ok, 1 the algorithm
//! failed, 2 bad input or usage; every error is one line `bl-X: FILE: what is wrong`. Outputs are
//! written to a temporary file beside the target and renamed, so a failed or killed run never
//! leaves a partial file.
//!
//! Every binary includes this module (`mod common;`); the helpers only some of them need are
//! beside it and included by those: `stage_io.rs` (the input/output flags of the seven stages that
//! write a mesh) and `file_parameters.rs` (layer parameters taken from the flags or the file).

use blmesh::error::{ErrorKind, StageError};
use blmesh::formats::{self, Format, FormatError, Mesh};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Name used for standard input in messages.
pub const STDIN: &str = "<stdin>";

/// Why a command stopped: exit code 1 (the algorithm failed) or 2 (bad input or usage), and the
/// line it prints.
#[derive(Debug)]
pub struct CommandError {
    pub exit_code: u8,
    /// The file the message is about, if any.
    pub file: Option<String>,
    pub message: String,
}

/// The exit code of a library error.
fn exit_code(kind: ErrorKind) -> u8 {
    match kind {
        ErrorKind::BadInput => 2,
        ErrorKind::Failed => 1,
    }
}

impl CommandError {
    /// Bad input in `file` (exit 2).
    pub fn input(file: impl Into<String>, message: impl std::fmt::Display) -> CommandError {
        CommandError { exit_code: 2, file: Some(file.into()), message: message.to_string() }
    }
    /// Bad usage: a wrong flag or parameter (exit 2).
    pub fn usage(message: impl std::fmt::Display) -> CommandError {
        CommandError { exit_code: 2, file: None, message: message.to_string() }
    }
    /// The command failed on `file`: writing it, or a check the user asked for (exit 1).
    pub fn failed_on(file: impl Into<String>, message: impl std::fmt::Display) -> CommandError {
        CommandError { exit_code: 1, file: Some(file.into()), message: message.to_string() }
    }
}

/// A library error becomes a usage error (no file) with its own exit code.
impl From<StageError> for CommandError {
    fn from(error: StageError) -> CommandError {
        CommandError { exit_code: exit_code(error.kind), file: None, message: error.message }
    }
}

/// Names the file a library error is about: `stage(&input.mesh).in_file(&input.name)?`.
pub trait InFile<T> {
    fn in_file(self, file: &str) -> Result<T, CommandError>;
}

impl<T> InFile<T> for Result<T, StageError> {
    fn in_file(self, file: &str) -> Result<T, CommandError> {
        self.map_err(|e| CommandError { file: Some(file.to_string()), ..CommandError::from(e) })
    }
}

/// A file the readers refuse is bad input.
impl<T> InFile<T> for Result<T, FormatError> {
    fn in_file(self, file: &str) -> Result<T, CommandError> {
        self.map_err(|e| CommandError::input(file, e))
    }
}

/// One input read: its display name and its mesh.
pub struct Input {
    pub name: String,
    pub mesh: Mesh,
}

pub fn parse_format(name: &str) -> Result<Format, CommandError> {
    Format::from_name(name).ok_or_else(|| CommandError::usage(format!("unknown format '{name}'")))
}

/// Reads every input of `paths` (stdin when there is none or for `-`), in the `format` given or
/// by extension. Each mesh is validated.
pub fn read_inputs(paths: &[PathBuf], format: Option<&str>) -> Result<Vec<Input>, CommandError> {
    let forced = format.map(parse_format).transpose()?;
    if paths.is_empty() {
        return Ok(vec![read_one(None, forced)?]);
    }
    let stdin_count = paths.iter().filter(|p| p.as_os_str() == "-").count();
    if stdin_count > 1 {
        return Err(CommandError::usage("stdin (-) given more than once"));
    }
    paths.iter().map(|p| read_one(if p.as_os_str() == "-" { None } else { Some(p) }, forced)).collect()
}

/// Reads exactly one input (see [`read_inputs`]).
pub fn read_single(paths: &[PathBuf], format: Option<&str>) -> Result<Input, CommandError> {
    if paths.len() > 1 {
        return Err(CommandError::usage(format!("expects one input, got {}", paths.len())));
    }
    Ok(read_inputs(paths, format)?.remove(0))
}

fn read_one(path: Option<&PathBuf>, forced: Option<Format>) -> Result<Input, CommandError> {
    let (name, bytes, format) = match path {
        None => {
            let mut bytes = Vec::new();
            std::io::stdin().lock().read_to_end(&mut bytes).map_err(|e| CommandError::input(STDIN, e))?;
            (STDIN.to_string(), bytes, forced.unwrap_or(Format::Vtu))
        }
        Some(p) => {
            let name = p.display().to_string();
            let format = match forced {
                Some(f) => f,
                None => Format::from_path(p)
                    .ok_or_else(|| CommandError::input(&name, "unknown file extension (use --format)"))?,
            };
            let bytes = std::fs::read(p).map_err(|e| CommandError::input(&name, e))?;
            (name, bytes, format)
        }
    };
    if bytes.is_empty() {
        return Err(CommandError::input(name, "empty file"));
    }
    let mesh = formats::read(&bytes, format).in_file(&name)?;
    mesh.validate().map_err(|e| CommandError::input(&name, e))?;
    Ok(Input { name, mesh })
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CommandError> {
    let name = path.display().to_string();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".blmesh-").suffix(".tmp");
    // Created as any Unix tool creates its output: 0666 less the umask (tempfile's own default
    // is 0600, which the rename would carry over to the result).
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder
        .tempfile_in(dir)
        .map_err(|e| CommandError::failed_on(&name, e))?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| CommandError::failed_on(&name, e))?;
    tmp.persist(path).map_err(|e| CommandError::failed_on(&name, e.error))?;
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

/// A stage's `main`: parses its arguments (`T`), runs `stage`, prints a failure as one line
/// `program: FILE: message` and maps it to the exit code. A panic is a bug; it is still reported
/// as one line (exit 1) instead of a backtrace.
pub fn run<T: clap::Parser>(program: &'static str, stage: impl FnOnce(&T) -> Result<(), CommandError>) -> ExitCode {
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
