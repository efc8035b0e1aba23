//! The intermediate format: VTK XML `.vtu` and legacy `.vtk` (SPEC.md, "Encoding").
//!
//! Legacy writing goes through vtkio 0.7.0-rc2 (`write`), with the dataset-level FieldData that
//! carries the format version, the dimension, the parameters and the boundary names spliced in,
//! since vtkio cannot write it. XML writing is our own (`xml_write`: vtkio's is ~10× slower and
//! mis-blocks arrays of a multiple of 32 KiB). Reading is our own (`xml_read`, `legacy_read`): vtkio 0.7 drops FieldData,
//! cannot read appended data (ParaView's default), silently skips arrays it fails to decode, panics
//! on some malformed binary payloads, and its legacy parser knows neither `vtktypeint64` arrays nor
//! the dataset-level FIELD block that VTK 9 and pyvista write.

mod binary;
mod legacy_read;
mod numbers;
mod write;
mod xml_read;
mod xml_write;

use crate::{Array, CellType, FormatError, Mesh};
use numbers::Numbers;

pub use write::write_legacy;
pub use xml_write::write_xml;

/// Version of the blmesh conventions on top of VTK (SPEC.md); stored as `blmesh_format_version`.
pub const FORMAT_VERSION: i32 = 1;

/// FieldData array names (SPEC.md, "Parameters" and "Boundary names").
pub(crate) mod field {
    pub const VERSION: &str = "blmesh_format_version";
    pub const DIMENSION: &str = "blmesh_dimension";
    /// Prefix of one Float64 1-tuple per parameter: `blmesh_parameter:<key>`.
    pub const PARAMETER: &str = "blmesh_parameter:";
    /// Prefix of one Int32 1-tuple per boundary name: `blmesh_boundary:<name>` = marker.
    pub const BOUNDARY: &str = "blmesh_boundary:";
}

pub fn read_xml(bytes: &[u8]) -> Result<Mesh, FormatError> {
    xml_read::read(bytes)
        .and_then(|grid| {
            grid_to_mesh(grid)
                .and_then(check_names)
                .map_err(|e| FormatError::new(format!("VTK XML: {e}")))
        })
        .map_err(one_line)
}

pub fn read_legacy(bytes: &[u8]) -> Result<Mesh, FormatError> {
    legacy_read::read(bytes)
        .and_then(|grid| {
            grid_to_mesh(grid)
                .and_then(check_names)
                .map_err(|e| FormatError::new(format!("VTK legacy: {e}")))
        })
        .map_err(one_line)
}

/// Error messages quote pieces of the input: keep them on one short line.
fn one_line(e: FormatError) -> FormatError {
    let mut line: String =
        e.0.chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect();
    if line.chars().count() > 300 {
        line = format!("{}...", line.chars().take(300).collect::<String>());
    }
    FormatError(line)
}

