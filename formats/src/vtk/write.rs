//! The FieldData entries of SPEC.md (format version, dimension, parameters, boundary names), and
//! the legacy `.vtk` writer: through vtkio, with the `FIELD FieldData` block that vtkio cannot
//! write spliced in where VTK itself puts it (right after the DATASET line).
//!
//! Output is deterministic: the same `Mesh` gives the same bytes (BTreeMaps fix the array order,
//! zlib is deterministic, no time stamps).

use super::{check_array, check_name, field, FORMAT_VERSION};
use crate::{Array, FormatError, Mesh};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType as VtkCellType, Cells, DataArray, DataSet,
    ElementType, IOBuffer, UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

const TITLE: &str = "blmesh intermediate format";

/// One FieldData entry: an Int32 or Float64 1-tuple.
pub(super) enum Value {
    Int(i32),
    Float(f64),
}

pub fn write_legacy(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let fields = field_entries(mesh)?;
    let vtk = to_vtk(mesh, ByteOrder::BigEndian, Version::new_legacy(4, 2))?;
    let mut out = Vec::new();
    vtk.write_legacy(&mut out)
        .map_err(|e| FormatError::new(format!("VTK legacy: {e}")))?;

    // Binary legacy data is big-endian; each array's bytes follow its header line.
    let mut block = format!("FIELD FieldData {}\n", fields.len()).into_bytes();
    for (name, value) in &fields {
        match value {
            Value::Int(i) => {
                block.extend(format!("{name} 1 1 int\n").bytes());
                block.extend(i.to_be_bytes());
            }
            Value::Float(x) => {
                block.extend(format!("{name} 1 1 double\n").bytes());
                block.extend(x.to_be_bytes());
            }
        }
        block.push(b'\n');
    }
    splice(&mut out, b"DATASET UNSTRUCTURED_GRID\n", &block)?;
    Ok(out)
}

/// Inserts `block` right after the first occurrence of `after` (in vtkio's text header).
fn splice(out: &mut Vec<u8>, after: &[u8], block: &[u8]) -> Result<(), FormatError> {
    let at = out
        .windows(after.len())
        .position(|w| w == after)
        .ok_or_else(|| {
            FormatError::new("vtkio output lacks the dataset header (vtkio version changed?)")
        })?
        + after.len();
    out.splice(at..at, block.iter().copied());
    Ok(())
}

/// The FieldData entries of SPEC.md in a fixed order.
pub(super) fn field_entries(mesh: &Mesh) -> Result<Vec<(String, Value)>, FormatError> {
    if mesh.dimension != 2 && mesh.dimension != 3 {
        crate::bail!("mesh dimension {} (expected 2 or 3)", mesh.dimension);
    }
    let mut fields = vec![
        (field::VERSION.to_string(), Value::Int(FORMAT_VERSION)),
        (
            field::DIMENSION.to_string(),
            Value::Int(mesh.dimension as i32),
        ),
    ];
    for (key, &value) in &mesh.parameters {
        check_name("parameter key", key)?;
        if !value.is_finite() {
            crate::bail!("parameter '{key}' is {value}, not a finite number");
        }
        fields.push((format!("{}{key}", field::PARAMETER), Value::Float(value)));
    }
    let mut seen = std::collections::BTreeSet::new();
    for (&marker, name) in &mesh.boundary_names {
        check_name("boundary name", name)?;
        if !seen.insert(name) {
            crate::bail!("boundary name '{name}' is given to two markers");
        }
        fields.push((format!("{}{name}", field::BOUNDARY), Value::Int(marker)));
    }
    Ok(fields)
}

/// A mesh is written only when it is valid and each array is a whole number of tuples.
pub(super) fn check_mesh(mesh: &Mesh) -> Result<(), FormatError> {
    mesh.validate()
        .map_err(|e| FormatError::new(format!("cannot write an invalid mesh: {e}")))?;
    for (name, array) in &mesh.point_data {
        check_array("point", name, array, mesh.point_count())?;
    }
    for (name, array) in &mesh.cell_data {
        check_array("cell", name, array, mesh.cell_count())?;
    }
    Ok(())
}

fn to_vtk(mesh: &Mesh, byte_order: ByteOrder, version: Version) -> Result<Vtk, FormatError> {
    check_mesh(mesh)?;
    let mut vertices = Vec::with_capacity(mesh.connectivity.len() + mesh.cell_count());
    for (_, cell) in mesh.cells() {
        vertices.push(cell.len() as u32);
        for &v in cell {
            vertices.push(u32::try_from(v).map_err(|_| FormatError::new("more than 2^32 points"))?);
        }
    }
    let cells = Cells {
        cell_verts: VertexNumbers::Legacy {
            num_cells: mesh.cell_count() as u32,
            vertices,
        },
        types: mesh.cell_types.iter().map(|&c| vtk_cell_type(c)).collect(),
    };
    let mut data = Attributes::new();
    for (name, array) in &mesh.point_data {
        data.point.push(attribute(name, array));
    }
    for (name, array) in &mesh.cell_data {
        data.cell.push(attribute(name, array));
    }
    let points: Vec<f64> = mesh.points.iter().flatten().copied().collect();
    Ok(Vtk {
        version,
        title: TITLE.to_string(),
        byte_order,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells,
            data,
        }),
    })
}

fn attribute(name: &str, array: &Array) -> Attribute {
    let buffer = match array {
        Array::Int { values, .. } => IOBuffer::I32(values.clone()),
        Array::Float { values, .. } => IOBuffer::F64(values.clone()),
    };
    Attribute::DataArray(DataArray {
        name: name.to_string(),
        elem: ElementType::Generic(array.components() as u32),
        data: buffer,
    })
}

fn vtk_cell_type(c: crate::CellType) -> VtkCellType {
    use crate::CellType;
    match c {
        CellType::Line => VtkCellType::Line,
        CellType::Triangle => VtkCellType::Triangle,
        CellType::Quad => VtkCellType::Quad,
        CellType::Tetra => VtkCellType::Tetra,
        CellType::Hexahedron => VtkCellType::Hexahedron,
        CellType::Wedge => VtkCellType::Wedge,
        CellType::Pyramid => VtkCellType::Pyramid,
    }
}
