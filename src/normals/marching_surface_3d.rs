//! The wall surface over the marching copies (formats/SPEC.md §3b), as `bl-normals` writes it and
//! `bl-initial` reads it: every copy of a wall vertex is a point of its own (coincident with the
//! other copies of that vertex, `wall_vertex` 1 for the first, 2 for the others) carrying its unit
//! `normal`; the wall cells (region 5) over the copies are the real facets (three distinct
//! positions), the ridges' strip cells (quads over two positions, and the triangles over two
//! positions where a ridge fades out) and the corners' fan triangles (one position), so that the
//! surface over the copies is closed. A reader tells the kinds apart by the number of distinct
//! positions among a cell's corners (exact comparison: coincident copies are written with the
//! same coordinates, distinct wall vertices never share them).

use super::surface_sides_3d::{SurfaceNormals, VirtualCell};
use crate::error::StageError;
use crate::formats::{names, Array, CellType, Mesh, Region};
use crate::geometry::vec3::{self, P3};
use std::collections::HashMap;

/// The marker of a wall (SPEC.md §5).
const WALL_MARKER: i32 = 1;

/// The wall surface over the copies of its vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct MarchingSurface {
    /// Per copy: the position of its wall vertex.
    pub positions: Vec<P3>,
    /// Per copy: its unit marching direction.
    pub normals: Vec<P3>,
    /// Per copy: its wall vertex (0-based, in order of first copy).
    pub vertex: Vec<usize>,
    /// Per wall vertex: its position.
    pub vertex_positions: Vec<P3>,
    /// Real facets over copies, right-hand normal into the fluid.
    pub facets: Vec<[usize; 3]>,
    /// Boundary marker of each facet.
    pub facet_markers: Vec<i32>,
    /// Strip cells over copies: quads (a, b, c, d) with a, b copies of one vertex and c, d of the
    /// next, and the triangles where a ridge fades out; oriented with the surface.
    pub strip_cells: Vec<VirtualCell>,
    /// Fan triangles over copies of one corner vertex.
    pub fan_triangles: Vec<[usize; 3]>,
}

/// The boundaries without layers (far field, named boundaries) carried through the stages.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CarriedSurface {
    pub points: Vec<P3>,
    pub triangles: Vec<[usize; 3]>,
    pub regions: Vec<i32>,
    pub markers: Vec<i32>,
}

