//! bl-fill, 3D (the paper, §5.2, in 3D; formats/SPEC.md §3b): tetrahedra between the front at
//! level N (bl-retain's output) and the far field, by TetGen ([`crate::mesher::tetgen`], run as a
//! separate program), every front and far-field face kept whole (`-Y`), so the result conforms
//! to the layers without a point added on the front.
//!
//! **Pyramids.** A front quad (the top of a ridge strip's hexahedra) cannot meet tets directly:
//! it gets one pyramid (base the quad, counter-clockwise seen from the apex) whose apex stands
//! above the quad's centroid along the quad's unit vector area n̂, at the height
//! h = √(A/2) (A the quad's area: the height of the regular pyramid on a square of that area,
//! so the four side triangles are as close to equilateral as the base allows), halved while
//! a side triangle meets any other face of the cavity's boundary (exact triangle test,
//! `front_intersection_3d`) so the apex stays inside the cavity. The pyramid is positive by its
//! 4 tets (both base diagonals, §3a) at every h > 0 when the quad is planar and convex, and for
//! h above a bound when it is slightly twisted; a pyramid that is not positive at its height is
//! an error. TetGen then gets the pyramid's 4 side triangles instead of the quad.
//!
//! **Sizes.** Every boundary point of the cavity gets the mean length of its incident boundary
//! edges (front, pyramid sides, far field) as TetGen's target edge length (`-m`, a `.mtr`);
//! TetGen interpolates it inside, so the tets grade from the front's size to the far field's.
//! **Holes**: one point inside the layers under each connected piece of the front (the centroid
//! of a split tet of the layer cell below its first face).
//!
//! **Checks** of the tets (TetGen's or an imported mesher's): the cavity's points first and
//! unchanged, every tet strictly positive (exact orient3d), every boundary face of the cavity
//! the face of exactly one tet on its cavity side, every other tet face shared by exactly two
//! tets, and their volume the cavity's (the divergence theorem over its boundary, 1e-9
//! relative).
//!
//! Output: the layers, the wall facets and the carried boundaries unchanged, plus the pyramids
//! and the tets (region 4, layer and source −1, marker 0), the new points appended; the front
//! cells are dropped (the front is inside the final mesh).

use crate::error::StageError;
use crate::formats::{names, CellType, Mesh, Region};
use crate::geometry::vec3::{self, P3};
use crate::initial::front_intersection_3d::intersecting_pairs;
use crate::layered::cell_topology::{faces, PYRAMID_SPLIT_TETS, PYRAMID_TRIANGLE_FACES, TET_FACES, WEDGE_SPLIT_TETS};
use crate::layered::mesh_cells::{self, CellTags};
use crate::mesher::tetgen::{tetrahedralize, TetgenInput, TetgenOptions};
use crate::quality::dihedral_angle::min_dihedral_angle_deg;
use std::collections::HashMap;

/// Marker of the front faces and the pyramids' side triangles in the TetGen input (the front's
/// region code, as in 2D).
pub const FRONT_MARKER: i32 = 6;

/// Halvings of a pyramid's height before giving up.
const MAX_APEX_HALVINGS: usize = 30;

/// The cavity between the front and the far field as TetGen's input.
#[derive(Clone, Debug, PartialEq)]
pub struct Cavity3d {
    /// The front points, the carried points, then the pyramids' apexes.
    pub points: Vec<P3>,
    /// The mesh point of each of `points`; `None` for an apex.
    pub mesh_point: Vec<Option<usize>>,
    /// The boundary triangles, right-hand normal into the cavity: front triangles, pyramid sides,
    /// carried triangles.
    pub facets: Vec<Vec<usize>>,
    pub facet_markers: Vec<i32>,
    pub holes: Vec<P3>,
    /// Target edge length per point.
    pub sizes: Vec<f64>,
    /// The pyramids over `points`: the front quad, then the apex.
    pub pyramids: Vec<[usize; 5]>,
    /// How many of `facets` are front triangles and pyramid sides.
    pub front_facets: usize,
    /// Pyramids whose apex height was halved to keep it inside the cavity.
    pub lowered_apexes: usize,
}

/// What the 3D fill did, measured on its output.
#[derive(Clone, Debug, PartialEq)]
pub struct Fill3dReport {
    pub tets: usize,
    pub pyramids: usize,
    pub lowered_apexes: usize,
    /// Points TetGen (or the imported mesher) added inside the cavity.
    pub interior_points: usize,
    pub min_dihedral_deg: f64,
    pub cavity_volume: f64,
}

