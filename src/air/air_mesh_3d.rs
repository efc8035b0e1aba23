//! The 3D air mesh (paper §2 item 3, §4.2.4; the 2D one is [`crate::air::air_mesh_2d`]):
//! tetrahedra filling the space between the outer front (the region-6 triangles on top of the
//! retention layer, level N + 1) and the far field (region 7) with any other carried boundary
//! (region 8), so that a solver step that keeps every air tet positive cannot make two fronts, or
//! a front and the far field, touch.
//!
//! The tetrahedralisation is TetGen's ([`crate::mesher::tetgen`]) of those triangles, each kept
//! whole as a face (`-Y`: no Steiner point on a front or far-field triangle). Unlike the 2D CDT it
//! may add points inside the air (a constrained tetrahedralisation without them need not exist,
//! and the radius-edge bound [`RADIUS_EDGE`] adds more): they are appended after the mesh's points
//! as free air points (`column` and `level` −1, `wall_vertex` 0, `normal` 0).
//!
//! Which side is air: TetGen meshes every region the triangles enclose (the bodies inside their
//! fronts too), without hole points; the air is what is connected, across tet faces that are not
//! boundary triangles, to the fluid side of a front or far-field triangle (their right-hand
//! normals point into the air: away from the layers for the front, inwards for the far field).
//! This needs no point inside a body, so several bodies and a body inside another's cavity are
//! the same case (docs/DECISIONS.md, "3D air mesh"). Every boundary triangle must then have air
//! on exactly one side, which is checked.

use crate::error::StageError;
use crate::formats::{CellType, Mesh, Region};
use crate::geometry::vec3::{cross, dot, orient, sub, P3};
use crate::layered::cell_topology::TET_FACES;
use crate::layered::mesh_cells::{self, CellTags};
use crate::mesher::tetgen::{tetrahedralize, TetgenInput, TetgenOptions};
use crate::quality::dihedral_angle::min_dihedral_angle_deg;
use std::collections::{HashMap, HashSet};

/// TetGen's radius-edge ratio bound for the air (`-q`), and no volume bound, so the air tets
/// grade from the front's size to the far field's (measured in docs/DECISIONS.md, "3D air mesh").
pub const RADIUS_EDGE: f64 = 2.0;

/// The input is not a layered 3D mesh: `why` says what is missing.
fn not_layered(why: impl std::fmt::Display) -> StageError {
    StageError::bad_input(format!("not a layered mesh ({why}): run bl-initial first"))
}

/// The boundary of the air, fixed for a given layer mesh, as mesh point indices.
#[derive(Clone, Debug, PartialEq)]
pub struct AirTopology3d {
    /// Every front and boundary vertex, then the interior air points to keep (in this order).
    pub vertices: Vec<usize>,
    /// Front triangles (region 6), right-hand normal into the air.
    pub front: Vec<[usize; 3]>,
    /// Far-field triangles (region 7), right-hand normal into the air.
    pub far_field: Vec<[usize; 3]>,
    /// Other carried boundary triangles (region 8): walls of the air, whichever their orientation.
    pub other: Vec<[usize; 3]>,
}

impl AirTopology3d {
    /// Reads the front (region 6) and the far field (7) and other boundaries (8) of a 3D mesh;
    /// `interior` are points to keep as vertices of the air (none for a fresh air mesh).
    pub fn from_mesh(mesh: &Mesh, interior: &[usize]) -> Result<AirTopology3d, StageError> {
        if mesh.dimension != 3 {
            return Err(StageError::bad_input(format!("the 3D air mesh needs a 3D mesh, got dimension {}", mesh.dimension)));
        }
        let regions = mesh_cells::cell_regions(mesh).map_err(not_layered)?;
        let (mut front, mut far_field, mut other) = (Vec::new(), Vec::new(), Vec::new());
        for (i, region) in regions.iter().enumerate() {
            let list = match region {
                Some(Region::Front) => &mut front,
                Some(Region::FarField) => &mut far_field,
                Some(Region::Boundary) => &mut other,
                _ => continue,
            };
            if mesh.cell_types[i] != CellType::Triangle {
                return Err(StageError::bad_input(format!(
                    "boundary cell {i} (region {}) is a {}, not a triangle",
                    region.map_or(0, Region::code),
                    mesh.cell_types[i].name()
                )));
            }
            let c = mesh.cell(i);
            list.push([c[0], c[1], c[2]]);
        }
        if front.is_empty() {
            return Err(not_layered("no front triangles (region 6)"));
        }
        if far_field.is_empty() {
            return Err(StageError::bad_input("the mesh carries no far-field triangles (region 7): run bl-normals with --farfield"));
        }
        let mut vertices = Vec::new();
        let mut seen = HashSet::new();
        for &v in front.iter().chain(&far_field).chain(&other).flatten().chain(interior) {
            if seen.insert(v) {
                vertices.push(v);
            }
        }
        Ok(AirTopology3d { vertices, front, far_field, other })
    }
}

