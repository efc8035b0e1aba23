use blmesh::fill_2d::{fill, FillOptions};
use blmesh::formats::{self, Format, Region};
#[test]
#[ignore]
fn debug() {
    let bytes = std::fs::read("/tmp/am/crmhl.r.vtu").unwrap();
    let r = formats::read(&bytes, Format::Vtu).unwrap();
    let (m, rep) = fill(&r, 1.2, &FillOptions::default()).unwrap();
    eprintln!("{:?}", rep);
    let reg = m.regions().unwrap();
    let rr = r.regions().unwrap();
    let front: Vec<[usize;2]> = (0..r.cell_count()).filter(|&i| rr[i]==Some(Region::Front)).map(|i| [r.cell(i)[0], r.cell(i)[1]]).collect();
    let nb = r.point_count();
    let xy = |v: usize| [m.points[v][0], m.points[v][1]];
    for i in 0..m.cell_count() {
        if reg[i] != Some(Region::Fill) { continue; }
        let c = m.cell(i);
        let p: Vec<[f64; 2]> = c.iter().map(|&v| xy(v)).collect();
        let a = blmesh::cdt_2d::angles_deg(p[0], p[1], p[2]);
        if a.iter().any(|&x| x < 20.0) {
            let fe: Vec<f64> = c.iter().flat_map(|&v| front.iter().filter(move |e| e[0]==v || e[1]==v)).map(|e| { let (a,b)=(xy(e[0]),xy(e[1])); ((a[0]-b[0]).powi(2)+(a[1]-b[1]).powi(2)).sqrt() }).collect();
            let l: Vec<f64> = (0..3).map(|k| { let (a,b)=(p[k],p[(k+1)%3]); ((a[0]-b[0]).powi(2)+(a[1]-b[1]).powi(2)).sqrt() }).collect();
            eprintln!("{:?} at {:.4?} angles {:.1?} new {:?} edges {:.4?} adjacent front edge lengths {:.4?}", c, p[0], a, c.iter().map(|&v| v >= nb).collect::<Vec<_>>(), l, fe);
        }
    }
}
