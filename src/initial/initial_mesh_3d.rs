//! The thin initial layer mesh on a closed triangle surface (the paper, §3.1 and Algorithm 1, in
//! 3D): every copy of a wall vertex ([`crate::normals::marching_surface_3d`]) marches along its
//! direction; one thick layer of total height H_all is halved until
//!
//! 1. no layer cell folds: every split tet of every wedge (18), pyramid (4) and tet is positive
//!    (exact `orient3d`, the tables of `layered::cell_topology`), every hexahedron has positive
//!    Bézier coefficients of its Jacobian (`quality::hexahedron_jacobian`). A cell's volume is
//!    not linear in the height, so every layer is checked, not only the thick one;
//! 2. the outer front (level N + 1: the facets' tops, the strips' quads split into triangles and
//!    the fans' triangles) intersects neither itself — hence no other body's front — nor any
//!    wall, nor the given obstacles (a far field, boundaries without layers), by the BVH and
//!    exact test of [`crate::initial::front_intersection_3d`]; nor does any column (a copy's
//!    segment from the wall to the front) cross an obstacle or another wall facet — so a front
//!    that jumped clean past a far field or around a small body is rejected too.
//!
//! The layers split the total in the proportions α·γ^k, the retention layer β × the layer below
//! ([`LayerHeights`]). H_all starts from the ideal total height or from `initial_height`.
//!
//! **Cells** (formats/SPEC.md §3b), per wall cell and layer k in 0..=N, over the copies' columns:
//! - a real facet (a, b, c): the wedge (a_k, b_k, c_k, a_{k+1}, b_{k+1}, c_{k+1});
//! - a strip quad (a, b, c, d) — a, b copies of the ridge vertex u, c, d of the next one w:
//!   layer 0 the wedge (a_0, a_1, b_1, d_0, d_1, c_1) running along the ridge (its edge a_0 b_0
//!   has zero width, so the wedge keeps a_0 only), layers k ≥ 1 the hexahedron (a_k b_k c_k d_k,
//!   then level k + 1). Its side faces towards the real facets are their wedges' quads;
//! - a fade-out triangle (p, q, d) where a ridge ends (p, q copies of u, d the one copy of the
//!   end vertex w): layer 0 has five corners p_0, p_1, q_1, d_0, d_1; it is the two tets
//!   (p_0, p_1, q_1, d_0) and (q_1, p_1, d_1, d_0), whose side faces are split along d_0–p_1 and
//!   d_0–q_1. Layers k ≥ 1: the prism (d, p, q) cut at d's column, the pyramid on its quad at u
//!   with apex d_k and the tet (d_k, d_{k+1}, p_{k+1}, q_{k+1}) (`WEDGE_APEX_SPLITS`);
//! - a real facet with a corner at a fade-out's end column d: cut at that column in every layer
//!   the same way (three tets of the split starting there when two or three corners are such
//!   ends). So every side quad on an edge at d is split along the diagonal from d's lower corner
//!   by both cells that share it, every other quad stays whole, and the layers conform (no quad
//!   face against two triangles). The cut cells are the wedge's split tets that start at d: as
//!   the cell shrinks towards the wall their signs are fixed by the angles of the copies around
//!   the ridge edge, not by the ratio of neighbouring level heights, which folded the whole
//!   fade-out prisms' tets from u's bottom to d's top in layer 1 at every height once two copies
//!   lay on one side of d (formats/SPEC.md §3b, docs/DECISIONS.md);
//! - a fan triangle (p, q, r): layer 0 the tet (p_0, p_1, q_1, r_1), layers k ≥ 1 wedges.

