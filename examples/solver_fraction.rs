//! Measurement: iterations to convergence of the 2D pipeline (main's layer iteration) on a wall
//! file as a function of the line search's start fraction of t_max (iteration counts are
//! deterministic, so this is meaningful on a loaded machine).
//!
//! cargo run --release --example solver_fraction -- FILE LAYERS FRACTION...

use blmesh::air::air_mesh_2d::build_air_mesh;
use blmesh::formats::{self, Format};
use blmesh::initial::{build_initial_mesh, InitialOptions};
use blmesh::normals::{compute_front, NormalsOptions};
use blmesh::target::{compute_targets, TargetOptions};
use blmesh::iterate::{iterate_layers, IterateOptions};
use blmesh::solver::SolverOptions;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: solver_fraction FILE LAYERS FRACTION...")?;
    let layers: usize = args.get(2).ok_or("LAYERS missing")?.parse()?;
    let mut walls = formats::read(&std::fs::read(path)?, Format::from_path(path.as_ref()).ok_or("format")?)?;
    formats::orient::orient_walls(&mut walls)?;
    let (front, _) = compute_front(&walls, &NormalsOptions::default())?;
    let options = InitialOptions { layers: Some(layers), ..InitialOptions::new(0.01, 1.15) };
    let (initial, _) = build_initial_mesh(&front, &options)?;
    let mesh = build_air_mesh(&compute_targets(&initial, &TargetOptions::default())?)?;
    for fraction in &args[3..] {
        let max_step_fraction: f64 = fraction.parse()?;
        let options = IterateOptions { solver: SolverOptions { max_step_fraction, ..Default::default() }, ..Default::default() };
        let clock = std::time::Instant::now();
        let out = iterate_layers(&mesh, &options, &mut |_| {})?;
        let last = out.history.last().ok_or("no iteration")?;
        println!(
            "fraction {max_step_fraction}: {} iterations, converged {}, {} rebuilds, energy {:.6e}, height ratio min {:.3} median {:.3}, {:.1} s",
            out.history.len(), out.converged, out.air_rebuilds, last.energy, last.min_height_ratio, last.median_height_ratio, clock.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