/// bl-fill's options in 3D.
#[derive(Clone, Debug, PartialEq)]
pub struct Fill3dOptions {
    pub tetgen: TetgenOptions,
}

impl Default for Fill3dOptions {
    fn default() -> Self {
        Fill3dOptions { tetgen: TetgenOptions { quality: Some(DEFAULT_RADIUS_EDGE), ..TetgenOptions::default() } }
    }
}

/// TetGen's `-q` radius-edge bound by default (docs/DECISIONS.md, "3D retain and fill").
pub const DEFAULT_RADIUS_EDGE: f64 = 1.5;

fn not_retained(why: impl std::fmt::Display) -> StageError {
    StageError::bad_input(format!("not a retained 3D mesh ({why}): run bl-retain first"))
}

/// The cavity of a retained 3D mesh (module documentation).
pub fn prepare_cavity(mesh: &Mesh) -> Result<Cavity3d, StageError> {
    if mesh.dimension != 3 {
        return Err(StageError::bad_input(format!("a 3D fill needs a 3D mesh, got dimension {}", mesh.dimension)));
    }
    let regions = mesh_cells::cell_regions(mesh).map_err(not_retained)?;
    let marker = mesh.cell_int(names::MARKER).ok_or_else(|| not_retained("no 'marker' cell array"))?;
    if let Some(i) = regions.iter().position(|r| matches!(r, Some(Region::Air | Region::Retention))) {
        return Err(not_retained(format!("cell {i} is {}", regions[i].map_or("unknown", Region::name))));
    }
    if regions.iter().any(|r| *r == Some(Region::Fill)) {
        return Err(StageError::bad_input("the mesh is already filled (it has fill cells, region 4)"));
    }
    let mut cavity = Cavity3d {
        points: Vec::new(),
        mesh_point: Vec::new(),
        facets: Vec::new(),
        facet_markers: Vec::new(),
        holes: Vec::new(),
        sizes: Vec::new(),
        pyramids: Vec::new(),
        front_facets: 0,
        lowered_apexes: 0,
    };
    let mut local: HashMap<usize, usize> = HashMap::new();
    let mut at = |cavity: &mut Cavity3d, v: usize| {
        *local.entry(v).or_insert_with(|| {
            cavity.points.push(mesh.points[v]);
            cavity.mesh_point.push(Some(v));
            cavity.points.len() - 1
        })
    };
    let front: Vec<usize> = (0..mesh.cell_count()).filter(|&i| regions[i] == Some(Region::Front)).collect();
    if front.is_empty() {
        return Err(not_retained("no front cells (region 6)"));
    }
    let mut quads = Vec::new();
    for &i in &front {
        let c: Vec<usize> = mesh.cell(i).iter().map(|&v| at(&mut cavity, v)).collect();
        match mesh.cell_types[i] {
            CellType::Triangle => {
                cavity.facets.push(c);
                cavity.facet_markers.push(FRONT_MARKER);
            }
            CellType::Quad => quads.push([c[0], c[1], c[2], c[3]]),
            other => return Err(not_retained(format!("front cell {i} is a {}", other.name()))),
        }
    }
    let carried: Vec<usize> = (0..mesh.cell_count())
        .filter(|&i| matches!(regions[i], Some(Region::FarField | Region::Boundary)))
        .collect();
    if carried.is_empty() {
        return Err(not_retained("no far field (region 7): the cavity has no outer boundary"));
    }
    let mut carried_facets = Vec::new();
    for &i in &carried {
        if mesh.cell_types[i] != CellType::Triangle {
            return Err(not_retained(format!("boundary cell {i} is a {}, not a triangle", mesh.cell_types[i].name())));
        }
        carried_facets.push((mesh.cell(i).iter().map(|&v| at(&mut cavity, v)).collect::<Vec<_>>(), marker[i]));
    }
    place_pyramids(&mut cavity, &quads, &carried_facets)?;
    for (f, m) in carried_facets {
        cavity.facets.push(f);
        cavity.facet_markers.push(m);
    }
    cavity.holes = hole_points(mesh, &regions, &front)?;
    cavity.sizes = mean_incident_edge(&cavity.points, &cavity.facets);
    Ok(cavity)
}

/// The apex of the pyramid on `quad` at height `h` (module documentation).
fn apex(points: &[P3], quad: [usize; 4], h: f64) -> Option<P3> {
    let [a, b, c, d] = quad.map(|v| points[v]);
    let area_vector = vec3::scale(vec3::cross(vec3::sub(c, a), vec3::sub(d, b)), 0.5);
    let n = vec3::unit(area_vector)?;
    Some(vec3::add_scaled(vec3::centroid(&[a, b, c, d]), n, h))
}