use crate::error::StageError;
use crate::formats::{names, parameter, Array, CellType, Mesh, Region};
use crate::geometry::vec3::{self, P3};
use crate::initial::front_intersection_3d::{first_defect, first_defect_between, first_segment_crossing, SurfaceDefect};
use crate::initial::halving::{halve_until_valid, RejectedHeight};
use crate::initial::initial_options::{InitialDefect, InitialOptions, InitialReport};
use crate::layered::cell_topology::{wedge_order_tets, PYRAMID_SPLIT_TETS, WEDGE_APEX_SPLITS, WEDGE_SPLIT_TETS};
use crate::layered::layer_heights::{layers_from_spacing, LayerHeights};
use crate::normals::marching_surface_3d::{push_carried, BoundaryColumns, CarriedSurface, MarchingSurface, WallCell};
use crate::normals::column_length_3d::column_lengths;
use crate::normals::surface_sides_3d::VirtualCell;
use crate::quality::hexahedron_jacobian::hexahedron_is_inverted;

/// Options of the 3D initial mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialOptions3d {
    pub heights: LayerHeights,
    /// Start H_all here instead of at the ideal total height.
    pub initial_height: Option<f64>,
    /// Give up after this many halvings.
    pub max_halvings: usize,
}

impl InitialOptions3d {
    pub fn new(heights: LayerHeights) -> InitialOptions3d {
        InitialOptions3d { heights, initial_height: None, max_halvings: 60 }
    }
}

/// Why a total height was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InitialDefect3d {
    /// A layer cell over this wall cell (`source`) in this layer is not positive.
    Fold { kind: CellType, source: usize, layer: usize, at: P3 },
    /// A triangle of the outer front is degenerate (collinear corners).
    DegenerateFront { at: P3 },
    /// Two triangles of the outer front meet.
    FrontCrossesItself { at: P3 },
    /// The outer front meets a wall.
    FrontMeetsWall { at: P3 },
    /// The outer front meets an obstacle (far field or another boundary).
    FrontMeetsObstacle { at: P3 },
    /// The column of the copy at `at` crosses a wall or an obstacle.
    ColumnCrosses { at: P3 },
}

impl std::fmt::Display for InitialDefect3d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, at) = match self {
            InitialDefect3d::Fold { kind, source, layer, at } => {
                let name = format!("{kind:?}").to_lowercase();
                return write!(
                    f,
                    "the {name} over wall cell {source} folds in layer {layer} near ({:.6e}, {:.6e}, {:.6e})",
                    at[0], at[1], at[2]
                );
            }
            InitialDefect3d::DegenerateFront { at } => ("a triangle of the front degenerates", at),
            InitialDefect3d::FrontCrossesItself { at } => ("the front meets itself", at),
            InitialDefect3d::FrontMeetsWall { at } => ("the front meets a wall", at),
            InitialDefect3d::FrontMeetsObstacle { at } => ("the front meets a boundary without layers", at),
            InitialDefect3d::ColumnCrosses { at } => ("a column crosses a wall or a boundary without layers", at),
        };
        write!(f, "{what} near ({:.6e}, {:.6e}, {:.6e})", at[0], at[1], at[2])
    }
}

/// One rejected height and why.
pub type Halving3d = RejectedHeight<InitialDefect3d>;

/// One layer cell: its type, corners (point indices, VTK order), wall cell and layer.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerCell {
    pub kind: CellType,
    pub corners: Vec<usize>,
    pub source: usize,
    pub layer: usize,
}

/// The initial layered mesh as plain arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialMesh3d {
    /// Copy c at level l (0 = wall, N + 1 = outer front) is point l·`copies` + c.
    pub points: Vec<P3>,
    pub copies: usize,
    /// N + 2.
    pub levels: usize,
    /// Every layer cell, wall cell by wall cell, layer 0 (at the wall) to N (retention).
    pub cells: Vec<LayerCell>,
    /// The outer front's triangles over level N + 1 points, counter-clockwise from the fluid,
    /// with the wall cell each lies over.
    pub front: Vec<[usize; 3]>,
    pub front_source: Vec<usize>,
    /// H_all of this mesh.
    pub height: f64,
    pub start_height: f64,
    pub halvings: Vec<Halving3d>,
}