/// Refuses on reading what the writers refuse (a key or array name with a space, an empty name, a
/// boundary name given to two markers, a non-finite parameter), so that a file a stage accepts is
/// one it can also write (docs/RELIABILITY.md, fuzzing).
fn check_names(mesh: Mesh) -> Result<Mesh, FormatError> {
    for (key, value) in &mesh.parameters {
        check_name("parameter key", key)?;
        if !value.is_finite() {
            crate::bail!("parameter '{key}' is {value}, not a finite number");
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for name in mesh.boundary_names.values() {
        check_name("boundary name", name)?;
        if !seen.insert(name) {
            crate::bail!("boundary name '{name}' is given to two markers");
        }
    }
    for name in mesh.point_data.keys() {
        check_name("point array name", name)?;
    }
    for name in mesh.cell_data.keys() {
        check_name("cell array name", name)?;
    }
    Ok(mesh)
}

/// A named array as read: values and components per tuple.
pub(crate) struct RawArray {
    pub name: String,
    pub components: usize,
    pub values: Numbers,
}

/// What both readers produce before blmesh's conventions are applied.
#[derive(Default)]
pub(crate) struct Grid {
    /// x y z per point.
    pub points: Vec<f64>,
    /// VTK cell type ids.
    pub cell_types: Vec<usize>,
    /// Start of each cell in `connectivity`, plus the end: len = cells + 1.
    pub offsets: Vec<usize>,
    pub connectivity: Vec<usize>,
    pub point_data: Vec<RawArray>,
    pub cell_data: Vec<RawArray>,
    pub field_data: Vec<RawArray>,
}

/// VTK's name of a cell type id, for error messages.
fn vtk_cell_name(id: usize) -> String {
    let name = match id {
        1 => "vertex",
        2 => "poly-vertex",
        3 => "line",
        4 => "poly-line",
        5 => "triangle",
        6 => "triangle strip",
        7 => "polygon",
        8 => "pixel",
        9 => "quad",
        10 => "tetra",
        11 => "voxel",
        12 => "hexahedron",
        13 => "wedge",
        14 => "pyramid",
        15 => "pentagonal prism",
        16 => "hexagonal prism",
        21..=34 => "quadratic cell",
        42 => "polyhedron",
        60..=81 => "higher-order cell",
        _ => "unknown type",
    };
    format!("VTK type {id} ({name})")
}

fn grid_to_mesh(grid: Grid) -> Result<Mesh, FormatError> {
    let Grid {
        points,
        cell_types,
        offsets,
        connectivity,
        point_data,
        cell_data,
        field_data,
    } = grid;
    if points.len() % 3 != 0 {
        crate::bail!("point coordinates are not a multiple of 3");
    }
    let mut mesh = Mesh::new(0);
    mesh.points = points.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    if offsets.len() != cell_types.len() + 1 || offsets[0] != 0 {
        crate::bail!(
            "{} cell types for {} cell offsets",
            cell_types.len(),
            offsets.len().saturating_sub(1)
        );
    }
    if offsets.windows(2).any(|w| w[1] < w[0]) || offsets.last() != Some(&connectivity.len()) {
        crate::bail!(
            "cell offsets do not match the connectivity ({} entries)",
            connectivity.len()
        );
    }
    mesh.cell_types = Vec::with_capacity(cell_types.len());
    for (i, &id) in cell_types.iter().enumerate() {
        let kind = u8::try_from(id)
            .ok()
            .and_then(CellType::from_vtk_id)
            .ok_or_else(|| {
                FormatError::new(format!(
                "cell {i} is a {}; blmesh reads only line, triangle, quad, tetra, hexahedron, wedge and pyramid cells",
                vtk_cell_name(id)
            ))
            })?;
        let n = offsets[i + 1] - offsets[i];
        if n != kind.vertex_count() {
            crate::bail!("cell {i} ({}) has {n} vertices", kind.name());
        }
        mesh.cell_types.push(kind);
    }
    mesh.offsets = offsets;
    mesh.connectivity = connectivity;
    for a in point_data {
        let array = a.values.into_array(&a.name, a.components)?;
        mesh.point_data.insert(a.name, array);
    }
    for a in cell_data {
        let array = a.values.into_array(&a.name, a.components)?;
        mesh.cell_data.insert(a.name, array);
    }
    let mut dimension = None;
    for a in field_data {
        apply_field_array(&mut mesh, &mut dimension, a)?;
    }
    mesh.dimension = match dimension {
        Some(d) => d,
        None => infer_dimension(&mesh),
    };
    mesh.validate().map_err(FormatError::new)?;
    Ok(mesh)
}

/// Interprets one FieldData array by the conventions of SPEC.md; foreign arrays are ignored.
fn apply_field_array(
    mesh: &mut Mesh,
    dimension: &mut Option<usize>,
    a: RawArray,
) -> Result<(), FormatError> {
    let is_ours = a.name == field::VERSION
        || a.name == field::DIMENSION
        || a.name.starts_with(field::PARAMETER)
        || a.name.starts_with(field::BOUNDARY);
    if !is_ours {
        return Ok(());
    }
    if a.values.len() != 1 {
        crate::bail!(
            "field array '{}' has {} values, expected 1",
            a.name,
            a.values.len()
        );
    }
    let value = a.values.into_f64()[0];
    let as_int = || -> Result<i32, FormatError> {
        // The whole i32 range: a marker i32::MIN is written, so it must read back.
        if value.fract() == 0.0 && value >= i32::MIN as f64 && value <= i32::MAX as f64 {
            Ok(value as i32)
        } else {
            Err(FormatError::new(format!(
                "field array '{}' = {value} is not an integer",
                a.name
            )))
        }
    };
    if a.name == field::VERSION {
        let v = as_int()?;
        if v > FORMAT_VERSION || v < 1 {
            crate::bail!(
                "blmesh format version {v}; this blmesh reads versions 1 to {FORMAT_VERSION}"
            );
        }
    } else if a.name == field::DIMENSION {
        match as_int()? {
            d @ (2 | 3) => *dimension = Some(d as usize),
            d => crate::bail!("{} = {d}, expected 2 or 3", field::DIMENSION),
        }
    } else if let Some(key) = a.name.strip_prefix(field::PARAMETER) {
        mesh.parameters.insert(key.to_string(), value);
    } else if let Some(name) = a.name.strip_prefix(field::BOUNDARY) {
        let marker = as_int()?;
        if let Some(old) = mesh.boundary_names.insert(marker, name.to_string()) {
            crate::bail!("boundary marker {marker} is named both '{old}' and '{name}'");
        }
    }
    Ok(())
}

/// A file without `blmesh_dimension` (written by other tools): 3 if it has a volume cell or leaves
/// the plane z = 0, else 2.
fn infer_dimension(mesh: &Mesh) -> usize {
    let volume = mesh.cell_types.iter().any(|c| c.dimension() == 3);
    let flat = mesh.points.iter().all(|p| p[2] == 0.0);
    if volume || !flat {
        3
    } else {
        2
    }
}

/// Characters allowed in parameter keys, array names and boundary names: they must survive XML
/// attributes, legacy name tokens, Gmsh's quoted physical names and SU2's MARKER_TAG.
pub(crate) fn check_name(what: &str, name: &str) -> Result<(), FormatError> {
    let ok = !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_graphic() && !b"<>&\"'%=".contains(&b));
    if ok {
        Ok(())
    } else {
        Err(FormatError::new(format!(
            "{what} '{name}' must be non-empty ASCII without spaces or any of < > & \" ' % ="
        )))
    }
}

/// Checks an array before it is written: a whole number of tuples, at least one component.
pub(crate) fn check_array(
    kind: &str,
    name: &str,
    array: &Array,
    tuples: usize,
) -> Result<(), FormatError> {
    check_name(&format!("{kind} array name"), name)?;
    let components = array.components();
    let values = match array {
        Array::Int { values, .. } => values.len(),
        Array::Float { values, .. } => values.len(),
    };
    if components == 0 || values != components * tuples {
        crate::bail!("{kind} array '{name}' has {values} values, expected {tuples} × {components}");
    }
    Ok(())
}
