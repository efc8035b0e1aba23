//! Editing a [`Mesh`]'s cells and points while keeping every cell and point array aligned with
//! them: appending cells with their array values, dropping cells, dropping unused points.

use crate::formats::{names, Array, CellType, Mesh, Region};

/// Values of the well-known cell arrays for an appended cell; every other array gets 0.
#[derive(Clone, Copy, Debug)]
pub struct CellTags {
    pub region: Region,
    pub layer: i32,
    pub source: i32,
    pub marker: i32,
}

impl CellTags {
    /// A volume cell that is not a layer cell (air, fill): layer and source -1, marker 0.
    pub fn volume(region: Region) -> CellTags {
        CellTags { region, layer: -1, source: -1, marker: 0 }
    }
}

/// Appends a cell and extends every cell array (`region`, `layer`, `source`, `marker` created if
/// missing) with the tags; other arrays get zeros.
pub fn push_tagged_cell(mesh: &mut Mesh, kind: CellType, vertices: &[usize], tags: CellTags) {
    let before = mesh.cell_count();
    for name in [names::REGION, names::LAYER, names::SOURCE, names::MARKER] {
        if !mesh.cell_data.contains_key(name) {
            let fill = if name == names::LAYER || name == names::SOURCE { -1 } else { 0 };
            mesh.cell_data.insert(name.to_string(), Array::Int { components: 1, values: vec![fill; before] });
        }
    }
    mesh.push_cell(kind, vertices);
    for (name, array) in mesh.cell_data.iter_mut() {
        let value = match name.as_str() {
            names::REGION => tags.region.code(),
            names::LAYER => tags.layer,
            names::SOURCE => tags.source,
            names::MARKER => tags.marker,
            _ => 0,
        };
        match array {
            Array::Int { components, values } => values.extend(std::iter::repeat_n(value, *components)),
            Array::Float { components, values } => values.extend(std::iter::repeat_n(0.0, *components)),
        }
    }
}

/// Keeps the cells for which `keep(cell index)` holds, with their array tuples.
pub fn retain_cells(mesh: &mut Mesh, keep: impl Fn(usize) -> bool) {
    let kept: Vec<usize> = (0..mesh.cell_count()).filter(|&i| keep(i)).collect();
    let mut out = Mesh { cell_types: Vec::new(), offsets: vec![0], connectivity: Vec::new(), ..mesh.clone() };
    out.cell_data.clear();
    for &i in &kept {
        out.push_cell(mesh.cell_types[i], mesh.cell(i));
    }
    for (name, array) in &mesh.cell_data {
        out.cell_data.insert(name.clone(), select_tuples(array, &kept));
    }
    *mesh = out;
}

/// Drops points no cell uses and renumbers the cells; returns old index → new index (None = dropped).
pub fn drop_unused_points(mesh: &mut Mesh) -> Vec<Option<usize>> {
    let mut used = vec![false; mesh.point_count()];
    for &v in &mesh.connectivity {
        used[v] = true;
    }
    let kept: Vec<usize> = (0..mesh.point_count()).filter(|&i| used[i]).collect();
    let mut map = vec![None; mesh.point_count()];
    for (new, &old) in kept.iter().enumerate() {
        map[old] = Some(new);
    }
    for v in mesh.connectivity.iter_mut() {
        *v = map[*v].expect("used point is kept");
    }
    mesh.points = kept.iter().map(|&i| mesh.points[i]).collect();
    for array in mesh.point_data.values_mut() {
        *array = select_tuples(array, &kept);
    }
    map
}

/// The tuples of `array` at `indices`, in that order.
pub fn select_tuples(array: &Array, indices: &[usize]) -> Array {
    match array {
        Array::Int { components, values } => Array::Int {
            components: *components,
            values: indices.iter().flat_map(|&i| values[i * components..(i + 1) * components].iter().copied()).collect(),
        },
        Array::Float { components, values } => Array::Float {
            components: *components,
            values: indices.iter().flat_map(|&i| values[i * components..(i + 1) * components].iter().copied()).collect(),
        },
    }
}

/// Appends a point and extends every point array: `column` and `level` get -1, others 0.
pub fn push_plain_point(mesh: &mut Mesh, p: [f64; 3]) -> usize {
    mesh.points.push(p);
    for (name, array) in mesh.point_data.iter_mut() {
        let int_value = if name == names::COLUMN || name == names::LEVEL { -1 } else { 0 };
        match array {
            Array::Int { components, values } => values.extend(std::iter::repeat_n(int_value, *components)),
            Array::Float { components, values } => values.extend(std::iter::repeat_n(0.0, *components)),
        }
    }
    mesh.points.len() - 1
}

/// The regions of a mesh's cells, or an error message naming what is missing.
pub fn cell_regions(mesh: &Mesh) -> Result<Vec<Option<Region>>, String> {
    mesh.regions().ok_or_else(|| "the mesh has no 'region' cell array".to_string())
}

/// xy of point i.
pub fn xy(mesh: &Mesh, i: usize) -> [f64; 2] {
    [mesh.points[i][0], mesh.points[i][1]]
}