/// Builds the initial mesh over the wall surface over the copies, keeping the outer front off
/// the `obstacles` (triangles over `obstacle_points`; empty when there are none).
pub fn build_initial_mesh_3d(
    surface: &MarchingSurface,
    obstacle_points: &[P3],
    obstacles: &[[usize; 3]],
    options: &InitialOptions3d,
) -> Result<InitialMesh3d, StageError> {
    let heights = &options.heights;
    let start_height = options.initial_height.unwrap_or_else(|| heights.total_height());
    if !(start_height > 0.0 && start_height.is_finite()) {
        return Err(StageError::bad_input(format!("initial height must be positive, got {start_height}")));
    }
    check_boundaries(surface, obstacle_points, obstacles)?;
    let fractions = heights.level_fractions();
    let copies = surface.copy_count();
    let levels = fractions.len();
    let cells = layer_cells(surface, levels);
    let lengths = column_lengths(surface);
    let (top_triangles, front_source) = front_over_copies(surface);
    let attempt = |height: f64| {
        let mesh_points = level_points(surface, &lengths, &fractions, height);
        match first_fold(&mesh_points, &cells, surface, copies)
            .or_else(|| front_defect(&mesh_points, copies, levels, surface, &top_triangles, obstacle_points, obstacles))
        {
            Some(defect) => Err(defect),
            None => Ok(mesh_points),
        }
    };
    let floor = PROBE_FLOOR * bounding_diagonal(&surface.vertex_positions);
    let persists = |defect: &InitialDefect3d, height: f64| {
        let InitialDefect3d::Fold { source, layer, .. } = *defect else { return None };
        let failing: Vec<&LayerCell> = cells.iter().filter(|c| c.source == source && c.layer == layer).collect();
        let mut corners = Vec::with_capacity(8);
        let folds_at = |h: f64, corners: &mut Vec<P3>| {
            failing.iter().any(|cell| {
                corners.clear();
                corners.extend(cell.corners.iter().map(|&i| level_point(surface, &lengths, &fractions, i, h)));
                !layer_cell_is_positive(cell.kind, corners)
            })
        };
        let mut smallest = None;
        let mut h = height;
        for _ in 0..PROBES {
            h *= PROBE_STEP;
            if h < floor {
                break;
            }
            if !folds_at(h, &mut corners) {
                return None;
            }
            smallest = Some(h);
        }
        smallest
    };
    let (mesh_points, height, halvings) = halve_until_valid(start_height, options.max_halvings, attempt, persists)?;
    let top = (levels - 1) * copies;
    let front = top_triangles.iter().map(|t| t.map(|c| top + c)).collect();
    Ok(InitialMesh3d { points: mesh_points, copies, levels, cells, front, front_source, height, start_height, halvings })
}

/// The walls and obstacles alone must be valid: no halving can fix them.
fn check_boundaries(surface: &MarchingSurface, obstacle_points: &[P3], obstacles: &[[usize; 3]]) -> Result<(), StageError> {
    let mut boundary_points = surface.vertex_positions.clone();
    let walls = surface.vertex_positions.len();
    boundary_points.extend_from_slice(obstacle_points);
    let mut boundaries = surface.wall_triangles();
    boundaries.extend(obstacles.iter().map(|t| t.map(|v| v + walls)));
    let Some(defect) = first_defect(&boundary_points, &boundaries) else { return Ok(()) };
    let t = match defect {
        SurfaceDefect::Degenerate(t) | SurfaceDefect::Intersecting(t, _) => boundaries[t],
    };
    let p = boundary_points[t[0]];
    Err(StageError::bad_input(format!(
        "the boundaries themselves are invalid near ({:e}, {:e}, {:e}): {}",
        p[0],
        p[1],
        p[2],
        match defect {
            SurfaceDefect::Degenerate(_) => "a degenerate triangle",
            SurfaceDefect::Intersecting(..) => "two triangles intersect",
        }
    )))
}

