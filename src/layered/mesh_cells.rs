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
    let mut unused = vec![true; mesh.point_count()];
    for &v in &mesh.connectivity {
        unused[v] = false;
    }
    drop_points(mesh, &unused)
}

/// Drops the points `drop[i]` (no cell may use them) with their array tuples and renumbers the
/// cells; returns old index → new index (None = dropped).
pub fn drop_points(mesh: &mut Mesh, drop: &[bool]) -> Vec<Option<usize>> {
    let kept: Vec<usize> = (0..mesh.point_count()).filter(|&i| !drop[i]).collect();
    let mut map = vec![None; mesh.point_count()];
    for (new, &old) in kept.iter().enumerate() {
        map[old] = Some(new);
    }
    for v in mesh.connectivity.iter_mut() {
        *v = map[*v].expect("a point a cell uses is kept");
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Five points (the last unused), two triangles and a line, with an int and a 2-component float
    /// cell array and the point arrays `level` and `weight` (2 components).
    fn small_mesh() -> Mesh {
        let mut mesh = Mesh::new(2);
        mesh.points = vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.], [5., 5., 0.]];
        mesh.push_cell(CellType::Triangle, &[0, 1, 2]);
        mesh.push_cell(CellType::Triangle, &[0, 2, 3]);
        mesh.push_cell(CellType::Line, &[3, 0]);
        mesh.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: vec![3, 4, 5] });
        mesh.cell_data.insert("pair".into(), Array::Float { components: 2, values: vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5] });
        mesh.point_data.insert(names::LEVEL.into(), Array::Int { components: 1, values: vec![0, 1, 2, 3, 4] });
        mesh.point_data
            .insert("weight".into(), Array::Float { components: 2, values: (0..10).map(f64::from).collect() });
        mesh.validate().unwrap();
        mesh
    }

    #[test]
    fn a_tagged_cell_extends_every_array_and_creates_the_missing_ones() {
        let mut mesh = small_mesh();
        let tags = CellTags { region: Region::WallLayer, layer: 2, source: 7, marker: 1 };
        push_tagged_cell(&mut mesh, CellType::Triangle, &[1, 2, 3], tags);
        mesh.validate().unwrap();
        assert_eq!(mesh.cell(3), [1, 2, 3]);
        assert_eq!(mesh.cell_int(names::REGION).unwrap(), [3, 4, 5, Region::WallLayer.code()]);
        // created for the cells before: layer and source -1, marker 0
        assert_eq!(mesh.cell_int(names::LAYER).unwrap(), [-1, -1, -1, 2]);
        assert_eq!(mesh.cell_int(names::SOURCE).unwrap(), [-1, -1, -1, 7]);
        assert_eq!(mesh.cell_int(names::MARKER).unwrap(), [0, 0, 0, 1]);
        // any other array gets zeros, one per component
        assert_eq!(mesh.cell_float("pair").unwrap(), [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 0.0, 0.0]);

        let air = CellTags::volume(Region::Air);
        assert_eq!((air.layer, air.source, air.marker), (-1, -1, 0));
    }

    #[test]
    fn retained_cells_keep_their_order_and_their_tuples() {
        let mut mesh = small_mesh();
        retain_cells(&mut mesh, |c| c != 1);
        mesh.validate().unwrap();
        assert_eq!(mesh.cell_types, [CellType::Triangle, CellType::Line]);
        assert_eq!((mesh.cell(0), mesh.cell(1)), (&[0, 1, 2][..], &[3, 0][..]));
        assert_eq!(mesh.cell_int(names::REGION).unwrap(), [3, 5]);
        assert_eq!(mesh.cell_float("pair").unwrap(), [0.0, 0.5, 2.0, 2.5]);
        assert_eq!(mesh.point_count(), 5, "points stay");
    }

    #[test]
    fn dropping_unused_points_renumbers_the_cells_onto_the_same_positions() {
        let mut mesh = small_mesh();
        retain_cells(&mut mesh, |c| c == 0); // points 3 and 4 are now unused
        let before: Vec<[f64; 3]> = mesh.cell(0).iter().map(|&v| mesh.points[v]).collect();
        let map = drop_unused_points(&mut mesh);
        mesh.validate().unwrap();
        assert_eq!(map, [Some(0), Some(1), Some(2), None, None]);
        assert_eq!(mesh.point_count(), 3);
        let after: Vec<[f64; 3]> = mesh.cell(0).iter().map(|&v| mesh.points[v]).collect();
        assert_eq!(before, after);
        assert_eq!(mesh.point_int(names::LEVEL).unwrap(), [0, 1, 2]);
        assert_eq!(mesh.point_float("weight").unwrap(), [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);

        // a second pass changes nothing
        let again = drop_unused_points(&mut mesh);
        assert_eq!(again, [Some(0), Some(1), Some(2)]);
    }

    #[test]
    fn selected_tuples_come_in_the_order_asked() {
        let array = Array::Float { components: 2, values: vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5] };
        assert_eq!(select_tuples(&array, &[2, 0, 2]).as_float().unwrap(), [2.0, 2.5, 0.0, 0.5, 2.0, 2.5]);
        let ints = Array::Int { components: 1, values: vec![7, 8, 9] };
        assert_eq!(select_tuples(&ints, &[]).as_int().unwrap(), [] as [i32; 0]);
    }

    #[test]
    fn a_plain_point_is_outside_every_column() {
        let mut mesh = small_mesh();
        mesh.point_data.insert(names::COLUMN.into(), Array::Int { components: 1, values: vec![0, 1, 2, 3, 4] });
        let p = push_plain_point(&mut mesh, [2.0, 3.0, 0.0]);
        mesh.validate().unwrap();
        assert_eq!((p, mesh.points[p]), (5, [2.0, 3.0, 0.0]));
        assert_eq!(mesh.point_int(names::LEVEL).unwrap()[p], -1);
        assert_eq!(mesh.point_int(names::COLUMN).unwrap()[p], -1);
        assert_eq!(&mesh.point_float("weight").unwrap()[2 * p..], [0.0, 0.0]);
        assert_eq!(xy(&mesh, p), [2.0, 3.0]);
    }

    #[test]
    fn regions_need_the_region_array() {
        let mut mesh = small_mesh();
        assert_eq!(cell_regions(&mesh).unwrap(), [Some(Region::Air), Some(Region::Fill), Some(Region::Wall)]);
        mesh.cell_data.remove(names::REGION);
        assert!(cell_regions(&mesh).unwrap_err().contains("region"));
    }
}