fn pyramid_positive(p: &[P3; 5]) -> bool {
    PYRAMID_SPLIT_TETS.iter().all(|t| vec3::orient(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) > 0.0)
}

/// One pyramid on each front quad: apexes appended to the cavity's points, side triangles to its
/// facets (after the front triangles), each apex lowered until no side meets another face.
fn place_pyramids(cavity: &mut Cavity3d, quads: &[[usize; 4]], carried: &[(Vec<usize>, i32)]) -> Result<(), StageError> {
    let mut heights: Vec<f64> = quads
        .iter()
        .map(|q| {
            let [a, b, c, d] = q.map(|v| cavity.points[v]);
            (0.5 * vec3::norm(vec3::cross(vec3::sub(c, a), vec3::sub(d, b))) / 2.0).sqrt()
        })
        .collect();
    let first_apex = cavity.points.len();
    for (k, q) in quads.iter().enumerate() {
        let p = apex(&cavity.points, *q, heights[k])
            .ok_or_else(|| StageError::bad_input(format!("front quad {k} has zero area")))?;
        cavity.points.push(p);
        cavity.mesh_point.push(None);
        cavity.pyramids.push([q[0], q[1], q[2], q[3], first_apex + k]);
    }
    let front_triangles = cavity.facets.len();
    let side = |pyramid: &[usize; 5], f: usize| -> [usize; 3] { PYRAMID_TRIANGLE_FACES[f].map(|k| pyramid[k]) };
    let mut lowered = vec![false; quads.len()];
    for round in 0..=MAX_APEX_HALVINGS {
        let mut triangles: Vec<[usize; 3]> = cavity.facets[..front_triangles].iter().map(|f| [f[0], f[1], f[2]]).collect();
        for pyramid in &cavity.pyramids {
            triangles.extend((0..4).map(|f| side(pyramid, f)));
        }
        triangles.extend(carried.iter().map(|(f, _)| [f[0], f[1], f[2]]));
        let owner = |t: usize| (t >= front_triangles && t < front_triangles + 4 * quads.len()).then(|| (t - front_triangles) / 4);
        let mut too_high = vec![false; quads.len()];
        for (s, t) in intersecting_pairs(&cavity.points, &triangles) {
            match (owner(s), owner(t)) {
                (None, None) => {
                    let p = cavity.points[triangles[s][0]];
                    return Err(StageError::bad_input(format!(
                        "the cavity's boundary intersects itself near ({:e}, {:e}, {:e})",
                        p[0], p[1], p[2]
                    )));
                }
                (a, b) => {
                    for k in [a, b].into_iter().flatten() {
                        too_high[k] = true;
                    }
                }
            }
        }
        if !too_high.contains(&true) {
            break;
        }
        if round == MAX_APEX_HALVINGS {
            let k = too_high.iter().position(|&t| t).unwrap_or(0);
            let p = cavity.points[quads[k][0]];
            return Err(StageError::failed(format!(
                "no room for the pyramid on the front quad near ({:e}, {:e}, {:e})",
                p[0], p[1], p[2]
            )));
        }
        for k in (0..quads.len()).filter(|&k| too_high[k]) {
            heights[k] *= 0.5;
            lowered[k] = true;
            cavity.points[first_apex + k] = apex(&cavity.points, quads[k], heights[k]).unwrap_or(cavity.points[first_apex + k]);
        }
    }
    for (k, pyramid) in cavity.pyramids.iter().enumerate() {
        let corners = pyramid.map(|v| cavity.points[v]);
        if !pyramid_positive(&corners) {
            let p = corners[0];
            return Err(StageError::failed(format!(
                "the pyramid on the front quad near ({:e}, {:e}, {:e}) is not positive at height {:e} (a twisted strip quad)",
                p[0], p[1], p[2], heights[k]
            )));
        }
    }
    for pyramid in &cavity.pyramids {
        for f in 0..4 {
            cavity.facets.push(side(pyramid, f).to_vec());
            cavity.facet_markers.push(FRONT_MARKER);
        }
    }
    cavity.front_facets = cavity.facets.len();
    cavity.lowered_apexes = lowered.iter().filter(|&&l| l).count();
    Ok(())
}

