//! bl-fill: isotropic triangles (2D) or TetGen's tetrahedra and one pyramid per front quad (3D)
//! between the top front and the far field, conforming to the front without new vertices on it;
//! or the cavity exported for an external mesher and its result merged back.
//!
//! `bl-fill [RETAINED.vtu] [-o mesh.vtu|.msh|.su2] [--gradation G] [--min-angle DEG] [--max-vertices N]`
//! `bl-fill [RETAINED.vtu] --export poly CAVITY.poly [--gradation G]`
//! `bl-fill [RETAINED.vtu] --import CAVITY.1.node CAVITY.1.ele [-o mesh.vtu]`
//! 3D: `bl-fill [RETAINED.vtu] [-o mesh.vtu|.msh|.su2] [--tetgen PATH] [--radius-edge Q] [--tetgen-switches S]`,
//! `--export smesh CAVITY.smesh`, `--import CAVITY.1.node CAVITY.1.ele` (TetGen's files, 0-based)

mod common;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::fill::fill_2d::{fill, FillOptions, FillReport, BASE_VERTEX_BUDGET, VERTICES_PER_BOUNDARY_VERTEX};
use blmesh::fill::fill_3d::{self, Cavity3d, Fill3dOptions, Fill3dReport, DEFAULT_RADIUS_EDGE};
use blmesh::fill::fill_exchange::{export_cavity, import_fill, ExportedCavity, FRONT_MARKER};
use blmesh::formats::{tetgen_io, triangle_io, Mesh};
use clap::Parser;
use common::{CommandError, InFile, Log};
use std::path::PathBuf;
use std::process::ExitCode;

/// Isotropic fill between the top front and the far field (or export/import for Triangle/TetGen).
#[derive(Parser, Debug)]
#[command(name = "bl-fill", version)]
struct Args {
    #[command(flatten)]
    io: stage_io::IoArgs,
    #[arg(long, value_name = "G", help = format!(
        "Element size growth away from the front (> 1), 2D only [default: {}]", FillOptions::default().gradation
    ))]
    gradation: Option<f64>,
    #[arg(long, value_name = "DEG", help = format!(
        "Smallest angle of the fill triangles (degrees), except at front corners sharper than 2× it, 2D only [default: {}]",
        FillOptions::default().min_angle_deg
    ))]
    min_angle: Option<f64>,
    #[arg(long, value_name = "N", help = format!(
        "Vertex budget of the refinement, 2D only [default: {VERTICES_PER_BOUNDARY_VERTEX} per boundary vertex + {BASE_VERTEX_BUDGET}]"
    ))]
    max_vertices: Option<usize>,
    /// Write the cavity for an external mesher instead of filling: `--export poly FILE` (2D,
    /// Triangle), `--export smesh FILE.smesh` (3D, TetGen; the sizes go to FILE.mtr beside it)
    #[arg(long, num_args = 2, value_names = ["KIND", "FILE"])]
    export: Option<Vec<String>>,
    /// Merge an external mesher's result (Triangle's or TetGen's .node and .ele, 0-based) instead
    /// of filling
    #[arg(long, num_args = 2, value_names = ["NODE", "ELE"], conflicts_with = "export")]
    import: Option<Vec<PathBuf>>,
    /// The TetGen program (3D; run as a separate program, never linked)
    #[arg(long, value_name = "PATH", default_value = "tetgen")]
    tetgen: PathBuf,
    #[arg(long, value_name = "Q", help = format!(
        "TetGen's radius-edge ratio bound (-q), 3D only [default: {DEFAULT_RADIUS_EDGE}]"
    ))]
    radius_edge: Option<f64>,
    /// More TetGen switches, appended as given (3D only; e.g. "-q1.5/12" or "-V")
    #[arg(long, value_name = "SWITCHES", allow_hyphen_values = true)]
    tetgen_switches: Option<String>,
}