/// The front's triangles over copies and the wall cell under each.
fn front_over_copies(surface: &MarchingSurface) -> (Vec<[usize; 3]>, Vec<usize>) {
    let (mut triangles, mut sources) = (Vec::new(), Vec::new());
    for (s, cell) in surface.wall_cells().enumerate() {
        let face = cell.copies();
        for k in 1..face.len() - 1 {
            triangles.push([face[0], face[k], face[k + 1]]);
            sources.push(s);
        }
    }
    (triangles, sources)
}

/// A fold that repeats is probed at the height times this, its square and its cube ...
const PROBE_STEP: f64 = 1.0 / 1024.0;
const PROBES: usize = 3;
/// ... down to this fraction of the walls' bounding-box diagonal (below it rounding decides).
const PROBE_FLOOR: f64 = 1e-8;

fn bounding_diagonal(points: &[P3]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    if points.is_empty() { 0.0 } else { vec3::distance(lo, hi) }
}

/// Mesh point i (copy i mod copies at level i div copies) for total height `height`, its copy's
/// column lengthened by `lengths` ([`column_lengths`]).
fn level_point(surface: &MarchingSurface, lengths: &[f64], fractions: &[f64], i: usize, height: f64) -> P3 {
    let (l, c) = (i / surface.copy_count(), i % surface.copy_count());
    vec3::add_scaled(surface.positions[c], surface.normals[c], fractions[l] * height * lengths[c])
}

/// Every copy at every level for total height `height`.
fn level_points(surface: &MarchingSurface, lengths: &[f64], fractions: &[f64], height: f64) -> Vec<P3> {
    let mut all = Vec::with_capacity(fractions.len() * surface.copy_count());
    for &f in fractions {
        all.extend((0..surface.copy_count()).map(|c| vec3::add_scaled(surface.positions[c], surface.normals[c], f * height * lengths[c])));
    }
    all
}

/// The layer cells of every wall cell (module documentation, "Cells").
fn layer_cells(surface: &MarchingSurface, levels: usize) -> Vec<LayerCell> {
    let copies = surface.copy_count();
    let at = |c: usize, l: usize| l * copies + c;
    let apex = fade_out_apexes(surface);
    let mut cells = Vec::with_capacity(surface.wall_cell_count() * (levels - 1));
    for (source, cell) in surface.wall_cells().enumerate() {
        let mut push = |kind: CellType, corners: Vec<usize>, layer: usize| cells.push(LayerCell { kind, corners, source, layer });
        let prism = |t: [usize; 3], k: usize| vec![at(t[0], k), at(t[1], k), at(t[2], k), at(t[0], k + 1), at(t[1], k + 1), at(t[2], k + 1)];
        match cell {
            WallCell::Facet(&t) => {
                for k in 0..levels - 1 {
                    for (kind, corners) in apex_first_cells(&prism(t, k), t.map(|c| apex[c].then_some(c))) {
                        push(kind, corners, k);
                    }
                }
            }
            WallCell::Fan(&[p, q, r]) => {
                push(CellType::Tetra, vec![at(p, 0), at(p, 1), at(q, 1), at(r, 1)], 0);
                for k in 1..levels - 1 {
                    push(CellType::Wedge, prism([p, q, r], k), k);
                }
            }
            WallCell::Strip(&VirtualCell::Quad([a, b, c, d])) => {
                push(CellType::Wedge, vec![at(a, 0), at(a, 1), at(b, 1), at(d, 0), at(d, 1), at(c, 1)], 0);
                for k in 1..levels - 1 {
                    let mut corners: Vec<usize> = [a, b, c, d].iter().map(|&x| at(x, k)).collect();
                    corners.extend([a, b, c, d].iter().map(|&x| at(x, k + 1)));
                    push(CellType::Hexahedron, corners, k);
                }
            }
            WallCell::Strip(&VirtualCell::Triangle(t)) => {
                // Rotated so that the fade-out's apex d comes first: (d, p, q), p and q copies of u.
                let r = (0..3).find(|&k| surface.vertex[t[(k + 1) % 3]] == surface.vertex[t[(k + 2) % 3]]).unwrap_or(0);
                let [d, p, q] = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
                // Layer 0: the apex split below with p_0 for the coincident q_0 (its pyramid a tet).
                push(CellType::Tetra, vec![at(p, 0), at(p, 1), at(q, 1), at(d, 0)], 0);
                push(CellType::Tetra, vec![at(q, 1), at(p, 1), at(d, 1), at(d, 0)], 0);
                for k in 1..levels - 1 {
                    for (kind, corners) in apex_first_cells(&prism([d, p, q], k), [Some(d), None, None]) {
                        push(kind, corners, k);
                    }
                }
            }
        }
    }
    cells
}

