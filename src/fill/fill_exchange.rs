//! The cavity exchanged with an external triangulator (Shewchuk's Triangle, or any tool reading
//! and writing its formats): `cavity_poly` writes the front, the outer boundary (divided by the
//! same size field as bl-fill's own refinement) and one hole point inside the layers of every front
//! loop; `import_fill` merges the `.node`/`.ele` result back after checking that it fills exactly
//! the cavity and keeps every front edge whole (run Triangle with `-Y`: no Steiner point on
//! segments). File syntax lives in `blmesh_formats::triangle_io`.

use crate::mesher::cdt_2d;
use crate::fill::fill_2d::{assemble, prepare_boundary, FillError, FillReport, PreparedBoundary};
use crate::formats::triangle_io::{self, Pslg};
use crate::formats::{CellType, Mesh, Region};
use crate::geometry::loops::{chains, Travel};
use crate::geometry::segment::{plain_distance, point_segment_distance};
use crate::geometry::spatial_index::{BoxTree, Bounds};
use crate::geometry::vec2::cross;
use std::collections::HashMap;

/// Marker of front segments in the exported `.poly` (the front's region code).
pub const FRONT_MARKER: i32 = 6;

/// The `.poly` text of the cavity of a retained mesh.
pub fn cavity_poly(mesh: &Mesh, gradation: f64) -> Result<String, FillError> {
    let prep = prepare_boundary(mesh, gradation, true)?;
    let mut segments: Vec<([usize; 2], i32)> =
        prep.edges[..prep.front_count].iter().map(|&e| (e, FRONT_MARKER)).collect();
    for &(e, k) in &prep.outer_pieces {
        segments.push((prep.edges[e], prep.cavity.outer[k].2));
    }
    let holes = hole_points(mesh, &prep)?;
    let pslg = Pslg { points: prep.points.clone(), segments, holes };
    let comment = format!(
        "blmesh cavity: {} front segments (marker {FRONT_MARKER}, never to be split), {} outer segments (their \
         boundary markers),\n{} hole points inside the layers. Triangulate keeping every segment whole, e.g.\n\
         triangle -pYq20 FILE.poly, then bl-fill RETAINED --import FILE.1.node FILE.1.ele",
        prep.front_count,
        prep.outer_pieces.len(),
        pslg.holes.len()
    );
    Ok(triangle_io::write_poly(&pslg, &comment))
}

/// One point inside the layers under each front loop: the centroid of the layer cell whose top
/// is the loop's first edge.
fn hole_points(mesh: &Mesh, prep: &PreparedBoundary) -> Result<Vec<[f64; 2]>, FillError> {
    let regions = mesh.regions().unwrap_or_default();
    let mut below: HashMap<[usize; 2], usize> = HashMap::new();
    for i in 0..mesh.cell_count() {
        if regions[i] == Some(Region::WallLayer) && matches!(mesh.cell_types[i], CellType::Quad | CellType::Triangle) {
            let c = mesh.cell(i);
            for k in 0..c.len() {
                below.insert([c[(k + 1) % c.len()], c[k]], i);
            }
        }
    }
    let front = &prep.cavity.front;
    let mut holes = Vec::new();
    for chain in chains(front, Travel::Directed) {
        let start = chain.edges[chain.start];
        let cell = below.get(&front[start]).ok_or_else(|| {
            FillError::MissingInput(format!("front edge {:?} is not the top of a layer cell", front[start]))
        })?;
        let c = mesh.cell(*cell);
        let n = c.len() as f64;
        holes.push([
            c.iter().map(|&v| mesh.points[v][0]).sum::<f64>() / n,
            c.iter().map(|&v| mesh.points[v][1]).sum::<f64>() / n,
        ]);
    }
    Ok(holes)
}