fn main() -> ExitCode {
    common::run("bl-fill", stage)
}

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-fill", quiet: args.io.quiet };
    let gradation = args.gradation.unwrap_or(FillOptions::default().gradation);
    let min_angle = args.min_angle.unwrap_or(FillOptions::default().min_angle_deg);
    if !(gradation.is_finite() && gradation >= 1.0) {
        return Err(CommandError::usage("--gradation must be a number ≥ 1"));
    }
    if !(min_angle > 0.0 && min_angle < 35.0) {
        return Err(CommandError::usage("--min-angle must be in (0, 35) degrees"));
    }
    if let Some(q) = args.radius_edge {
        if !(q.is_finite() && q >= 1.0) {
            return Err(CommandError::usage("--radius-edge must be a number ≥ 1"));
        }
    }
    if let Some(export) = &args.export {
        if export[0] != "poly" && export[0] != "smesh" {
            return Err(CommandError::usage(format!(
                "--export {}: 'poly' (2D Triangle .poly) or 'smesh' (3D TetGen .smesh)",
                export[0]
            )));
        }
        let input = args.io.read_single()?;
        if input.mesh.dimension == 3 || export[0] == "smesh" {
            return export_3d(args, log, &input.mesh, &input.name, &export[0], &export[1]);
        }
        let cavity = export_cavity(&input.mesh, gradation).in_file(&input.name)?;
        let text = triangle_io::write_poly(&cavity.pslg, &cavity_comment(&cavity));
        common::write_atomically(std::path::Path::new(&export[1]), text.as_bytes())?;
        log.info(format!("cavity written to {} (e.g. `triangle -pYq20 {}`)", export[1], export[1]));
        return Ok(());
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    if input.mesh.dimension == 3 {
        return stage_3d(args, log, &input.mesh, &input.name);
    }
    let (mesh, report) = if let Some(files) = &args.import {
        let read = |p: &PathBuf| {
            std::fs::read_to_string(p).map_err(|e| CommandError::input(p.display().to_string(), e))
        };
        let (node, ele) = (read(&files[0])?, read(&files[1])?);
        // Whatever is wrong with the import, its text or how it fits the cavity, is reported
        // against the two files.
        let names = format!("{}, {}", files[0].display(), files[1].display());
        let triangulation =
            triangle_io::read_triangulation(&node, &ele).map_err(|e| CommandError::input(&names, format!("import: {e}")))?;
        import_fill(&input.mesh, &triangulation, min_angle).in_file(&names)?
    } else {
        let options = FillOptions { gradation, max_steiner: args.max_vertices, ..FillOptions::for_min_angle(min_angle) };
        fill(&input.mesh, &options).in_file(&input.name)?
    };
    summarise(log, &report);
    args.io.write_mesh(&mesh)
}

/// The 2D-only options given for a 3D mesh: refused (exit 2).
fn refuse_2d_options(args: &Args, name: &str) -> Result<(), CommandError> {
    let given = [("--gradation", args.gradation.is_some()), ("--min-angle", args.min_angle.is_some()), ("--max-vertices", args.max_vertices.is_some())];
    match given.iter().find(|g| g.1) {
        Some((flag, _)) => Err(CommandError::input(name, format!("{flag} is a 2D option, and this is a 3D mesh"))),
        None => Ok(()),
    }
}

fn options_3d(args: &Args) -> Fill3dOptions {
    let mut options = Fill3dOptions::default();
    options.tetgen.program = args.tetgen.clone();
    if let Some(q) = args.radius_edge {
        options.tetgen.quality = Some(q);
    }
    options.tetgen.extra_switches = args.tetgen_switches.clone().unwrap_or_default();
    options
}

/// The 3D fill (TetGen), or the import of an external mesher's tets.
fn stage_3d(args: &Args, log: Log, mesh: &Mesh, name: &str) -> Result<(), CommandError> {
    refuse_2d_options(args, name)?;
    let (filled, report) = if let Some(files) = &args.import {
        let names = format!("{}, {}", files[0].display(), files[1].display());
        let points = tetgen_io::read_node(&files[0]).map_err(|e| CommandError::input(&names, format!("import: {e}")))?;
        let (tets, _) = tetgen_io::read_ele(&files[1]).map_err(|e| CommandError::input(&names, format!("import: {e}")))?;
        fill_3d::import_fill_3d(mesh, &points, &tets).in_file(&names)?
    } else {
        fill_3d::fill_3d(mesh, &options_3d(args)).in_file(name)?
    };
    summarise_3d(log, &report);
    args.io.write_mesh(&filled)
}