/// One point inside the layers under each connected piece of the front.
fn hole_points(mesh: &Mesh, regions: &[Option<Region>], front: &[usize]) -> Result<Vec<P3>, StageError> {
    // The layer cell under each front face, by its sorted corners.
    let key = |c: &[usize]| {
        let mut k = c.to_vec();
        k.sort_unstable();
        k
    };
    let mut below: HashMap<Vec<usize>, usize> = HashMap::new();
    for i in (0..mesh.cell_count()).filter(|&i| regions[i] == Some(Region::WallLayer)) {
        let c = mesh.cell(i);
        for f in faces(mesh.cell_types[i]) {
            below.insert(key(&f.iter().map(|&k| c[k]).collect::<Vec<_>>()), i);
        }
    }
    // Pieces of the front: union-find over its faces' points.
    let mut parent: HashMap<usize, usize> = HashMap::new();
    fn find(parent: &mut HashMap<usize, usize>, v: usize) -> usize {
        let p = *parent.entry(v).or_insert(v);
        if p == v {
            return v;
        }
        let r = find(parent, p);
        parent.insert(v, r);
        r
    }
    for &i in front {
        let c = mesh.cell(i);
        for k in 1..c.len() {
            let (a, b) = (find(&mut parent, c[0]), find(&mut parent, c[k]));
            parent.insert(a, b);
        }
    }
    let mut holes = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for &i in front {
        let c = mesh.cell(i);
        if !seen.insert(find(&mut parent, c[0])) {
            continue;
        }
        let cell = *below
            .get(&key(c))
            .ok_or_else(|| not_retained(format!("front cell {i} is not the face of a layer cell")))?;
        let p: Vec<P3> = mesh.cell(cell).iter().map(|&v| mesh.points[v]).collect();
        let tet: [usize; 4] = match mesh.cell_types[cell] {
            CellType::Wedge => WEDGE_SPLIT_TETS[2],
            CellType::Hexahedron => [0, 1, 3, 4],
            _ => [0, 1, 2, 3],
        };
        holes.push(vec3::centroid(&tet.map(|k| p[k])));
    }
    Ok(holes)
}

