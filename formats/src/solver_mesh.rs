//! What the solver formats (.msh, .su2) export of a mesh: the volume cells (every cell of the
//! mesh's dimension except air) and one boundary group per marker (cells one dimension lower),
//! over the points those cells use, renumbered compactly in their original order.

use crate::{names, FormatError, Mesh, Region};

pub(crate) struct SolverMesh {
    /// Original indices of the exported points, ascending.
    pub points: Vec<usize>,
    /// Original point index → exported index (usize::MAX where not exported).
    pub new_index: Vec<usize>,
    /// Indices of the volume cells.
    pub volume: Vec<usize>,
    /// Boundary groups by ascending marker.
    pub groups: Vec<BoundaryGroup>,
}

pub(crate) struct BoundaryGroup {
    pub marker: i32,
    pub name: String,
    pub cells: Vec<usize>,
}

/// A boundary cell's marker: the `marker` array where nonzero, else 1 for a wall and 2 for a far
/// field by `region`; other boundary cells (fronts, marker 0) are not exported.
fn boundary_marker(mesh: &Mesh, cell: usize) -> Option<i32> {
    if let Some(m) = mesh.cell_int(names::MARKER).map(|m| m[cell]) {
        if m != 0 {
            return Some(m);
        }
    }
    match mesh
        .cell_int(names::REGION)
        .and_then(|r| Region::from_code(r[cell]))
    {
        Some(Region::Wall) => Some(1),
        Some(Region::FarField) => Some(2),
        _ => None,
    }
}

/// The group name of `marker`: `boundary_names`, else "wall" (1), "farfield" (2), "marker_<m>".
fn group_name(mesh: &Mesh, marker: i32) -> String {
    match (mesh.boundary_names.get(&marker), marker) {
        (Some(name), _) => name.clone(),
        (None, 1) => "wall".into(),
        (None, 2) => "farfield".into(),
        (None, m) => format!("marker_{m}"),
    }
}

impl SolverMesh {
    pub fn new(mesh: &Mesh) -> Result<SolverMesh, FormatError> {
        mesh.validate()
            .map_err(|e| FormatError::new(format!("cannot write an invalid mesh: {e}")))?;
        let dim = mesh.dimension;
        let regions = mesh.cell_int(names::REGION);
        let mut volume = Vec::new();
        let mut by_marker: std::collections::BTreeMap<i32, Vec<usize>> = Default::default();
        for (i, kind) in mesh.cell_types.iter().enumerate() {
            if kind.dimension() == dim {
                if regions.is_some_and(|r| r[i] == Region::Air.code()) {
                    continue;
                }
                volume.push(i);
            } else if kind.dimension() + 1 == dim {
                if let Some(m) = boundary_marker(mesh, i) {
                    by_marker.entry(m).or_default().push(i);
                }
            }
        }
        if volume.is_empty() {
            crate::bail!(
                "no volume cells to write ({})",
                if dim == 2 {
                    "triangles or quads outside the air mesh"
                } else {
                    "tetras, hexahedra, wedges or pyramids outside the air mesh"
                }
            );
        }
        let mut groups = Vec::new();
        let mut seen = std::collections::BTreeMap::new();
        for (marker, cells) in by_marker {
            let name = group_name(mesh, marker);
            crate::vtk::check_name("boundary name", &name)?;
            if let Some(other) = seen.insert(name.clone(), marker) {
                crate::bail!("boundary name '{name}' is given to markers {other} and {marker}");
            }
            groups.push(BoundaryGroup {
                marker,
                name,
                cells,
            });
        }
        let mut used = vec![false; mesh.point_count()];
        for &c in volume.iter().chain(groups.iter().flat_map(|g| &g.cells)) {
            for &v in mesh.cell(c) {
                used[v] = true;
            }
        }
        let points: Vec<usize> = (0..mesh.point_count()).filter(|&p| used[p]).collect();
        let mut new_index = vec![usize::MAX; mesh.point_count()];
        for (k, &p) in points.iter().enumerate() {
            new_index[p] = k;
        }
        Ok(SolverMesh {
            points,
            new_index,
            volume,
            groups,
        })
    }
}