/// Per copy: whether it is the one copy a ridge's fade-out triangles close onto (the copy of
/// the end vertex, whose column every cell around it is cut at).
fn fade_out_apexes(surface: &MarchingSurface) -> Vec<bool> {
    let mut apex = vec![false; surface.copy_count()];
    for cell in &surface.strip_cells {
        if let VirtualCell::Triangle(t) = cell {
            for k in 0..3 {
                if surface.vertex[t[(k + 1) % 3]] == surface.vertex[t[(k + 2) % 3]] {
                    apex[t[k]] = true;
                }
            }
        }
    }
    apex
}

/// The cells of one prism layer (corners in wedge order) whose vertical edges at `apex` (the
/// copy there, `None` elsewhere) are fade-out apexes: the wedge itself without any; cut at the
/// one apex edge into a pyramid and a tet ([`WEDGE_APEX_SPLITS`]); with two or three, the three
/// tets of the diagonal split whose order starts at the apexes, lowest copy first. So every side
/// quad at an apex column is cut along the diagonal from the apex's lower corner, on both cells
/// that share it, and every other quad stays whole.
fn apex_first_cells(prism: &[usize], apex: [Option<usize>; 3]) -> Vec<(CellType, Vec<usize>)> {
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by_key(|&k| (apex[k].is_none(), apex[k]));
    let corners = |local: &[usize]| local.iter().map(|&k| prism[k]).collect::<Vec<usize>>();
    match apex.iter().filter(|a| a.is_some()).count() {
        0 => vec![(CellType::Wedge, prism.to_vec())],
        1 => {
            let (pyramid, tet) = WEDGE_APEX_SPLITS[order[0]];
            vec![(CellType::Pyramid, corners(&pyramid)), (CellType::Tetra, corners(&tet))]
        }
        _ => wedge_order_tets([order[0], order[1], order[2]]).iter().map(|t| (CellType::Tetra, corners(t))).collect(),
    }
}

/// Whether a layer cell is positive by the rules of formats/SPEC.md §3a.
pub fn layer_cell_is_positive(kind: CellType, corners: &[P3]) -> bool {
    let tets_positive = |tets: &[[usize; 4]]| tets.iter().all(|t| vec3::orient(corners[t[0]], corners[t[1]], corners[t[2]], corners[t[3]]) > 0.0);
    match kind {
        CellType::Wedge => tets_positive(&WEDGE_SPLIT_TETS),
        CellType::Pyramid => tets_positive(&PYRAMID_SPLIT_TETS),
        CellType::Tetra => tets_positive(&[[0, 1, 2, 3]]),
        CellType::Hexahedron => {
            let c: [P3; 8] = std::array::from_fn(|k| corners[k]);
            !hexahedron_is_inverted(&c)
        }
        _ => false,
    }
}