/// The mean length of the edges of `facets` at each point (0 for a point on none).
fn mean_incident_edge(points: &[P3], facets: &[Vec<usize>]) -> Vec<f64> {
    let mut edges: Vec<(usize, usize)> = facets
        .iter()
        .flat_map(|f| (0..f.len()).map(move |k| (f[k].min(f[(k + 1) % f.len()]), f[k].max(f[(k + 1) % f.len()]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let (mut sum, mut count) = (vec![0.0; points.len()], vec![0usize; points.len()]);
    for (a, b) in edges {
        let l = vec3::distance(points[a], points[b]);
        for v in [a, b] {
            sum[v] += l;
            count[v] += 1;
        }
    }
    sum.iter().zip(&count).map(|(&s, &n)| if n > 0 { s / n as f64 } else { 0.0 }).collect()
}

/// Fills the cavity of a retained 3D mesh with TetGen.
pub fn fill_3d(mesh: &Mesh, options: &Fill3dOptions) -> Result<(Mesh, Fill3dReport), StageError> {
    let cavity = prepare_cavity(mesh)?;
    let input = TetgenInput {
        points: &cavity.points,
        facets: &cavity.facets,
        facet_markers: &cavity.facet_markers,
        holes: &cavity.holes,
        regions: &[],
        sizes: Some(&cavity.sizes),
    };
    let output = tetrahedralize(&input, &options.tetgen)?;
    assemble(mesh, &cavity, &output.points, &output.tets).map_err(StageError::failed)
}

/// Merges an external mesher's tets (over its points: the exported cavity's first, unchanged)
/// into the retained mesh, after the checks of the module documentation; a mesh that fails them
/// is bad input.
pub fn import_fill_3d(mesh: &Mesh, points: &[P3], tets: &[[usize; 4]]) -> Result<(Mesh, Fill3dReport), StageError> {
    let cavity = prepare_cavity(mesh)?;
    assemble(mesh, &cavity, points, tets).map_err(|e| StageError::bad_input(format!("fill check failed: {e}")))
}

/// The checked tets over `points` merged into the mesh.
fn assemble(mesh: &Mesh, cavity: &Cavity3d, points: &[P3], tets: &[[usize; 4]]) -> Result<(Mesh, Fill3dReport), String> {
    let n = cavity.points.len();
    if points.len() < n {
        return Err(format!("{} points for the cavity's {n}", points.len()));
    }
    if let Some(i) = (0..n).find(|&i| points[i].map(f64::to_bits) != cavity.points[i].map(f64::to_bits)) {
        return Err(format!("point {i} is {:?}, the cavity's is {:?}", points[i], cavity.points[i]));
    }
    let mut volume = 0.0;
    let mut min_dihedral = f64::INFINITY;
    // Tet faces keyed by sorted corners: (count, the face's cycle as the tet's outward face).
    let sorted = |f: [usize; 3]| {
        let mut s = f;
        s.sort_unstable();
        s
    };
    let mut tet_faces: HashMap<[usize; 3], (usize, [usize; 3])> = HashMap::new();
    for t in tets {
        if let Some(&v) = t.iter().find(|&&v| v >= points.len()) {
            return Err(format!("tetrahedron {t:?} refers to point {v} of {}", points.len()));
        }
        let c = t.map(|v| points[v]);
        let o = vec3::orient(c[0], c[1], c[2], c[3]);
        if !(o > 0.0) {
            return Err(format!("tetrahedron {t:?} is not positive"));
        }
        volume += vec3::dot(vec3::sub(c[1], c[0]), vec3::cross(vec3::sub(c[2], c[0]), vec3::sub(c[3], c[0]))) / 6.0;
        min_dihedral = min_dihedral.min(min_dihedral_angle_deg(c));
        for f in TET_FACES {
            let face = f.map(|k| t[k]);
            let e = tet_faces.entry(sorted(face)).or_insert((0, face));
            e.0 += 1;
        }
    }
    // Every boundary facet (normal into the cavity) is the face of exactly one tet, whose outward
    // face is the facet reversed; every other face is shared by two tets.
    let mut boundary = std::collections::HashSet::new();
    let mut cavity_volume = 0.0;
    for f in &cavity.facets {
        let face = [f[0], f[1], f[2]];
        let (a, b, c) = (cavity.points[f[0]], cavity.points[f[1]], cavity.points[f[2]]);
        cavity_volume -= vec3::dot(a, vec3::cross(b, c)) / 6.0;
        match tet_faces.get(&sorted(face)) {
            Some(&(1, outward)) if same_cycle(outward, [face[0], face[2], face[1]]) => {}
            Some(&(1, _)) => return Err(format!("boundary face {face:?} has its tet on the wrong side")),
            Some(&(k, _)) => return Err(format!("boundary face {face:?} is a face of {k} tets")),
            None => return Err(format!("boundary face {face:?} is not the face of a tet (split, or missing)")),
        }
        boundary.insert(sorted(face));
    }
    if let Some((f, (k, _))) = tet_faces.iter().find(|(f, (k, _))| *k != 2 && !boundary.contains(*f)) {
        return Err(format!("the face {f:?} inside the cavity is shared by {k} tets (a hole point missing, or a hanging face)"));
    }
    if !(((volume - cavity_volume) / cavity_volume).abs() <= 1e-9) {
        return Err(format!("the tets' volume {volume:.12e} is not the cavity's {cavity_volume:.12e}"));
    }

    // Merge: front cells out, apexes and new points in, pyramids and tets added.
    let regions = mesh_cells::cell_regions(mesh)?;
    let mut out = mesh.clone();
    mesh_cells::retain_cells(&mut out, |i| regions[i] != Some(Region::Front));
    let mut index: Vec<usize> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        index.push(match cavity.mesh_point.get(i).copied().flatten() {
            Some(v) => v,
            None => mesh_cells::push_plain_point(&mut out, *p),
        });
    }
    for pyramid in &cavity.pyramids {
        mesh_cells::push_tagged_cell(&mut out, CellType::Pyramid, &pyramid.map(|v| index[v]), CellTags::volume(Region::Fill));
    }
    for t in tets {
        mesh_cells::push_tagged_cell(&mut out, CellType::Tetra, &t.map(|v| index[v]), CellTags::volume(Region::Fill));
    }
    let pyramid_volume: f64 = cavity.pyramids.iter().map(|p| {
        let c = p.map(|v| cavity.points[v]);
        (0..2).map(|s| {
            let t = PYRAMID_SPLIT_TETS[s];
            vec3::dot(vec3::sub(c[t[1]], c[t[0]]), vec3::cross(vec3::sub(c[t[2]], c[t[0]]), vec3::sub(c[t[3]], c[t[0]]))) / 6.0
        }).sum::<f64>()
    }).sum();
    let report = Fill3dReport {
        tets: tets.len(),
        pyramids: cavity.pyramids.len(),
        lowered_apexes: cavity.lowered_apexes,
        interior_points: points.len() - n,
        min_dihedral_deg: min_dihedral,
        cavity_volume: cavity_volume + pyramid_volume,
    };
    Ok((out, report))
}

fn same_cycle(a: [usize; 3], b: [usize; 3]) -> bool {
    (0..3).any(|k| (0..3).all(|i| a[(i + k) % 3] == b[i]))
}
