//! The cavity exchanged with an external triangulator (Shewchuk's Triangle, or any tool reading
//! and writing its formats): [`export_cavity`] gives the front, the outer boundary (divided by the
//! same size field as bl-fill's own refinement) and one hole point inside the layers of every front
//! loop; [`import_fill`] merges the triangulator's result back after checking that it fills exactly
//! the cavity and keeps every front edge whole (run Triangle with `-Y`: no Steiner point on
//! segments). The files' text (`.poly`, `.node`, `.ele`) is `blmesh_formats::triangle_io`'s.

use crate::error::StageError;
use crate::mesher::cdt_2d;
use crate::fill::fill_2d::{assemble, check_front_used, prepare_boundary, FillReport, PreparedBoundary};
use crate::formats::triangle_io::{Pslg, Triangulation};
use crate::formats::{CellType, Mesh, Region};
use crate::geometry::loops::{chains, Travel};
use crate::geometry::segment::{plain_distance, point_segment_distance};
use crate::geometry::spatial_index::{BoxTree, Bounds};
use crate::geometry::vec2::cross;
use std::collections::HashMap;

/// Marker of front segments in the exported `.poly` (the front's region code).
pub const FRONT_MARKER: i32 = 6;

/// The cavity of a retained mesh as a planar straight-line graph: the front segments first (marker
/// [`FRONT_MARKER`]), then the outer ones (their boundary markers).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedCavity {
    pub pslg: Pslg,
    pub front_segments: usize,
}

impl ExportedCavity {
    pub fn outer_segments(&self) -> usize {
        self.pslg.segments.len() - self.front_segments
    }
}

/// The cavity of a retained mesh, its outer boundary divided to follow the size field of growth
/// `gradation`.
pub fn export_cavity(mesh: &Mesh, gradation: f64) -> Result<ExportedCavity, StageError> {
    let prep = prepare_boundary(mesh, gradation, true)?;
    let mut segments: Vec<([usize; 2], i32)> =
        prep.edges[..prep.front_count].iter().map(|&e| (e, FRONT_MARKER)).collect();
    for &(e, k) in &prep.outer_pieces {
        segments.push((prep.edges[e], prep.cavity.outer[k].2));
    }
    let holes = hole_points(mesh, &prep)?;
    Ok(ExportedCavity { pslg: Pslg { points: prep.points, segments, holes }, front_segments: prep.front_count })
}

