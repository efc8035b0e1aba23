//! Writer of VTK XML unstructured grids (`.vtu`, SPEC.md "Encoding"): inline binary arrays, each
//! zlib-compressed in 32 KiB blocks with a UInt64 header, base64-encoded as VTK does (header and
//! payload as two base64 streams), FieldData in ascii.
//!
//! Not through vtkio: its XML writer took 10.6 s for a 1M-quad mesh (quick-xml serialisation and
//! per-value zlib writes) where this one takes 1.2–1.6 s (`measure_a_million_cells` in
//! formats/tests/roundtrip.rs), and it writes an extra empty block when an array is a multiple of
//! the block size.

use super::write::{field_entries, Value};
use crate::{Array, FormatError, Mesh};
use base64::engine::general_purpose::STANDARD as BASE64;
use base64::Engine as _;
use std::io::Write as _;

/// zlib level: 1 writes ~5× faster than 6 for 3–7% more bytes (1M quads: 1.7 s / 18.2 MB vs
/// 8.8 s / 17.0 MB on a loaded 2-core machine).
const ZLIB_LEVEL: u32 = 1;
/// Uncompressed bytes per zlib block, as VTK and ParaView write.
const BLOCK: usize = 32768;

pub fn write_xml(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let fields = field_entries(mesh)?;
    super::write::check_mesh(mesh)?;
    let mut s = String::with_capacity(64 + 16 * mesh.connectivity.len());
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n");
    s.push_str("  <UnstructuredGrid>\n    <FieldData>\n");
    for (name, value) in &fields {
        let (kind, text) = match value {
            Value::Int(i) => ("Int32", i.to_string()),
            // `{:e}` is Rust's shortest representation that reads back to the same f64.
            Value::Float(x) => ("Float64", format!("{x:e}")),
        };
        s.push_str(&format!(
            "      <DataArray type=\"{kind}\" Name=\"{name}\" NumberOfTuples=\"1\" format=\"ascii\">{text}</DataArray>\n"
        ));
    }
    s.push_str("    </FieldData>\n");
    s.push_str(&format!(
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
        mesh.point_count(),
        mesh.cell_count()
    ));
    for (tag, arrays) in [
        ("PointData", &mesh.point_data),
        ("CellData", &mesh.cell_data),
    ] {
        s.push_str(&format!("      <{tag}>\n"));
        for (name, array) in arrays {
            let (kind, bytes) = match array {
                Array::Int { values, .. } => ("Int32", le_bytes(values, |v| v.to_le_bytes())),
                Array::Float { values, .. } => ("Float64", le_bytes(values, |v| v.to_le_bytes())),
            };
            data_array(&mut s, kind, name, array.components(), &bytes)?;
        }
        s.push_str(&format!("      </{tag}>\n"));
    }
    s.push_str("      <Points>\n");
    let coords: Vec<f64> = mesh.points.iter().flatten().copied().collect();
    data_array(
        &mut s,
        "Float64",
        "Points",
        3,
        &le_bytes(&coords, |v| v.to_le_bytes()),
    )?;
    s.push_str("      </Points>\n      <Cells>\n");
    data_array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        &le_bytes(&mesh.connectivity, |&v| (v as i64).to_le_bytes()),
    )?;
    data_array(
        &mut s,
        "Int64",
        "offsets",
        1,
        &le_bytes(&mesh.offsets[1..], |&v| (v as i64).to_le_bytes()),
    )?;
    let types: Vec<u8> = mesh.cell_types.iter().map(|c| c.vtk_id()).collect();
    data_array(&mut s, "UInt8", "types", 1, &types)?;
    s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    Ok(s.into_bytes())
}

/// Compresses each block on its own (as the format requires); large arrays use every core, in
/// contiguous runs of blocks, so the output does not depend on the thread count.
fn compress_blocks(blocks: &[&[u8]]) -> Result<Vec<Vec<u8>>, FormatError> {
    let compress = |block: &[u8]| {
        let mut e = flate2::write::ZlibEncoder::new(
            Vec::with_capacity(block.len() / 2),
            flate2::Compression::new(ZLIB_LEVEL),
        );
        e.write_all(block)
            .and_then(|_| e.finish())
            .map_err(|e| FormatError::new(format!("zlib: {e}")))
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(blocks.len() / 8)
        .max(1);
    if threads == 1 {
        return blocks.iter().map(|b| compress(b)).collect();
    }
    let run = blocks.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let handles: Vec<_> = blocks
            .chunks(run)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|b| compress(b))
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .collect();
        let mut out = Vec::with_capacity(blocks.len());
        for h in handles {
            out.extend(
                h.join()
                    .map_err(|_| FormatError::new("zlib worker thread failed"))??,
            );
        }
        Ok(out)
    })
}

fn le_bytes<T, const N: usize>(values: &[T], f: impl Fn(&T) -> [u8; N]) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * N);
    for v in values {
        out.extend_from_slice(&f(v));
    }
    out
}

/// One `<DataArray format="binary">`: header [nb][nu][np][nc_1..nc_nb] (UInt64 LE) and the zlib
/// blocks, each base64-encoded on its own.
fn data_array(
    s: &mut String,
    kind: &str,
    name: &str,
    components: usize,
    bytes: &[u8],
) -> Result<(), FormatError> {
    let blocks: Vec<&[u8]> = bytes.chunks(BLOCK).collect();
    let last = if bytes.len() % BLOCK == 0 {
        0
    } else {
        bytes.len() % BLOCK
    };
    let mut header = Vec::with_capacity(8 * (3 + blocks.len()));
    header.extend((blocks.len() as u64).to_le_bytes());
    header.extend((BLOCK as u64).to_le_bytes());
    header.extend((last as u64).to_le_bytes());
    let mut compressed = Vec::with_capacity(bytes.len() / 2);
    for c in compress_blocks(&blocks)? {
        header.extend((c.len() as u64).to_le_bytes());
        compressed.extend_from_slice(&c);
    }
    let components = if components == 1 {
        String::new()
    } else {
        format!(" NumberOfComponents=\"{components}\"")
    };
    s.push_str(&format!("        <DataArray type=\"{kind}\" Name=\"{name}\"{components} format=\"binary\">\n          "));
    BASE64.encode_string(&header, s);
    BASE64.encode_string(&compressed, s);
    s.push_str("\n        </DataArray>\n");
    Ok(())
}