/// A fresh air mesh: tets over the mesh's points followed by `added` points.
#[derive(Clone, Debug, PartialEq)]
pub struct AirRebuild {
    /// Positive by formats/SPEC.md §3a; an index ≥ the number of points given is `added[index − n]`.
    pub tets: Vec<[usize; 4]>,
    /// Points TetGen added inside the air, in its order.
    pub added: Vec<P3>,
}

/// Canonical key of an oriented triangle: its cyclic rotation starting at the smallest index.
fn oriented(f: [usize; 3]) -> [usize; 3] {
    let r = (0..3).min_by_key(|&k| f[k]).unwrap_or(0);
    [f[r], f[(r + 1) % 3], f[(r + 2) % 3]]
}

fn unoriented(mut f: [usize; 3]) -> [usize; 3] {
    f.sort_unstable();
    f
}

/// The air tets for the current positions `points` (mesh numbering): TetGen's tetrahedralisation
/// of the topology's triangles, the tets on the air side kept. `options.quality` None adds no
/// point but the ones boundary recovery needs.
///
/// Contract for a solver that re-meshes its air (the boundary moved, the far field did not): the
/// same triangles and the same `topology` at the current coordinates give a valid air mesh whose
/// boundary faces are exactly the topology's triangles, every tet strictly positive (exact
/// orient3d); the interior points of the topology stay vertices where TetGen keeps them; points TetGen
/// adds come back in `added` (numbered from `points.len()`). It fails (never returns a partial
/// mesh) when the fronts touch or cross: the solver then keeps its current air mesh.
pub fn rebuild_air_3d(points: &[P3], topology: &AirTopology3d, options: &TetgenOptions) -> Result<AirRebuild, StageError> {
    let local: HashMap<usize, usize> = topology.vertices.iter().enumerate().map(|(l, &g)| (g, l)).collect();
    let positions: Vec<P3> = topology
        .vertices
        .iter()
        .map(|&g| points.get(g).copied())
        .collect::<Option<_>>()
        .ok_or_else(|| StageError::bad_input("a front or far-field vertex is out of range"))?;
    let to_local = |t: &[usize; 3]| t.map(|g| local[&g]);
    let seeds: Vec<[usize; 3]> = topology.front.iter().chain(&topology.far_field).map(to_local).collect();
    let walls: Vec<[usize; 3]> = seeds.iter().copied().chain(topology.other.iter().map(to_local)).collect();
    let facets: Vec<Vec<usize>> = walls.iter().map(|t| t.to_vec()).collect();
    let markers: Vec<i32> = topology
        .front
        .iter()
        .map(|_| Region::Front.code())
        .chain(topology.far_field.iter().map(|_| Region::FarField.code()))
        .chain(topology.other.iter().map(|_| Region::Boundary.code()))
        .collect();
    let input = TetgenInput { points: &positions, facets: &facets, facet_markers: &markers, holes: &[], regions: &[], sizes: None };
    let out = tetrahedralize(&input, options)?;
    // every tet's outward faces (SPEC §3a, TET_FACES), oriented: a face is shared by the tet that
    // has it one way round and its neighbour that has it the other way round
    let mut owner: HashMap<[usize; 3], usize> = HashMap::with_capacity(4 * out.tets.len());
    for (i, t) in out.tets.iter().enumerate() {
        for f in TET_FACES {
            owner.insert(oriented(f.map(|k| t[k])), i);
        }
    }
    let barrier: HashSet<[usize; 3]> = walls.iter().map(|&f| unoriented(f)).collect();
    let describe = |k: usize| -> String {
        let (kind, i) = if k < topology.front.len() {
            ("front", k)
        } else if k < seeds.len() {
            ("far-field", k - topology.front.len())
        } else {
            ("boundary", k - seeds.len())
        };
        let t = if k < topology.front.len() {
            topology.front[i]
        } else if k < seeds.len() {
            topology.far_field[i]
        } else {
            topology.other[i]
        };
        format!("{kind} triangle {t:?}")
    };
    // the fluid side of a seed triangle (a, b, c) is the tet whose outward face is (a, c, b)
    let mut air = vec![false; out.tets.len()];
    let mut stack = Vec::new();
    for (k, f) in seeds.iter().enumerate() {
        let Some(&t) = owner.get(&oriented([f[0], f[2], f[1]])) else {
            return Err(StageError::failed(format!(
                "air mesh: {} has no tetrahedron on its fluid side (is it oriented with its normal into the air?)",
                describe(k)
            )));
        };
        if !air[t] {
            air[t] = true;
            stack.push(t);
        }
    }
    while let Some(t) = stack.pop() {
        let tet = out.tets[t];
        for f in TET_FACES {
            let face = f.map(|k| tet[k]);
            if barrier.contains(&unoriented(face)) {
                continue;
            }
            if let Some(&n) = owner.get(&oriented([face[0], face[2], face[1]])) {
                if !air[n] {
                    air[n] = true;
                    stack.push(n);
                }
            }
        }
    }
    // every boundary triangle has air on exactly one side
    for (k, f) in walls.iter().enumerate() {
        let inside = owner.get(&oriented([f[0], f[2], f[1]])).is_some_and(|&t| air[t]);
        let outside = owner.get(&oriented(*f)).is_some_and(|&t| air[t]);
        let expected = if k < seeds.len() { inside && !outside } else { inside != outside };
        if !expected {
            return Err(StageError::failed(format!(
                "air mesh: {} has air on {} (the fronts and the far field must close the air off)",
                describe(k),
                if inside && outside { "both sides" } else { "neither side" }
            )));
        }
    }
    // back to mesh numbering; TetGen's added points that an air tet uses are appended in order
    let n_local = positions.len();
    let mut added_index = vec![usize::MAX; out.points.len() - n_local];
    let mut added = Vec::new();
    let mut tets = Vec::with_capacity(air.iter().filter(|&&a| a).count());
    for (t, _) in out.tets.iter().zip(&air).filter(|(_, &a)| a) {
        let global = t.map(|l| {
            if l < n_local {
                topology.vertices[l]
            } else {
                let slot = &mut added_index[l - n_local];
                if *slot == usize::MAX {
                    *slot = points.len() + added.len();
                    added.push(out.points[l]);
                }
                *slot
            }
        });
        tets.push(global);
    }
    let at = |i: usize| if i < points.len() { points[i] } else { added[i - points.len()] };
    if let Some(t) = tets.iter().find(|t| !(orient(at(t[0]), at(t[1]), at(t[2]), at(t[3])) > 0.0)) {
        return Err(StageError::failed(format!("air tetrahedron {t:?} has non-positive volume")));
    }
    Ok(AirRebuild { tets, added })
}