/// One point inside the layers under each front loop: the centroid of the layer cell whose top
/// is the loop's first edge.
fn hole_points(mesh: &Mesh, prep: &PreparedBoundary) -> Result<Vec<[f64; 2]>, StageError> {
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
            StageError::bad_input(format!("front edge {:?} is not the top of a layer cell", front[start]))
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

/// Merges an external triangulation of the cavity into the retained mesh, after checking it:
/// every triangle counter-clockwise, their area the cavity's (1e-9 relative), every front edge the
/// side of exactly one triangle, every other boundary edge on the outer boundary. A triangulation
/// that fails a check is bad input.
pub fn import_fill(mesh: &Mesh, imported: &Triangulation, min_angle_deg: f64) -> Result<(Mesh, FillReport), StageError> {
    let refused = |why: String| StageError::bad_input(format!("fill check failed: {why}"));
    let prep = prepare_boundary(mesh, 1.0, false)?;
    let (points, triangles) = (&imported.points, &imported.triangles);
    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&v| v >= points.len())) {
        return Err(refused(format!("imported triangle {t:?} refers to a point beyond the {} imported", points.len())));
    }

    // Imported points: the cavity's boundary vertices by position, others new.
    let tolerance = 1e-10 * cdt_2d::extent(&prep.points);
    let known = PointLookup::new(&prep.points, tolerance);
    let mut local = vec![usize::MAX; points.len()];
    let mut extra = Vec::new();
    let mut used = vec![false; points.len()];
    for t in triangles {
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
            return Err(refused(format!("imported triangle {t:?} is not counter-clockwise with positive area")));
        }
        area += 0.5 * o;
    }
    let cavity_area: f64 = prep.edges.iter().map(|e| 0.5 * cross(all[e[0]], all[e[1]])).sum();
    if ((area - cavity_area) / cavity_area).abs() > 1e-9 {
        return Err(refused(format!(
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
                return Err(refused(format!(
                    "imported boundary edge {:?}–{:?} is neither a front edge nor on the outer boundary",
                    all[e[0]], all[e[1]]
                )))
            }
        }
    }
    outer.sort();
    check_front_used(&triangles, &prep.edges[..prep.front_count]).map_err(refused)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::{names, Array};
    use crate::initial::{build_initial_mesh, InitialOptions};
    use crate::mesher::refine_2d::{refine, RefineInput};
    use crate::mesher::size_field_2d::SizeField;
    use crate::normals::{compute_front, NormalsOptions};
    use crate::retain::retain_2d::retain;
    use std::collections::HashSet;

    /// Counter-clockwise square of side `side` at `corner`, `per_side` points per side.
    fn square(corner: [f64; 2], side: f64, per_side: usize) -> Vec<[f64; 2]> {
        let ends = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        (0..4)
            .flat_map(|k| {
                let (a, b) = (ends[k], ends[(k + 1) % 4]);
                (0..per_side).map(move |s| {
                    let t = s as f64 / per_side as f64;
                    [corner[0] + side * (a[0] + t * (b[0] - a[0])), corner[1] + side * (a[1] + t * (b[1] - a[1]))]
                })
            })
            .collect()
    }

    /// A small real cavity: a unit square body (clockwise: the fluid outside) in a far-field
    /// square 7 wide, through the normals, initial and retain stages.
    fn retained_square() -> Mesh {
        let mut body = square([0.0, 0.0], 1.0, 4);
        body.reverse();
        let far = square([-3.0, -3.0], 7.0, 2);
        let mut walls = Mesh::new(2);
        let mut markers = Vec::new();
        for (points, marker) in [(&body, 1), (&far, 2)] {
            let start = walls.points.len();
            walls.points.extend(points.iter().map(|p| [p[0], p[1], 0.0]));
            for i in 0..points.len() {
                walls.push_cell(CellType::Line, &[start + i, start + (i + 1) % points.len()]);
                markers.push(marker);
            }
        }
        walls.cell_data.insert(names::MARKER.into(), Array::Int { components: 1, values: markers });
        let (front, _) = compute_front(&walls, &NormalsOptions::default()).unwrap();
        let mut options = InitialOptions::new(0.01, 1.2);
        options.layers = Some(3);
        let (initial, _) = build_initial_mesh(&front, &options).unwrap();
        retain(&initial).unwrap()
    }

    /// A triangulation of the exported cavity by the crate's own Delaunay refinement, standing in
    /// for Triangle: the hole point is not needed (the parity of the loops tells the cavity).
    fn triangulate(cavity: &ExportedCavity) -> Triangulation {
        let pslg = &cavity.pslg;
        let edges: Vec<[usize; 2]> = pslg.segments.iter().map(|s| s.0).collect();
        let sizes = SizeField::new(pslg.points.iter().map(|&p| (p, 0.5)).collect(), 1.3);
        let refined = refine(&RefineInput {
            points: &pslg.points,
            edges: &edges,
            sizes: &sizes,
            exempt: &vec![false; pslg.points.len()],
            target_angle_deg: 25.0,
            accept_angle_deg: 20.0,
            max_steiner: 10_000,
        })
        .unwrap();
        assert!(refined.complete && !refined.steiner.is_empty());
        let points = pslg.points.iter().chain(&refined.steiner).copied().collect();
        Triangulation { points, triangles: refined.triangles }
    }

    fn lines(mesh: &Mesh, region: Region) -> Vec<[usize; 2]> {
        let regions = mesh.regions().unwrap();
        (0..mesh.cell_count())
            .filter(|&i| mesh.cell_types[i] == CellType::Line && regions[i] == Some(region))
            .map(|i| [mesh.cell(i)[0], mesh.cell(i)[1]])
            .collect()
    }

    fn area(mesh: &Mesh, cell: usize) -> f64 {
        let c = mesh.cell(cell);
        let xy = |v: usize| crate::layered::mesh_cells::xy(mesh, v);
        (0..c.len()).map(|k| 0.5 * cross(xy(c[k]), xy(c[(k + 1) % c.len()]))).sum()
    }

    /// Winding number of the closed `segments` of `points` around `q`.
    fn winding(points: &[[f64; 2]], segments: &[[usize; 2]], q: [f64; 2]) -> i32 {
        let mut w = 0;
        for &[a, b] in segments {
            let (p, r) = (points[a], points[b]);
            let side = (r[0] - p[0]) * (q[1] - p[1]) - (q[0] - p[0]) * (r[1] - p[1]);
            if p[1] <= q[1] && r[1] > q[1] && side > 0.0 {
                w += 1;
            } else if p[1] > q[1] && r[1] <= q[1] && side < 0.0 {
                w -= 1;
            }
        }
        w
    }

    #[test]
    fn export_gives_the_front_whole_and_a_hole_inside_it() {
        let retained = retained_square();
        let cavity = export_cavity(&retained, 1.2).unwrap();
        let front = lines(&retained, Region::Front);
        assert_eq!(cavity.front_segments, front.len());
        let segments = &cavity.pslg.segments;
        assert!(segments[..cavity.front_segments].iter().all(|s| s.1 == FRONT_MARKER));
        assert!(segments[cavity.front_segments..].iter().all(|s| s.1 == 2), "far-field marker kept");
        // The far field (8 lines) is divided by the size field: more outer segments than lines.
        assert!(cavity.outer_segments() > lines(&retained, Region::FarField).len());
        // One front loop, so one hole point, inside it (in the layers, outside the body).
        let front_edges: Vec<[usize; 2]> = segments[..cavity.front_segments].iter().map(|s| s.0).collect();
        assert_eq!(cavity.pslg.holes.len(), 1);
        let hole = cavity.pslg.holes[0];
        assert_ne!(winding(&cavity.pslg.points, &front_edges, hole), 0);
        assert!(!(0.0..=1.0).contains(&hole[0]) || !(0.0..=1.0).contains(&hole[1]), "hole {hole:?} in the body");
    }

    #[test]
    fn import_of_a_triangulation_of_the_export_fills_the_cavity_exactly() {
        let retained = retained_square();
        let cavity = export_cavity(&retained, 1.2).unwrap();
        let imported = triangulate(&cavity);
        let (mesh, report) = import_fill(&retained, &imported, 20.0).unwrap();
        mesh.validate().unwrap();
        assert_eq!(report.triangles, imported.triangles.len());
        // Every imported point is in the mesh once: the retained mesh's cavity vertices are
        // recognised by position, the others (Steiner points, the far field's divisions) added.
        let known: HashSet<usize> =
            lines(&retained, Region::Front).into_iter().chain(lines(&retained, Region::FarField)).flatten().collect();
        assert_eq!(mesh.point_count(), retained.point_count() + imported.points.len() - known.len());

        // Areas add up: the layers and the fill cover the fluid, 7² − 1².
        let regions = mesh.regions().unwrap();
        let regions = &regions;
        let cells = |r: Region| (0..mesh.cell_count()).filter(move |&i| regions[i] == Some(r));
        let covered: f64 = cells(Region::WallLayer).chain(cells(Region::Fill)).map(|i| area(&mesh, i)).sum();
        assert!((covered - 48.0).abs() < 1e-9 * 48.0, "cells cover {covered}, the fluid is 48");
        assert!(cells(Region::Fill).all(|i| area(&mesh, i) > 0.0));

        // Conformity: no directed fill edge twice; a fill edge without its reverse is a front edge
        // (the retained mesh's points keep their numbers) or a piece of the far field.
        let mut directed = HashSet::new();
        for i in cells(Region::Fill) {
            let c = mesh.cell(i);
            for k in 0..3 {
                assert!(directed.insert([c[k], c[(k + 1) % 3]]), "fill edge used twice");
            }
        }
        let front: HashSet<[usize; 2]> = lines(&retained, Region::Front).into_iter().collect();
        let far: HashSet<[usize; 2]> = lines(&mesh, Region::FarField).into_iter().collect();
        assert!(front.iter().all(|e| directed.contains(e)), "a front edge is not a fill triangle's side");
        for e in &directed {
            if !directed.contains(&[e[1], e[0]]) {
                assert!(front.contains(e) || far.contains(e), "fill boundary edge {e:?} is neither front nor far field");
            }
        }
        assert!(lines(&mesh, Region::Front).is_empty(), "the front lines are internal, dropped");
    }

    #[test]
    fn an_import_that_does_not_fill_the_cavity_is_bad_input() {
        let retained = retained_square();
        let imported = triangulate(&export_cavity(&retained, 1.2).unwrap());
        let mut missing = imported.clone();
        missing.triangles.pop();
        let error = import_fill(&retained, &missing, 20.0).unwrap_err();
        assert!(error.is_bad_input() && error.message.contains("imported triangles cover"), "{error}");

        let mut flipped = imported.clone();
        flipped.triangles[0].swap(1, 2);
        let error = import_fill(&retained, &flipped, 20.0).unwrap_err();
        assert!(error.is_bad_input() && error.message.contains("counter-clockwise"), "{error}");

        let mut beyond = imported;
        beyond.triangles[0][0] = beyond.points.len();
        let error = import_fill(&retained, &beyond, 20.0).unwrap_err();
        assert!(error.is_bad_input() && error.message.contains("beyond"), "{error}");
    }
}
