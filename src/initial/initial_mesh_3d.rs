//! The thin initial prism mesh on a closed triangle surface (the paper, §3.1 and Algorithm 1,
//! in 3D): every copy of a wall vertex ([`crate::normals::surface_sides_3d`]) marches along its
//! direction; one thick layer of total height H_all is halved until
//!
//! 1. no layer cell folds: each wall facet's wedge in each of the N + 1 layers has all 18 split
//!    tets positive (exact `orient3d`, `cell_topology::WEDGE_SPLIT_TETS`). A tet's volume is cubic,
//!    not linear, in the height, so every layer is checked, not only the thick one;
//! 2. the outer front (level N + 1: the facets' tops, the strips' quads split into triangles and
//!    the fans' triangles) intersects neither itself — hence no other body's front — nor any
//!    wall, nor the given obstacles (a far field, boundaries without layers), by the BVH and
//!    exact test of [`crate::initial::front_intersection_3d`].
//!
//! The layers split the total in the proportions α·γ^k, the retention layer β × the layer below
//! ([`LayerHeights`]). H_all starts from the ideal total height or from `initial_height`.
//!
//! The result is plain arrays: points level by level (copy c of level l at l·copies + c), the
//! wedges of the real facets, and the outer front's triangles. The cells over the strips and fans
//! (zero-area at the wall) are not built here; their tops are part of the checked front, and
//! their columns are the copies' columns.

use crate::error::StageError;
use crate::geometry::vec3::{self, P3};
use crate::initial::front_intersection_3d::{first_defect, first_defect_between, SurfaceDefect};
use crate::initial::halving::{halve_until_valid, RejectedHeight};
use crate::layered::cell_topology::WEDGE_SPLIT_TETS;
use crate::layered::layer_heights::LayerHeights;
use crate::normals::surface_sides_3d::SurfaceNormals;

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
    /// A split tet of the wedge of this wall facet in this layer is not positive.
    Fold { facet: usize, layer: usize, at: P3 },
    /// A triangle of the outer front is degenerate (collinear corners).
    DegenerateFront { at: P3 },
    /// Two triangles of the outer front meet.
    FrontCrossesItself { at: P3 },
    /// The outer front meets a wall.
    FrontMeetsWall { at: P3 },
    /// The outer front meets an obstacle (far field or another boundary).
    FrontMeetsObstacle { at: P3 },
}

impl std::fmt::Display for InitialDefect3d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, at) = match self {
            InitialDefect3d::Fold { facet, layer, at } => {
                return write!(f, "the wedge of wall facet {facet} folds in layer {layer} near ({:.6e}, {:.6e}, {:.6e})", at[0], at[1], at[2]);
            }
            InitialDefect3d::DegenerateFront { at } => ("a triangle of the front degenerates", at),
            InitialDefect3d::FrontCrossesItself { at } => ("the front meets itself", at),
            InitialDefect3d::FrontMeetsWall { at } => ("the front meets a wall", at),
            InitialDefect3d::FrontMeetsObstacle { at } => ("the front meets a boundary without layers", at),
        };
        write!(f, "{what} near ({:.6e}, {:.6e}, {:.6e})", at[0], at[1], at[2])
    }
}

/// One rejected height and why.
pub type Halving3d = RejectedHeight<InitialDefect3d>;

/// The initial layered mesh as plain arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialMesh3d {
    /// Copy c at level l (0 = wall, N + 1 = outer front) is point l·`copies` + c.
    pub points: Vec<P3>,
    pub copies: usize,
    /// N + 2.
    pub levels: usize,
    /// Wedges (bottom triangle, then the top above it; SPEC.md's wedge order) of the real facets,
    /// facet by facet, layer 0 (at the wall) to N (retention).
    pub wedges: Vec<[usize; 6]>,
    /// Facet and layer of each wedge.
    pub wedge_facet: Vec<usize>,
    pub wedge_layer: Vec<usize>,
    /// The outer front's triangles over level N + 1 points, counter-clockwise from the fluid.
    pub front: Vec<[usize; 3]>,
    /// H_all of this mesh.
    pub height: f64,
    pub start_height: f64,
    pub halvings: Vec<Halving3d>,
}