/// The first layer cell that is not positive.
fn first_fold(mesh_points: &[P3], cells: &[LayerCell], surface: &MarchingSurface, copies: usize) -> Option<InitialDefect3d> {
    let mut corners = Vec::with_capacity(8);
    for cell in cells {
        corners.clear();
        corners.extend(cell.corners.iter().map(|&i| mesh_points[i]));
        if !layer_cell_is_positive(cell.kind, &corners) {
            let at = surface.positions[cell.corners[0] % copies];
            return Some(InitialDefect3d::Fold { kind: cell.kind, source: cell.source, layer: cell.layer, at });
        }
    }
    None
}

/// The outer front against itself, the walls and the obstacles.
fn front_defect(
    mesh_points: &[P3],
    copies: usize,
    levels: usize,
    surface: &MarchingSurface,
    top_triangles: &[[usize; 3]],
    obstacle_points: &[P3],
    obstacles: &[[usize; 3]],
) -> Option<InitialDefect3d> {
    let top = (levels - 1) * copies;
    let front: Vec<[usize; 3]> = top_triangles.iter().map(|t| t.map(|c| top + c)).collect();
    let at = |t: [usize; 3], all: &[P3]| all[t[0]];
    match first_defect(mesh_points, &front) {
        Some(SurfaceDefect::Degenerate(t)) => return Some(InitialDefect3d::DegenerateFront { at: at(front[t], mesh_points) }),
        Some(SurfaceDefect::Intersecting(t, _)) => return Some(InitialDefect3d::FrontCrossesItself { at: at(front[t], mesh_points) }),
        None => {}
    }
    // The walls are the level-0 facets over their copies.
    if let Some(SurfaceDefect::Intersecting(t, _)) = first_defect_between(mesh_points, &front, &surface.facets) {
        return Some(InitialDefect3d::FrontMeetsWall { at: at(front[t], mesh_points) });
    }
    let mut all = mesh_points.to_vec();
    all.extend_from_slice(obstacle_points);
    let shifted: Vec<[usize; 3]> = obstacles.iter().map(|t| t.map(|v| v + mesh_points.len())).collect();
    if let Some(SurfaceDefect::Intersecting(t, _)) = first_defect_between(&all, &front, &shifted) {
        return Some(InitialDefect3d::FrontMeetsObstacle { at: at(front[t], &all) });
    }
    // Columns against the wall facets not at their own foot, and against the obstacles.
    let columns: Vec<[usize; 2]> = (0..copies).map(|c| [c, top + c]).collect();
    let mut boundaries = surface.facets.clone();
    boundaries.extend_from_slice(&shifted);
    let facets = surface.facets.len();
    let at_foot = |c: usize, j: usize| j < facets && boundaries[j].iter().any(|&v| surface.vertex[v] == surface.vertex[c]);
    if let Some((c, _)) = first_segment_crossing(&all, &columns, &boundaries, at_foot) {
        return Some(InitialDefect3d::ColumnCrosses { at: surface.positions[c] });
    }
    None
}