/// `--export smesh FILE`: the cavity as TetGen's .smesh, its sizes as the .mtr beside it.
fn export_3d(args: &Args, log: Log, mesh: &Mesh, name: &str, kind: &str, file: &str) -> Result<(), CommandError> {
    if mesh.dimension != 3 {
        return Err(CommandError::input(name, "--export smesh needs a 3D mesh (use --export poly in 2D)"));
    }
    if kind != "smesh" {
        return Err(CommandError::input(name, "--export poly is 2D: a 3D cavity is exported with --export smesh FILE.smesh"));
    }
    refuse_2d_options(args, name)?;
    let cavity = fill_3d::prepare_cavity(mesh).in_file(name)?;
    let path = std::path::Path::new(file);
    let mtr = path.with_extension("mtr");
    write_beside(path, |tmp| tetgen_io::write_smesh(tmp, &cavity.points, &cavity.facets, &cavity.facet_markers, &cavity.holes, &[]))?;
    write_beside(&mtr, |tmp| tetgen_io::write_mtr(tmp, &cavity.sizes))?;
    log.info(format!(
        "cavity written to {} and {} ({}): e.g. `tetgen -pYzmq{DEFAULT_RADIUS_EDGE} {file}`, then --import with its .1.node and .1.ele",
        file,
        mtr.display(),
        describe_cavity(&cavity)
    ));
    Ok(())
}

fn describe_cavity(c: &Cavity3d) -> String {
    format!(
        "{} points, {} front faces and pyramid sides (marker {}), {} outer faces, {} pyramids, {} holes",
        c.points.len(),
        c.front_facets,
        fill_3d::FRONT_MARKER,
        c.facets.len() - c.front_facets,
        c.pyramids.len(),
        c.holes.len()
    )
}

/// Writes `path` through `write` on a temporary file beside it, then renames it over `path`: no
/// partial file is ever left under the final name.
fn write_beside(path: &std::path::Path, write: impl FnOnce(&std::path::Path) -> std::io::Result<()>) -> Result<(), CommandError> {
    let file_name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = write(&tmp).and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| CommandError::failed_on(path.display().to_string(), e))
}

fn summarise_3d(log: Log, r: &Fill3dReport) {
    log.info(format!(
        "{} fill tets, {} pyramids ({} apexes lowered), {} interior points, smallest dihedral angle {:.2}°",
        r.tets, r.pyramids, r.lowered_apexes, r.interior_points, r.min_dihedral_deg
    ));
}

/// The `.poly` file's header comment: what it holds and how to triangulate it.
fn cavity_comment(cavity: &ExportedCavity) -> String {
    format!(
        "blmesh cavity: {} front segments (marker {FRONT_MARKER}, never to be split), {} outer segments (their \
         boundary markers),\n{} hole points inside the layers. Triangulate keeping every segment whole, e.g.\n\
         triangle -pYq20 FILE.poly, then bl-fill RETAINED --import FILE.1.node FILE.1.ele",
        cavity.front_segments,
        cavity.outer_segments(),
        cavity.pslg.holes.len()
    )
}

fn summarise(log: Log, r: &FillReport) {
    log.info(format!(
        "{} fill triangles, {} interior + {} outer-boundary points (budget {}), smallest angle {:.2}° ({:.2}° away from exempt corners), {} angles below the minimum ({} triangles between boundary vertices only), {} exempt corners",
        r.triangles, r.interior_points, r.outer_points, r.vertex_budget, r.min_angle_deg, r.min_angle_non_exempt_deg, r.angles_below_min, r.boundary_only_bad_triangles, r.exempt_corners.len()
    ));
    for (point, angle) in r.exempt_corners.iter().take(10) {
        log.info(format!("exempt corner: point {point}, fluid-side angle {angle:.1}°"));
    }
}