/// Builds the initial mesh over the wall surface (`points`, `triangles`, with its marching
/// directions `normals`), keeping the outer front off the `obstacles` (triangles over
/// `obstacle_points`; empty when there are none).
pub fn build_initial_mesh_3d(
    points: &[P3],
    triangles: &[[usize; 3]],
    normals: &SurfaceNormals,
    obstacle_points: &[P3],
    obstacles: &[[usize; 3]],
    options: &InitialOptions3d,
) -> Result<InitialMesh3d, StageError> {
    if normals.triangle_copies.len() != triangles.len() {
        return Err(StageError::bad_input("the marching directions belong to another surface"));
    }
    let heights = &options.heights;
    let start_height = options.initial_height.unwrap_or_else(|| heights.total_height());
    if !(start_height > 0.0 && start_height.is_finite()) {
        return Err(StageError::bad_input(format!("initial height must be positive, got {start_height}")));
    }
    // The walls and obstacles alone must be valid: no halving can fix them.
    let mut boundary_points = points.to_vec();
    boundary_points.extend_from_slice(obstacle_points);
    let mut boundaries = triangles.to_vec();
    boundaries.extend(obstacles.iter().map(|t| t.map(|v| v + points.len())));
    if let Some(defect) = first_defect(&boundary_points, &boundaries) {
        let t = match defect {
            SurfaceDefect::Degenerate(t) | SurfaceDefect::Intersecting(t, _) => boundaries[t],
        };
        let p = boundary_points[t[0]];
        return Err(StageError::bad_input(format!(
            "the boundaries themselves are invalid near ({:e}, {:e}, {:e}): {}",
            p[0],
            p[1],
            p[2],
            match defect {
                SurfaceDefect::Degenerate(_) => "a degenerate triangle",
                SurfaceDefect::Intersecting(..) => "two triangles intersect",
            }
        )));
    }

    let fractions = heights.level_fractions();
    let copies = normals.copies.len();
    let levels = fractions.len();
    let top_triangles = normals.front_triangles();
    let attempt = |height: f64| {
        let mesh_points = level_points(points, normals, &fractions, height);
        match first_fold(&mesh_points, normals, copies, levels, points)
            .or_else(|| front_defect(&mesh_points, copies, levels, normals, &top_triangles, obstacle_points, obstacles))
        {
            Some(defect) => Err(defect),
            None => Ok(mesh_points),
        }
    };
    let (mesh_points, height, halvings) = halve_until_valid(start_height, options.max_halvings, attempt)?;
    let top = (levels - 1) * copies;
    let front = top_triangles.iter().map(|t| t.map(|c| top + c)).collect();
    let (mut wedges, mut wedge_facet, mut wedge_layer) = (Vec::new(), Vec::new(), Vec::new());
    for (facet, corner) in normals.triangle_copies.iter().enumerate() {
        for layer in 0..levels - 1 {
            wedges.push(wedge(corner, layer, copies));
            wedge_facet.push(facet);
            wedge_layer.push(layer);
        }
    }
    Ok(InitialMesh3d { points: mesh_points, copies, levels, wedges, wedge_facet, wedge_layer, front, height, start_height, halvings })
}

/// Every copy at every level for total height `height`.
fn level_points(points: &[P3], normals: &SurfaceNormals, fractions: &[f64], height: f64) -> Vec<P3> {
    let mut all = Vec::with_capacity(fractions.len() * normals.copies.len());
    for &f in fractions {
        all.extend(normals.copies.iter().map(|c| vec3::add_scaled(points[c.vertex], c.normal, f * height)));
    }
    all
}

/// The wedge of a facet whose corners march along copies `corner`, in `layer`.
fn wedge(corner: &[usize; 3], layer: usize, copies: usize) -> [usize; 6] {
    let (bottom, top) = (layer * copies, (layer + 1) * copies);
    [bottom + corner[0], bottom + corner[1], bottom + corner[2], top + corner[0], top + corner[1], top + corner[2]]
}

/// The first facet (then layer) whose wedge has a non-positive split tet.
fn first_fold(mesh_points: &[P3], normals: &SurfaceNormals, copies: usize, levels: usize, points: &[P3]) -> Option<InitialDefect3d> {
    for (facet, corner) in normals.triangle_copies.iter().enumerate() {
        for layer in 0..levels - 1 {
            let w = wedge(corner, layer, copies).map(|i| mesh_points[i]);
            if WEDGE_SPLIT_TETS.iter().any(|t| !(vec3::orient(w[t[0]], w[t[1]], w[t[2]], w[t[3]]) > 0.0)) {
                let at = points[normals.copies[corner[0]].vertex];
                return Some(InitialDefect3d::Fold { facet, layer, at });
            }
        }
    }
    None
}

/// The outer front against itself, the walls and the obstacles.
fn front_defect(
    mesh_points: &[P3],
    copies: usize,
    levels: usize,
    normals: &SurfaceNormals,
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
    if let Some(SurfaceDefect::Intersecting(t, _)) = first_defect_between(mesh_points, &front, &normals.triangle_copies) {
        return Some(InitialDefect3d::FrontMeetsWall { at: at(front[t], mesh_points) });
    }
    if !obstacles.is_empty() {
        let mut all = mesh_points.to_vec();
        all.extend_from_slice(obstacle_points);
        let shifted: Vec<[usize; 3]> = obstacles.iter().map(|t| t.map(|v| v + mesh_points.len())).collect();
        if let Some(SurfaceDefect::Intersecting(t, _)) = first_defect_between(&all, &front, &shifted) {
            return Some(InitialDefect3d::FrontMeetsObstacle { at: at(front[t], &all) });
        }
    }
    None
}