/// The initial stage on a 3D normals-stage mesh (formats/SPEC.md §3b): the layered mesh with the
/// wall cells at level 0, the front triangles at level N + 1 and the carried boundaries.
pub fn build_initial_surface_mesh(front_mesh: &Mesh, options: &InitialOptions) -> Result<(Mesh, InitialReport), StageError> {
    let (surface, carried) = MarchingSurface::from_mesh(front_mesh)?;
    let (layers, from_spacing) = match options.layers {
        Some(n) => (n, false),
        None => {
            let lengths: Vec<f64> = surface
                .facets
                .iter()
                .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
                .map(|(a, b)| vec3::norm(vec3::sub(surface.positions[a], surface.positions[b])))
                .collect();
            let mean = lengths.iter().sum::<f64>() / lengths.len().max(1) as f64;
            (layers_from_spacing(mean, options.first_height, options.growth)?, true)
        }
    };
    let heights = LayerHeights::new(options.first_height, options.growth, layers, options.retention)?;
    let options_3d = InitialOptions3d { heights, initial_height: options.initial_height, max_halvings: options.max_halvings };
    let initial = build_initial_mesh_3d(&surface, &carried.points, &carried.triangles, &options_3d)?;
    let mut mesh = layered_mesh(&surface, &carried, &initial, &heights);
    mesh.boundary_names = front_mesh.boundary_names.clone();
    mesh.parameters = front_mesh.parameters.clone();
    mesh.parameters.insert(parameter::DIMENSION.into(), 3.0);
    mesh.parameters.insert(parameter::FIRST_HEIGHT.into(), heights.first_height);
    mesh.parameters.insert(parameter::GROWTH.into(), heights.growth);
    mesh.parameters.insert(parameter::LAYERS.into(), heights.layers as f64);
    mesh.parameters.insert(parameter::RETENTION.into(), heights.retention);
    mesh.parameters.insert(parameter::INITIAL_HEIGHT.into(), initial.height);
    let halvings = initial
        .halvings
        .iter()
        .map(|h| RejectedHeight { rejected_height: h.rejected_height, defect: InitialDefect::Surface(h.defect) })
        .collect();
    let report = InitialReport {
        heights,
        layers_from_spacing: from_spacing,
        start_height: initial.start_height,
        initial_height: initial.height,
        halvings,
    };
    Ok((mesh, report))
}

/// The mesh of SPEC.md §3b: points level by level then the carried ones; layer cells, wall
/// cells (level 0), front triangles (level N + 1), carried triangles.
fn layered_mesh(surface: &MarchingSurface, carried: &CarriedSurface, initial: &InitialMesh3d, heights: &LayerHeights) -> Mesh {
    let copies = initial.copies;
    let mut mesh = Mesh::new(3);
    mesh.points = initial.points.clone();
    mesh.points.extend_from_slice(&carried.points);
    let total = mesh.points.len();
    let (mut column, mut level, mut wall_vertex) = (vec![-1; total], vec![-1; total], vec![0; total]);
    let mut normal = vec![0.0; 3 * total];
    for l in 0..initial.levels {
        for c in 0..copies {
            column[l * copies + c] = c as i32;
            level[l * copies + c] = l as i32;
        }
    }
    wall_vertex[..copies].copy_from_slice(&surface.wall_vertex_flags());
    for c in 0..copies {
        normal[3 * c..3 * c + 3].copy_from_slice(&surface.normals[c]);
    }
    let mut columns = BoundaryColumns::default();
    let mut layer = Vec::new();
    for cell in &initial.cells {
        mesh.push_cell(cell.kind, &cell.corners);
        let region = if cell.layer < heights.layers { Region::WallLayer } else { Region::Retention };
        columns.push(region.code(), 0, cell.source as i32);
        layer.push(cell.layer as i32);
    }
    surface.push_wall_cells(&mut mesh, &mut columns, 0);
    for (t, &s) in initial.front.iter().zip(&initial.front_source) {
        mesh.push_cell(CellType::Triangle, t);
        columns.push(Region::Front.code(), 0, s as i32);
    }
    push_carried(&mut mesh, &mut columns, carried, initial.points.len(), surface.wall_cell_count());
    layer.resize(mesh.cell_count(), -1);
    columns.insert_into(&mut mesh);
    let int = |values: Vec<i32>| Array::Int { components: 1, values };
    mesh.cell_data.insert(names::LAYER.into(), int(layer));
    mesh.point_data.insert(names::COLUMN.into(), int(column));
    mesh.point_data.insert(names::LEVEL.into(), int(level));
    mesh.point_data.insert(names::WALL_VERTEX.into(), int(wall_vertex));
    mesh.point_data.insert(names::NORMAL.into(), Array::Float { components: 3, values: normal });
    mesh
}
