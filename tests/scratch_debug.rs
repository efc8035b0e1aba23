#[path = "fixture/layered.rs"]
mod layered;
use blmesh::fill_2d::{fill, FillOptions};
use blmesh::formats::{self, Format, Region};
#[test]
#[ignore]
fn debug() {
    use blmesh::front2d::{build_initial_mesh, compute_front, InitialOptions, NormalsOptions};
    let file = std::env::var("CASE").unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/2d").join(&file);
    let mut walls = formats::read(&std::fs::read(&path).unwrap(), Format::from_path(&path).unwrap()).unwrap();
    formats::orient::orient_walls(&mut walls).unwrap();
    let (front, _) = compute_front(&walls, &NormalsOptions::default()).unwrap();
    let (initial, _) = build_initial_mesh(&front, &InitialOptions::new(0.01, 1.15)).unwrap();
    let r = blmesh::retain::retain(&initial).unwrap();
    let (m, rep) = fill(&r, 1.2, &FillOptions::default()).unwrap();
    eprintln!("{:?}", rep);
    let reg = m.regions().unwrap();
    let nb = r.point_count();
    let xy = |v: usize| [m.points[v][0], m.points[v][1]];
    let mut n = 0;
    for i in 0..m.cell_count() {
        if reg[i] != Some(Region::Fill) { continue; }
        let c = m.cell(i);
        let p: Vec<[f64; 2]> = c.iter().map(|&v| xy(v)).collect();
        let a = blmesh::cdt_2d::angles_deg(p[0], p[1], p[2]);
        if a.iter().any(|&x| x < 20.0) {
            n += 1; if n > 25 { continue; }
            let l: Vec<f64> = (0..3).map(|k| { let (a,b)=(p[k],p[(k+1)%3]); ((a[0]-b[0]).powi(2)+(a[1]-b[1]).powi(2)).sqrt() }).collect();
            eprintln!("{:?} at {:.4?} angles {:.1?} new {:?} edges {:.4?}", c, p, a, c.iter().map(|&v| v >= nb).collect::<Vec<_>>(), l);
        }
    }
}
