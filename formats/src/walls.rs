//! Building a wall input: boundary cells (lines in 2D, triangles in 3D) with `region`, `marker` and
//! `source`, vertices welded by exact position, every coordinate checked to be finite.
//!
//! Every reader of walls ends with a [`WallBuilder`], so all of them hand over the same layout
//! (SPEC.md §2): cell arrays `region` (5 wall, 7 far field, 8 other named boundary), `marker`
//! (1 wall, 2 far field, others as the input numbers them) and `source` (the cell's own index).

use crate::{names, Array, CellType, FormatError, Mesh, Region};
use std::collections::{BTreeMap, HashMap};

/// Marker of a wall boundary (gets layers).
pub const WALL: i32 = 1;
/// Marker of the far-field boundary.
pub const FAR_FIELD: i32 = 2;

/// The region a boundary cell with this marker belongs to.
pub fn region_of_marker(marker: i32) -> Region {
    match marker {
        WALL => Region::Wall,
        FAR_FIELD => Region::FarField,
        _ => Region::Boundary,
    }
}

/// The name a marker gets when the input names none: 1 "wall", 2 "farfield", k "boundary_k".
pub fn default_marker_name(marker: i32) -> String {
    match marker {
        WALL => "wall".to_string(),
        FAR_FIELD => "farfield".to_string(),
        k => format!("boundary_{k}"),
    }
}

/// Bit pattern of a coordinate for exact welding: -0.0 and 0.0 are one position.
fn weld_key(p: [f64; 3]) -> [u64; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// Collects points (welded by exact position) and boundary cells, then makes the [`Mesh`].
pub struct WallBuilder {
    dimension: usize,
    kind: CellType,
    points: Vec<[f64; 3]>,
    index_of: HashMap<[u64; 3], usize>,
    connectivity: Vec<usize>,
    markers: Vec<i32>,
}

impl WallBuilder {
    /// A 2D builder (line cells, z = 0) or a 3D one (triangle cells).
    pub fn new(dimension: usize) -> WallBuilder {
        let kind = if dimension == 2 { CellType::Line } else { CellType::Triangle };
        WallBuilder {
            dimension,
            kind,
            points: Vec::new(),
            index_of: HashMap::new(),
            connectivity: Vec::new(),
            markers: Vec::new(),
        }
    }

    /// Adds a point (or finds the one at exactly this position) and returns its index.
    /// `what` names the point in the error message when a coordinate is NaN or infinite.
    pub fn point(&mut self, mut p: [f64; 3], what: impl FnOnce() -> String) -> Result<usize, FormatError> {
        if !p.iter().all(|c| c.is_finite()) {
            crate::bail!("{} has a non-finite coordinate ({}, {}, {})", what(), p[0], p[1], p[2]);
        }
        if self.dimension == 2 {
            p[2] = 0.0;
        }
        let key = weld_key(p);
        if let Some(&i) = self.index_of.get(&key) {
            return Ok(i);
        }
        self.points.push(p);
        self.index_of.insert(key, self.points.len() - 1);
        Ok(self.points.len() - 1)
    }

    /// Adds a boundary cell on points returned by [`WallBuilder::point`]. A cell whose vertices
    /// were welded together (exact duplicate positions) is dropped silently and `false` returned.
    pub fn cell(&mut self, vertices: &[usize], marker: i32) -> bool {
        debug_assert_eq!(vertices.len(), self.kind.vertex_count());
        let collapsed = (0..vertices.len()).any(|i| vertices[i + 1..].contains(&vertices[i]));
        if collapsed {
            return false;
        }
        self.connectivity.extend_from_slice(vertices);
        self.markers.push(marker);
        true
    }

    pub fn point_position(&self, i: usize) -> [f64; 3] {
        self.points[i]
    }

    pub fn cell_count(&self) -> usize {
        self.markers.len()
    }

    /// The mesh, with `boundary_names` for every marker used (`names` overrides the defaults).
    /// Fails on an input with no cell at all.
    pub fn finish(self, names: &BTreeMap<i32, String>) -> Result<Mesh, FormatError> {
        if self.markers.is_empty() {
            crate::bail!("no {} in the input", if self.dimension == 2 { "boundary segment" } else { "triangle" });
        }
        let mut mesh = Mesh::new(self.dimension);
        mesh.points = self.points;
        for cell in self.connectivity.chunks(self.kind.vertex_count()) {
            mesh.push_cell(self.kind, cell);
        }
        set_boundary_arrays(&mut mesh, &self.markers);
        for &m in &self.markers {
            let name = names.get(&m).cloned().unwrap_or_else(|| default_marker_name(m));
            mesh.boundary_names.insert(m, name);
        }
        Ok(mesh)
    }
}

/// Sets `region` from `markers`, `marker` itself and `source` = own index on every cell.
pub fn set_boundary_arrays(mesh: &mut Mesh, markers: &[i32]) {
    let regions = markers.iter().map(|&m| region_of_marker(m).code()).collect();
    let sources = (0..markers.len() as i32).collect();
    mesh.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: regions });
    mesh.cell_data.insert(names::MARKER.into(), Array::Int { components: 1, values: markers.to_vec() });
    mesh.cell_data.insert(names::SOURCE.into(), Array::Int { components: 1, values: sources });
}

/// Parses a number of a text format, refusing NaN and infinities.
pub fn parse_finite(token: &str, what: impl FnOnce() -> String) -> Result<f64, FormatError> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => crate::bail!("{} is not finite ('{token}')", what()),
        Err(_) => crate::bail!("{}: '{}' is not a number", what(), shorten(token)),
    }
}

/// A token cut to a length fit for a one-line message.
pub fn shorten(token: &str) -> String {
    let cut: String = token.chars().take(24).filter(|c| !c.is_control()).collect();
    if cut.len() < token.len() {
        format!("{cut}...")
    } else {
        cut
    }
}

/// The input as UTF-8 text, or an error saying it is binary.
pub fn as_text<'a>(bytes: &'a [u8], format: &str) -> Result<&'a str, FormatError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        crate::bail!("empty file");
    }
    match std::str::from_utf8(bytes) {
        Ok(text) if !text.contains('\0') => Ok(text.trim_start_matches('\u{feff}')),
        _ => crate::bail!("not a text {format} file (binary data)"),
    }
}
