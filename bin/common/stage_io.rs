//! The input/output flags of the seven stages that write a mesh (every binary but bl-quality),
//! included by each of them with `#[path = "common/stage_io.rs"] mod stage_io;`.

use crate::common::{self, CommandError, Input};
use blmesh::formats::foam::{self, CaseFile};
use blmesh::formats::{self, Format, Mesh};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Name used for standard output in messages.
const STDOUT: &str = "<stdout>";

/// Input/output flags every stage takes.
#[derive(clap::Args, Debug, Clone)]
pub struct IoArgs {
    /// Input files; `-` or none reads the intermediate .vtu from stdin.
    pub inputs: Vec<PathBuf>,
    /// Output file (format by extension; a directory DIR/constant/polyMesh is an OpenFOAM case);
    /// none writes the intermediate .vtu to stdout.
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    pub output: Option<PathBuf>,
    /// Input format, overriding the extension (vtu, vtk, wrl, poly, dat, stl, obj, gltf, glb).
    #[arg(long, value_name = "FMT")]
    pub format: Option<String>,
    /// Output format, overriding the extension (vtu, vtk, msh, msh2, su2, foam: -o is the case
    /// directory or its constant/polyMesh).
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
                    "{}: unknown output extension (use .vtu, .vtk, .msh, .su2, DIR/constant/polyMesh or --output-format)",
                    p.display()
                ))
            }),
        }
    }

    /// Fails early (before any work) when the output would go to a terminal or has an unknown
    /// type. Call it at the start of a stage that writes a mesh.
    pub fn check_output(&self) -> Result<(), CommandError> {
        if self.output_format()? == Format::Foam && self.output.is_none() {
            return Err(CommandError::usage("an OpenFOAM case is a directory: give -o DIR/constant/polyMesh"));
        }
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
        if format == Format::Foam {
            return self.write_foam_case(mesh);
        }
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

    /// Writes the OpenFOAM case of `mesh`. An output named `polyMesh` is the polyMesh directory
    /// (its case is the parent of `constant`, if it is one); any other is the case directory. The
    /// polyMesh replaces an old one whole ([`replace_directory`]); the system files are added to
    /// the case only where missing, so a user's own are kept.
    fn write_foam_case(&self, mesh: &Mesh) -> Result<(), CommandError> {
        let Some(output) = &self.output else {
            return Err(CommandError::usage("an OpenFOAM case is a directory: give -o DIR/constant/polyMesh"));
        };
        let name = self.output_name();
        let files = foam::poly_mesh_files(mesh).map_err(|e| CommandError::failed_on(&name, e))?;
        let (poly_mesh, case) = if output.file_name().is_some_and(|n| n == "polyMesh") {
            let constant = output.parent().filter(|p| p.file_name().is_some_and(|n| n == "constant"));
            (output.clone(), constant.map(|c| c.parent().unwrap_or(Path::new("")).to_path_buf()))
        } else {
            (output.join("constant").join("polyMesh"), Some(output.clone()))
        };
        let failed = |e: std::io::Error| CommandError::failed_on(&name, e);
        replace_directory(&poly_mesh, &files).map_err(failed)?;
        if let Some(case) = case {
            let system = case.join("system");
            std::fs::create_dir_all(&system).map_err(failed)?;
            for file in foam::case_skeleton() {
                let path = system.join(file.name);
                if !path.exists() {
                    let fresh = system.join(format!(".{}.blmesh-{}", file.name, std::process::id()));
                    write_synced(&fresh, &file.bytes).and_then(|_| std::fs::rename(&fresh, &path)).map_err(failed)?;
                }
            }
        }
        Ok(())
    }
}

/// Creates `path` under the umask, writes `bytes` and flushes them to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = std::fs::File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Writes `files` into a new directory beside `target` (created under the umask, as are its files)
/// and renames it to `target`. An existing `target` is renamed aside first and removed once the
/// new one is in place (put back if that fails), so a failed or killed run never leaves a partial
/// directory at `target`.
fn replace_directory(target: &Path, files: &[CaseFile]) -> std::io::Result<()> {
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)?;
    if target.exists() && !target.is_dir() {
        return Err(std::io::Error::other(format!("{} exists and is not a directory", target.display())));
    }
    let base = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let sibling = |k: usize| parent.join(format!(".{base}.blmesh-{}-{k}", std::process::id()));
    let mut k = 0;
    let fresh = loop {
        match std::fs::create_dir(sibling(k)) {
            Ok(()) => break sibling(k),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => k += 1,
            Err(e) => return Err(e),
        }
    };
    let filled = files.iter().try_for_each(|f| write_synced(&fresh.join(f.name), &f.bytes));
    if let Err(e) = filled {
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(e);
    }
    if !target.exists() {
        return std::fs::rename(&fresh, target).inspect_err(|_| {
            let _ = std::fs::remove_dir_all(&fresh);
        });
    }
    let old = (k + 1..).map(sibling).find(|p| !p.exists()).unwrap_or_else(|| sibling(usize::MAX));
    if let Err(e) = std::fs::rename(target, &old) {
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(e);
    }
    if let Err(e) = std::fs::rename(&fresh, target) {
        let _ = std::fs::rename(&old, target);
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(e);
    }
    std::fs::remove_dir_all(&old)
}
