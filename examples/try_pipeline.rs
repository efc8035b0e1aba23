// Scratch: runs the 2D library stages in-process on one case and prints progress.
use blmesh::formats::{self, Format};
use blmesh::front2d::{initial_mesh::*, marching_normals::*, target_mesh::*};
use blmesh::layer_iteration::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let layers: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(29);
    let iters: usize = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(100);
    let bytes = std::fs::read(path).unwrap();
    let mut walls = formats::read(&bytes, Format::from_path(path.as_ref()).unwrap()).unwrap();
    formats::orient::orient_walls(&mut walls).unwrap();
    let t0 = std::time::Instant::now();
    let (front, _r) = compute_front(&walls, &NormalsOptions::default()).unwrap();
    let opts = InitialOptions { first_height: 0.01, growth: 1.15, layers: Some(layers), retention: 1.0, initial_height: None, max_halvings: 60 };
    let (initial, rep) = build_initial_mesh(&front, &opts).unwrap();
    println!("initial: {:?}", rep.halvings.len());
    let target = compute_targets(&initial, &TargetOptions::default()).unwrap();
    let air = blmesh::air_mesh_2d::build_air_mesh(&target).unwrap();
    println!("prep {:.2}s, cells {}", t0.elapsed().as_secs_f64(), air.cell_count());
    let o = IterateOptions { max_iterations: iters, ..Default::default() };
    let out = iterate_layers(&air, &o, &mut |r| {
        if r.iteration % 10 == 1 || r.iteration < 5 {
            println!("{} E={:.4e} dec={:.2e} t={:.2e} tmax={:.2e} worst={:.2e} h={:.3}/{:.3} air={} rb={} tot={:.3}s loc={:.3} asm={:.3} fac={:.3} sol={:.3} ls={:.3} drv={:.3}",
                r.iteration, r.energy, r.relative_decrease, r.step, r.max_step, r.worst_layer_ratio, r.min_height_ratio, r.median_height_ratio, r.air_triangles, r.air_rebuilt,
                r.seconds_total, r.seconds_local, r.seconds_assembly, r.seconds_factorization, r.seconds_solve, r.seconds_line_search, r.seconds_driver);
        }
    }).unwrap();
    println!("converged {} its {} rebuilds {} total {:.2}s", out.converged, out.history.len(), out.air_rebuilds, t0.elapsed().as_secs_f64());
    let q = blmesh::quality::measure(&out.mesh).unwrap();
    println!("{}", serde_json::to_string(&q).unwrap().chars().take(3000).collect::<String>());
    if let Some(o) = args.get(4) { std::fs::write(o, formats::write(&out.mesh, Format::Vtu).unwrap()).unwrap(); }
}
