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
    let env = |k: &str, d: f64| std::env::var(k).ok().map(|v| v.parse().unwrap()).unwrap_or(d);
    let o = IterateOptions { max_iterations: iters, air_rebuild_ratio: env("RB", 0.5), air_weight: env("AW", 1e-3), tolerance: env("TOL", 1e-4), first_layer_weight: env("W1", 1.0), layer_weighting: if env("AP", 0.0) > 0.0 { LayerWeighting::AreaPower } else { LayerWeighting::Unweighted }, ..Default::default() };
    let out = iterate_layers(&air, &o, &mut |r| {
        if r.iteration % 10 == 1 || r.iteration < 5 {
            println!("{} E={:.4e} dec={:.2e} t={:.2e} tmax={:.2e} by={} worst={:.2e} h={:.3}/{:.3} air={} rb={} tot={:.3}s loc={:.3} asm={:.3} fac={:.3} sol={:.3} ls={:.3} drv={:.3}",
                r.iteration, r.energy, r.relative_decrease, r.step, r.max_step, r.step_limited_by, r.worst_layer_ratio, r.min_height_ratio, r.median_height_ratio, r.air_triangles, r.air_rebuilt,
                r.seconds_total, r.seconds_local, r.seconds_assembly, r.seconds_factorization, r.seconds_solve, r.seconds_line_search, r.seconds_driver);
        }
    }).unwrap();
    println!("converged {} its {} rebuilds {} total {:.2}s", out.converged, out.history.len(), out.air_rebuilds, t0.elapsed().as_secs_f64());
    let rooms = blmesh::available_height::segment_rooms(&out.mesh).unwrap();
    let mut r: Vec<f64> = rooms.iter().map(|s| s.reached / s.available).collect();
    r.sort_by(f64::total_cmp);
    println!("reached/available: min {:.3} p5 {:.3} median {:.3}; A<ideal on {}", r[0], r[r.len()/20], r[r.len()/2], rooms.iter().filter(|s| s.available < 3.77).count());
    let mut worst: Vec<_> = rooms.iter().collect();
    worst.sort_by(|a, b| (a.reached / a.available).total_cmp(&(b.reached / b.available)));
    let stacks = blmesh::layer_stack::layer_stacks(&out.mesh).unwrap();
    for w in worst.iter().take(40).step_by(2) {
        let st = stacks.stacks.iter().find(|s| s.source == w.source).unwrap();
        let (wall, _) = st.wall_and_top(&out.mesh, 0);
        let p = out.mesh.points[wall[0]];
        eprintln!("seg {} at ({:.3},{:.3}) clearance {:.4} A {:.4} reached {:.4}", w.source, p[0], p[1], w.clearance, w.available, w.reached);
    }
    {
        let m = &out.mesh;
        let tw = m.cell_float("target_width").unwrap(); let th = m.cell_float("target_height").unwrap();
        let layer = m.cell_int("layer").unwrap();
        let mut v: Vec<(f64, usize)> = Vec::new();
        for c in 0..m.cell_count() { if m.cell_types[c] == blmesh::formats::CellType::Quad && layer[c] >= 0 {
            let a = signed(&m.points, m.cell(c)); let t = 0.5*(tw[2*c]+tw[2*c+1])*th[c]; v.push((a/t, c)); } }
        v.sort_by(|a,b| a.0.total_cmp(&b.0));
        for (r, c) in v.iter().take(12) { let p = m.points[m.cell(*c)[0]]; eprintln!("cell {} layer {} area/target {:.4} at ({:.3},{:.3}) tw {:.4} {:.4} th {:.4}", c, layer[*c], r, p[0], p[1], tw[2*c], tw[2*c+1], th[*c]); }
    }
    {
        let m = &out.mesh;
        let stacks = blmesh::layer_stack::layer_stacks(m).unwrap();
        let (mut virt, mut real_conc, mut n) = (0, 0, 0);
        let mut by_layer = vec![0usize; 31];
        for st in &stacks.stacks { let v = st.is_virtual(m); for (k, &c) in st.cells.iter().enumerate() {
            if m.cell_types[c] != blmesh::formats::CellType::Quad { continue; }
            let sh = blmesh::quality::skewness::cell_shape(m, c).unwrap();
            if sh.skewness > 0.6 { n += 1; by_layer[k] += 1; if v { virt += 1 } else { real_conc += 1 } }
        }}
        eprintln!("quads skew>0.6: {} (virtual strap {}, real {}), by layer {:?}", n, virt, real_conc, by_layer);
    }
    let q = blmesh::quality::measure(&out.mesh).unwrap();
    println!("{}", q.table());
    if let Some(o) = args.get(4) { std::fs::write(o, formats::write(&out.mesh, Format::Vtu).unwrap()).unwrap(); }
}

fn signed(p: &[[f64;3]], c: &[usize]) -> f64 { let n = c.len(); (0..n).map(|k| { let a = p[c[k]]; let b = p[c[(k+1)%n]]; a[0]*b[1]-a[1]*b[0] }).sum::<f64>()*0.5 }