/// The layer mesh with its air tets (region 3, layer and source −1, marker 0) appended after the
/// other cells and TetGen's added points after the other points (`column`, `level` −1, other
/// point arrays 0). Air cells already present are replaced, and points only they used dropped.
/// Also returns the number of added points.
pub fn build_air_mesh_3d(layers: &Mesh, options: &TetgenOptions) -> Result<(Mesh, usize), StageError> {
    let regions = mesh_cells::cell_regions(layers).map_err(not_layered)?;
    let mut mesh = layers.clone();
    if regions.contains(&Some(Region::Air)) {
        let mut used_elsewhere = vec![false; mesh.point_count()];
        for (i, region) in regions.iter().enumerate() {
            if *region != Some(Region::Air) {
                for &v in mesh.cell(i) {
                    used_elsewhere[v] = true;
                }
            }
        }
        mesh_cells::retain_cells(&mut mesh, |i| regions[i] != Some(Region::Air));
        mesh_cells::drop_points(&mut mesh, &used_elsewhere.iter().map(|&u| !u).collect::<Vec<_>>());
    }
    let topology = AirTopology3d::from_mesh(&mesh, &[])?;
    let rebuilt = rebuild_air_3d(&mesh.points, &topology, options)?;
    for &p in &rebuilt.added {
        mesh_cells::push_plain_point(&mut mesh, p);
    }
    for t in &rebuilt.tets {
        mesh_cells::push_tagged_cell(&mut mesh, CellType::Tetra, t, CellTags::volume(Region::Air));
    }
    Ok((mesh, rebuilt.added.len()))
}

/// Shape quality of a set of tets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirQuality3d {
    /// Smallest dihedral angle, degrees.
    pub min_dihedral_deg: f64,
    /// Smallest mean ratio 12·(3V)^(2/3) / Σ edge² (1 regular, 0 degenerate, negative inverted).
    pub min_shape: f64,
    /// Smallest signed volume.
    pub min_volume: f64,
}

/// The mean ratio 12·(3V)^(2/3) / Σ edge² of a tet (1 regular, ≤ 0 flat or inverted).
pub fn tet_shape(p: [P3; 4]) -> f64 {
    let volume = dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0;
    let mut squares = 0.0;
    for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        let e = sub(p[i], p[j]);
        squares += dot(e, e);
    }
    let scaled = (3.0 * volume.abs()).powf(2.0 / 3.0).copysign(volume);
    if squares > 0.0 {
        12.0 * scaled / squares
    } else {
        0.0
    }
}

/// Quality of `tets` at the positions `points`.
pub fn air_quality_3d(points: &[P3], tets: &[[usize; 4]]) -> AirQuality3d {
    let mut q = AirQuality3d { min_dihedral_deg: 180.0, min_shape: 1.0, min_volume: f64::INFINITY };
    for t in tets {
        let p = t.map(|v| points[v]);
        let volume = dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0;
        q.min_dihedral_deg = q.min_dihedral_deg.min(if volume > 0.0 { min_dihedral_angle_deg(p) } else { 0.0 });
        q.min_shape = q.min_shape.min(tet_shape(p));
        q.min_volume = q.min_volume.min(volume);
    }
    q
}