/// One wall cell over copies, in the stage's numbering (facets, strip cells, fan triangles).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallCell<'a> {
    Facet(&'a [usize; 3]),
    Strip(&'a VirtualCell),
    Fan(&'a [usize; 3]),
}

impl WallCell<'_> {
    pub fn copies(&self) -> &[usize] {
        match self {
            WallCell::Facet(t) | WallCell::Fan(t) => &t[..],
            WallCell::Strip(c) => c.copies(),
        }
    }
}

impl MarchingSurface {
    /// The surface over the copies of `normals`, made on the wall (`points`, `triangles`).
    pub fn from_normals(points: &[P3], normals: &SurfaceNormals, facet_markers: Vec<i32>) -> MarchingSurface {
        let strip_cells = normals.strips.iter().flat_map(|s| s.cells.iter().copied()).collect();
        let fan_triangles = normals.fans.iter().flat_map(|f| f.triangles.iter().copied()).collect();
        MarchingSurface {
            positions: normals.copies.iter().map(|c| points[c.vertex]).collect(),
            normals: normals.copies.iter().map(|c| c.normal).collect(),
            vertex: normals.copies.iter().map(|c| c.vertex).collect(),
            vertex_positions: points.to_vec(),
            facets: normals.triangle_copies.clone(),
            facet_markers,
            strip_cells,
            fan_triangles,
        }
    }

    /// Per copy: `wall_vertex` 1 for the first copy of its wall vertex, 2 for the others.
    pub fn wall_vertex_flags(&self) -> Vec<i32> {
        let mut seen = vec![false; self.vertex_positions.len()];
        self.vertex.iter().map(|&v| if std::mem::replace(&mut seen[v], true) { 2 } else { 1 }).collect()
    }

    pub fn copy_count(&self) -> usize {
        self.positions.len()
    }

    /// Every wall cell in the stage's numbering: the `source` of the layer cells above it.
    pub fn wall_cells(&self) -> impl Iterator<Item = WallCell<'_>> + '_ {
        self.facets
            .iter()
            .map(WallCell::Facet)
            .chain(self.strip_cells.iter().map(WallCell::Strip))
            .chain(self.fan_triangles.iter().map(WallCell::Fan))
    }

    pub fn wall_cell_count(&self) -> usize {
        self.facets.len() + self.strip_cells.len() + self.fan_triangles.len()
    }

    /// The facets over wall vertices (the walls themselves).
    pub fn wall_triangles(&self) -> Vec<[usize; 3]> {
        self.facets.iter().map(|t| t.map(|c| self.vertex[c])).collect()
    }

    /// The offset front's faces as triangles over copies, each strip quad (a, b, c, d) split into
    /// (a, b, c) and (a, c, d) (the same split as [`SurfaceNormals::front_triangles`]).
    pub fn front_triangles(&self) -> Vec<[usize; 3]> {
        let mut triangles = Vec::new();
        for cell in self.wall_cells() {
            let face = cell.copies();
            for k in 1..face.len() - 1 {
                triangles.push([face[0], face[k], face[k + 1]]);
            }
        }
        triangles
    }

    /// The wall cells and their copies as a `bl-normals` mesh (SPEC.md §3b): copy c is point c,
    /// the carried boundaries' points follow.
    pub fn to_mesh(&self, carried: &CarriedSurface) -> Mesh {
        let mut mesh = Mesh::new(3);
        let copies = self.copy_count();
        mesh.points.extend_from_slice(&self.positions);
        mesh.points.extend_from_slice(&carried.points);
        let mut normal = Vec::with_capacity(3 * mesh.points.len());
        let mut wall_vertex = self.wall_vertex_flags();
        for n in &self.normals {
            normal.extend_from_slice(n);
        }
        normal.resize(3 * mesh.points.len(), 0.0);
        wall_vertex.resize(mesh.points.len(), 0);
        let mut columns = BoundaryColumns::default();
        self.push_wall_cells(&mut mesh, &mut columns, 0);
        push_carried(&mut mesh, &mut columns, carried, copies, self.wall_cell_count());
        columns.insert_into(&mut mesh);
        mesh.point_data.insert(names::NORMAL.into(), Array::Float { components: 3, values: normal });
        mesh.point_data.insert(names::WALL_VERTEX.into(), Array::Int { components: 1, values: wall_vertex });
        mesh
    }

    /// The wall cells over the copies at `offset + copy`, region 5, `source` their number.
    pub fn push_wall_cells(&self, mesh: &mut Mesh, columns: &mut BoundaryColumns, offset: usize) {
        // A strip or fan carries the marker of the first facet at its first copy's vertex.
        let mut vertex_marker = vec![WALL_MARKER; self.vertex_positions.len()];
        for (t, &m) in self.facets.iter().zip(&self.facet_markers).rev() {
            for &c in t {
                vertex_marker[self.vertex[c]] = m;
            }
        }
        for (s, cell) in self.wall_cells().enumerate() {
            let copies: Vec<usize> = cell.copies().iter().map(|&c| offset + c).collect();
            mesh.push_cell(if copies.len() == 4 { CellType::Quad } else { CellType::Triangle }, &copies);
            let marker = match cell {
                WallCell::Facet(_) => self.facet_markers[s],
                _ => vertex_marker[self.vertex[cell.copies()[0]]],
            };
            columns.push(Region::Wall.code(), marker, s as i32);
        }
    }

    /// The marching surface and the carried boundaries of a `bl-normals` mesh (any point numbering).
    pub fn from_mesh(mesh: &Mesh) -> Result<(MarchingSurface, CarriedSurface), StageError> {
        let missing = |what: &str| StageError::bad_input(format!("{what} missing: run bl-normals first"));
        let region = mesh.cell_int(names::REGION).ok_or_else(|| missing("cell array 'region'"))?;
        let marker = mesh.cell_int(names::MARKER).ok_or_else(|| missing("cell array 'marker'"))?;
        let normal = mesh.point_float(names::NORMAL).ok_or_else(|| missing("point array 'normal'"))?;
        if mesh.point_data.get(names::NORMAL).map(Array::components) != Some(3) {
            return Err(StageError::bad_input("point array 'normal' must have 3 components"));
        }
        let mut copy_of_point: Vec<Option<usize>> = vec![None; mesh.points.len()];
        let mut wall_cells: Vec<(Vec<usize>, i32)> = Vec::new();
        let mut carried = CarriedSurface::default();
        let mut carried_of_point: HashMap<usize, usize> = HashMap::new();
        for (i, (kind, cell)) in mesh.cells().enumerate() {
            let r = region[i];
            if r == Region::Wall.code() {
                if !matches!(kind, CellType::Triangle | CellType::Quad) {
                    return Err(StageError::bad_input(format!("wall cell {i} is a {kind:?}, not a triangle or quad")));
                }
                wall_cells.push((cell.to_vec(), marker[i]));
            } else if r == Region::FarField.code() || r == Region::Boundary.code() {
                if kind != CellType::Triangle {
                    return Err(StageError::bad_input(format!("boundary cell {i} is a {kind:?}, not a triangle")));
                }
                let t: [usize; 3] = std::array::from_fn(|k| {
                    let next = carried_of_point.len();
                    *carried_of_point.entry(cell[k]).or_insert(next)
                });
                carried.triangles.push(t);
                carried.regions.push(r);
                carried.markers.push(marker[i]);
            } else {
                return Err(StageError::bad_input(format!(
                    "cell {i} has region {r}: a bl-normals surface holds walls and boundaries only"
                )));
            }
        }
        if wall_cells.is_empty() {
            return Err(StageError::bad_input("no wall cells (region 5): nothing to grow layers from"));
        }
        carried.points = vec![[0.0; 3]; carried_of_point.len()];
        for (&p, &c) in &carried_of_point {
            carried.points[c] = mesh.points[p];
        }
        // Copies numbered in point order, so a bl-normals file maps copy c to point c.
        for (cell, _) in &wall_cells {
            for &p in cell {
                copy_of_point[p] = Some(0);
            }
        }
        let mut points_of_copy = Vec::new();
        for (p, slot) in copy_of_point.iter_mut().enumerate() {
            if slot.is_some() {
                *slot = Some(points_of_copy.len());
                points_of_copy.push(p);
            }
        }
        let positions: Vec<P3> = points_of_copy.iter().map(|&p| mesh.points[p]).collect();
        let mut normals = Vec::with_capacity(positions.len());
        for &p in &points_of_copy {
            let n = [normal[3 * p], normal[3 * p + 1], normal[3 * p + 2]];
            let unit = vec3::unit(n).filter(|_| (vec3::norm(n) - 1.0).abs() < 1e-6).ok_or_else(|| {
                let q = mesh.points[p];
                StageError::bad_input(format!("wall point at ({:e}, {:e}, {:e}) has no unit normal", q[0], q[1], q[2]))
            })?;
            normals.push(unit);
        }
        let mut vertex_of_position: HashMap<[u64; 3], usize> = HashMap::new();
        let mut vertex_positions = Vec::new();
        let vertex: Vec<usize> = positions
            .iter()
            .map(|p| {
                let key = p.map(|x| (x + 0.0).to_bits());
                *vertex_of_position.entry(key).or_insert_with(|| {
                    vertex_positions.push(*p);
                    vertex_positions.len() - 1
                })
            })
            .collect();
        let mut surface = MarchingSurface {
            positions,
            normals,
            vertex,
            vertex_positions,
            facets: Vec::new(),
            facet_markers: Vec::new(),
            strip_cells: Vec::new(),
            fan_triangles: Vec::new(),
        };
        for (cell, m) in wall_cells {
            let c: Vec<usize> = cell.iter().map(|&p| copy_of_point[p].unwrap_or(0)).collect();
            let v: Vec<usize> = c.iter().map(|&x| surface.vertex[x]).collect();
            let at = || {
                let q = surface.positions[c[0]];
                format!("({:e}, {:e}, {:e})", q[0], q[1], q[2])
            };
            match c.len() {
                3 if v[0] != v[1] && v[1] != v[2] && v[2] != v[0] => {
                    surface.facets.push([c[0], c[1], c[2]]);
                    surface.facet_markers.push(m);
                }
                3 if v[0] == v[1] && v[1] == v[2] => surface.fan_triangles.push([c[0], c[1], c[2]]),
                3 => surface.strip_cells.push(VirtualCell::Triangle([c[0], c[1], c[2]])),
                4 if v[0] == v[1] && v[2] == v[3] && v[1] != v[2] => {
                    surface.strip_cells.push(VirtualCell::Quad([c[0], c[1], c[2], c[3]]))
                }
                _ => {
                    return Err(StageError::bad_input(format!(
                        "the wall quad at {} is not a ridge strip (two copies of one vertex, then two of the next)",
                        at()
                    )))
                }
            }
        }
        Ok((surface, carried))
    }
}

/// The per-cell arrays `region`, `marker`, `source` of boundary cells, pushed cell by cell.
#[derive(Clone, Debug, Default)]
pub struct BoundaryColumns {
    pub region: Vec<i32>,
    pub marker: Vec<i32>,
    pub source: Vec<i32>,
}

impl BoundaryColumns {
    pub fn push(&mut self, region: i32, marker: i32, source: i32) {
        self.region.push(region);
        self.marker.push(marker);
        self.source.push(source);
    }

    /// Inserts the arrays (and `layer` when given, -1 on cells without one).
    pub fn insert_into(self, mesh: &mut Mesh) {
        let int = |values: Vec<i32>| Array::Int { components: 1, values };
        mesh.cell_data.insert(names::REGION.into(), int(self.region));
        mesh.cell_data.insert(names::MARKER.into(), int(self.marker));
        mesh.cell_data.insert(names::SOURCE.into(), int(self.source));
    }
}

/// The carried boundaries' triangles over the points at `offset + point`, `source` after the
/// wall cells.
pub fn push_carried(mesh: &mut Mesh, columns: &mut BoundaryColumns, carried: &CarriedSurface, offset: usize, first_source: usize) {
    for (n, t) in carried.triangles.iter().enumerate() {
        mesh.push_cell(CellType::Triangle, &t.map(|v| offset + v));
        columns.push(carried.regions[n], carried.markers[n], (first_source + n) as i32);
    }
}
