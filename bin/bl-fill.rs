//! bl-fill: isotropic triangles between the top front and the far field, conforming to the front
//! without new vertices on it; or the cavity exported for an external triangulator and its result
//! merged back.
//!
//! `bl-fill [RETAINED.vtu] [-o mesh.vtu|.msh|.su2] [--gradation G] [--min-angle DEG] [--max-vertices N]`
//! `bl-fill [RETAINED.vtu] --export poly CAVITY.poly [--gradation G]`
//! `bl-fill [RETAINED.vtu] --import CAVITY.1.node CAVITY.1.ele [-o mesh.vtu]`

mod common;

use blmesh::fill::fill_2d::{fill, FillError, FillOptions, FillReport};
use blmesh::fill::fill_exchange::{cavity_poly, import_fill};
use clap::Parser;
use common::{Log, StageError};
use std::path::PathBuf;
use std::process::ExitCode;

/// Isotropic fill between the top front and the far field (or export/import for Triangle/TetGen).
#[derive(Parser, Debug)]
#[command(name = "bl-fill", version)]
struct Args {
    #[command(flatten)]
    io: common::IoArgs,
    /// Element size growth away from the front (> 1)
    #[arg(long, value_name = "G", default_value_t = 1.2)]
    gradation: f64,
    /// Smallest angle of the fill triangles (degrees), except at front corners sharper than 2× it
    #[arg(long, value_name = "DEG", default_value_t = 20.0)]
    min_angle: f64,
    /// Vertex budget of the refinement [default: 50 per boundary vertex + 10 000]
    #[arg(long, value_name = "N")]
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

fn stage(args: &Args) -> Result<(), StageError> {
    let log = Log { program: "bl-fill", quiet: args.io.quiet };
    if !(args.gradation.is_finite() && args.gradation >= 1.0) {
        return Err(StageError::usage("--gradation must be a number ≥ 1"));
    }
    if !(args.min_angle > 0.0 && args.min_angle < 35.0) {
        return Err(StageError::usage("--min-angle must be in (0, 35) degrees"));
    }
    if let Some(export) = &args.export {
        if export[0] != "poly" {
            return Err(StageError::usage(format!("--export {}: only 'poly' (2D Triangle .poly) is available", export[0])));
        }
        let input = args.io.read_single()?;
        let text = cavity_poly(&input.mesh, args.gradation).map_err(|e| StageError::input(&input.name, e))?;
        common::write_atomically(std::path::Path::new(&export[1]), text.as_bytes())?;
        log.info(format!("cavity written to {} (e.g. `triangle -pYq20 {}`)", export[1], export[1]));
        return Ok(());
    }
    args.io.check_output()?;
    let input = args.io.read_single()?;
    let (mesh, report) = if let Some(files) = &args.import {
        let read = |p: &PathBuf| {
            std::fs::read_to_string(p).map_err(|e| StageError::input(p.display().to_string(), e))
        };
        let (node, ele) = (read(&files[0])?, read(&files[1])?);
        import_fill(&input.mesh, &node, &ele, args.min_angle)
            .map_err(|e| StageError::input(format!("{}, {}", files[0].display(), files[1].display()), e))?
    } else {
        let options = FillOptions {
            gradation: args.gradation,
            min_angle_deg: args.min_angle,
            exempt_below_deg: 2.0 * args.min_angle,
            target_angle_deg: (args.min_angle + 5.0).min(33.0),
            max_steiner: args.max_vertices,
        };
        fill(&input.mesh, args.gradation, &options).map_err(|e| match e {
            // What the input lacks or contains (exit 2) versus the fill failing on it (exit 1).
            FillError::NotTwoDimensional(_) | FillError::MissingInput(_) | FillError::BadOption(_) | FillError::Triangulation(_) => {
                StageError::input(&input.name, e)
            }
            FillError::VertexBudget { .. } | FillError::Check(_) => StageError::failed_on(&input.name, e),
        })?
    };
    summarise(log, &report);
    args.io.write_mesh(&mesh)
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