/// Merges a `.node`/`.ele` triangulation of the cavity into the retained mesh, after checking it:
/// every triangle counter-clockwise, their area the cavity's (1e-9 relative), every front edge the
/// side of exactly one triangle, every other boundary edge on the outer boundary.
pub fn import_fill(mesh: &Mesh, node: &str, ele: &str, min_angle_deg: f64) -> Result<(Mesh, FillReport), FillError> {
    let prep = prepare_boundary(mesh, 1.0, false)?;
    let bad = |e: crate::formats::FormatError| FillError::MissingInput(format!("import: {e}"));
    let (points, first) = triangle_io::read_node(node).map_err(bad)?;
    let triangles = triangle_io::read_ele(ele, first, points.len()).map_err(bad)?;

    // Imported points: the cavity's boundary vertices by position, others new.
    let tolerance = 1e-10 * cdt_2d::extent(&prep.points);
    let known = PointLookup::new(&prep.points, tolerance);
    let mut local = vec![usize::MAX; points.len()];
    let mut extra = Vec::new();
    let mut used = vec![false; points.len()];
    for t in &triangles {
        for &v in t {
            used[v] = true;
        }
    }
    for (i, p) in points.iter().enumerate().filter(|(i, _)| used[*i]) {
        local[i] = match known.find(*p) {
            Some(k) => k,
            None => {
                extra.push(*p);
                prep.points.len() + extra.len() - 1
            }
        };
    }
    let all: Vec<[f64; 2]> = prep.points.iter().chain(&extra).copied().collect();
    let triangles: Vec<[usize; 3]> = triangles.iter().map(|t| t.map(|v| local[v])).collect();

    let mut area = 0.0;
    for t in &triangles {
        let o = cdt_2d::orient(all[t[0]], all[t[1]], all[t[2]]);
        if o <= 0.0 {
            return Err(FillError::Check(format!("imported triangle {t:?} is not counter-clockwise with positive area")));
        }
        area += 0.5 * o;
    }
    let cavity_area: f64 = prep.edges.iter().map(|e| 0.5 * cross(all[e[0]], all[e[1]])).sum();
    if ((area - cavity_area) / cavity_area).abs() > 1e-9 {
        return Err(FillError::Check(format!(
            "imported triangles cover {area:.12e}, the cavity is {cavity_area:.12e} (missing hole points, or a \
             different boundary?)"
        )));
    }
    // Boundary of the imported triangulation: front edges, and pieces of outer lines.
    let mut count: HashMap<[usize; 2], i32> = HashMap::new();
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    let mut directed: HashMap<[usize; 2], ()> = HashMap::new();
    for t in &triangles {
        for k in 0..3 {
            directed.insert([t[k], t[(k + 1) % 3]], ());
        }
    }
    let front: std::collections::HashSet<[usize; 2]> =
        prep.edges[..prep.front_count].iter().map(|e| [e[0].min(e[1]), e[0].max(e[1])]).collect();
    let mut outer = Vec::new();
    for (&[a, b], &c) in &count {
        if c != 1 || front.contains(&[a, b]) {
            continue;
        }
        // Orient as the triangle does (domain on the left).
        let e = if directed.contains_key(&[a, b]) { [a, b] } else { [b, a] };
        let k = prep.outer_pieces.iter().map(|&(edge, k)| (prep.edges[edge], k)).find(|&(o, _)| {
            point_segment_distance(all[e[0]], all[o[0]], all[o[1]]) <= tolerance
                && point_segment_distance(all[e[1]], all[o[0]], all[o[1]]) <= tolerance
        });
        match k {
            Some((_, k)) => outer.push((e, k)),
            None => {
                return Err(FillError::Check(format!(
                    "imported boundary edge {:?}–{:?} is neither a front edge nor on the outer boundary",
                    all[e[0]], all[e[1]]
                )))
            }
        }
    }
    outer.sort();
    assemble(mesh, &prep, &extra, &triangles, &outer, min_angle_deg, 2.0 * min_angle_deg)
}

/// Finds a known point within a tolerance (the nearest, by the spatial index).
struct PointLookup {
    index: BoxTree<2>,
    points: Vec<[f64; 2]>,
    tolerance: f64,
}

impl PointLookup {
    fn new(points: &[[f64; 2]], tolerance: f64) -> PointLookup {
        let index = BoxTree::new(points.iter().map(|&p| Bounds::point(p)).collect());
        PointLookup { index, points: points.to_vec(), tolerance }
    }
    fn find(&self, p: [f64; 2]) -> Option<usize> {
        let near = self.index.nearest(|b| b.distance_squared(p).sqrt(), |i| plain_distance(p, self.points[i]))?;
        (near.1 <= self.tolerance).then_some(near.0)
    }
}
