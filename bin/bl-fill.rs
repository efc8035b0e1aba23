//! bl-fill: isotropic triangles between the top front and the far field, conforming to the front
//! without new vertices on it; or the cavity exported for an external triangulator and its result
//! merged back.
//!
//! `bl-fill [RETAINED.vtu] [-o mesh.vtu|.msh|.su2] [--gradation G] [--min-angle DEG] [--max-vertices N]`
//! `bl-fill [RETAINED.vtu] --export poly CAVITY.poly [--gradation G]`
//! `bl-fill [RETAINED.vtu] --import CAVITY.1.node CAVITY.1.ele [-o mesh.vtu]`

mod common;
#[path = "common/stage_io.rs"]
mod stage_io;

use blmesh::fill::fill_2d::{fill, FillOptions, FillReport, BASE_VERTEX_BUDGET, VERTICES_PER_BOUNDARY_VERTEX};
use blmesh::fill::fill_exchange::{export_cavity, import_fill, ExportedCavity, FRONT_MARKER};
use blmesh::formats::triangle_io;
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
    /// Element size growth away from the front (> 1)
    #[arg(long, value_name = "G", default_value_t = FillOptions::default().gradation)]
    gradation: f64,
    /// Smallest angle of the fill triangles (degrees), except at front corners sharper than 2× it
    #[arg(long, value_name = "DEG", default_value_t = FillOptions::default().min_angle_deg)]
    min_angle: f64,
    #[arg(long, value_name = "N", help = format!(
        "Vertex budget of the refinement [default: {VERTICES_PER_BOUNDARY_VERTEX} per boundary vertex + {BASE_VERTEX_BUDGET}]"
    ))]
    max_vertices: Option<usize>,
    /// Write the cavity for an external mesher instead of filling: `--export poly FILE`
    #[arg(long, num_args = 2, value_names = ["KIND", "FILE"])]
    export: Option<Vec<String>>,
    /// Merge an external mesher's result (Triangle .node and .ele) instead of filling
    #[arg(long, num_args = 2, value_names = ["NODE", "ELE"], conflicts_with = "export")]
    import: Option<Vec<PathBuf>>,
}

fn main() -> ExitCode {
    common::run("bl-fill", stage)
}

fn stage(args: &Args) -> Result<(), CommandError> {
    let log = Log { program: "bl-fill", quiet: args.io.quiet };
    if !(args.gradation.is_finite() && args.gradation >= 1.0) {
        return Err(CommandError::usage("--gradation must be a number ≥ 1"));
    }
    if !(args.min_angle > 0.0 && args.min_angle < 35.0) {
        return Err(CommandError::usage("--min-angle must be in (0, 35) degrees"));
    }
    if let Some(export) = &args.export {
        if export[0] != "poly" {
            return Err(CommandError::usage(format!(
                "--export {}: only 'poly' (2D Triangle .poly) is available",
                export[0]
            )));
        }
        let input = args.io.read_single()?;
        let cavity = export_cavity(&input.mesh, args.gradation).in_file(&input.name)?;
        let text = triangle_io::write_poly(&cavity.pslg, &cavity_comment(&cavity));
        common::write_atomically(std::path::Path::new(&export[1]), text.as_bytes())?;
        log.info(format!("cavity written to {} (e.g. `triangle -pYq20 {}`)", export[1], export[1]));
        return Ok(());
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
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
        import_fill(&input.mesh, &triangulation, args.min_angle).in_file(&names)?
    } else {
        let options =
            FillOptions { gradation: args.gradation, max_steiner: args.max_vertices, ..FillOptions::for_min_angle(args.min_angle) };
        fill(&input.mesh, &options).in_file(&input.name)?
    };
    summarise(log, &report);
    args.io.write_mesh(&mesh)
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
