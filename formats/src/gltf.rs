//! glTF 2.0 reader (.gltf with data-URI base64 buffers, .glb with its binary chunk): the triangle
//! primitives of the default scene's nodes, node transforms (matrix or TRS) applied, vertices
//! welded by exact position.
//!
//! The `gltf` crate parses and validates the document; accessors are decoded here with every
//! offset checked, so that a malformed file is an error and never a panic.

use crate::walls::{WallBuilder, WALL};
use crate::{FormatError, Mesh};
use base64::Engine;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};
use std::collections::BTreeMap;

type Matrix = [[f64; 4]; 4];

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        crate::bail!("empty file");
    }
    check_glb_header(bytes)?;
    check_position_accessors(bytes)?;
    let document = gltf::Gltf::from_slice(bytes).map_err(|e| FormatError::new(format!("malformed glTF: {}", one_line(&e.to_string()))))?;
    let buffers = load_buffers(&document)?;
    let scene = document.default_scene().or_else(|| document.scenes().next());
    let Some(scene) = scene else { crate::bail!("the glTF file has no scene") };
    // glTF nodes form disjoint trees: refuse shared children, which could make the walk explode.
    let mut parents = vec![0usize; document.nodes().len()];
    for node in document.nodes() {
        for child in node.children() {
            parents[child.index()] += 1;
            if parents[child.index()] > 1 {
                crate::bail!("node {} has more than one parent (glTF nodes form trees)", child.index());
            }
        }
    }
    let mut builder = WallBuilder::new(3);
    let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
    for node in scene.nodes() {
        add_node(&node, &identity, &buffers, &mut builder, 0)?;
    }
    if builder.cell_count() == 0 {
        crate::bail!("the glTF scene holds no triangles");
    }
    builder.finish(&BTreeMap::new())
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// gltf-json 1.4's validation indexes a primitive's POSITION accessor before checking that it
/// exists, so a dangling index panics inside `Gltf::from_slice` (found by fuzzing, docs/RELIABILITY.md): check
/// those indices first on the unvalidated document. A document that does not even parse is left
/// for `from_slice` to report.
fn check_position_accessors(bytes: &[u8]) -> Result<(), FormatError> {
    use gltf::json::{mesh::Semantic as JsonSemantic, validation::Checked};
    let Ok(unchecked) = gltf::Gltf::from_slice_without_validation(bytes) else { return Ok(()) };
    let root = unchecked.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive.attributes.get(&Checked::Valid(JsonSemantic::Positions)) {
                if index.value() >= root.accessors.len() {
                    crate::bail!(
                        "malformed glTF: mesh {m} primitive {p}: POSITION accessor {} does not exist ({} accessors)",
                        index.value(),
                        root.accessors.len()
                    );
                }
            }
        }
    }
    Ok(())
}

/// gltf's own GLB parser subtracts before it checks: make sure the header is sane first.
fn check_glb_header(bytes: &[u8]) -> Result<(), FormatError> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    if bytes.len() < 20 {
        crate::bail!("truncated .glb: {} bytes", bytes.len());
    }
    let word = |at: usize| u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]) as usize;
    if word(4) != 2 {
        crate::bail!(".glb version {}, expected 2", word(4));
    }
    if word(8) < 20 || word(8) > bytes.len() {
        crate::bail!("truncated .glb: the header announces {} bytes, the file has {}", word(8), bytes.len());
    }
    Ok(())
}

fn load_buffers(document: &gltf::Gltf) -> Result<Vec<Vec<u8>>, FormatError> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => match &document.blob {
                Some(blob) => blob.clone(),
                None => crate::bail!("buffer {} refers to a missing binary chunk", buffer.index()),
            },
            gltf::buffer::Source::Uri(uri) => {
                let Some(rest) = uri.strip_prefix("data:") else {
                    crate::bail!("buffer {} is the external file '{}': only embedded (data: URI) buffers are read", buffer.index(), crate::walls::shorten(uri));
                };
                let Some((_, encoded)) = rest.split_once(";base64,") else {
                    crate::bail!("buffer {}: a data URI that is not base64", buffer.index());
                };
                base64::engine::general_purpose::STANDARD
                    .decode(encoded)
                    .map_err(|e| FormatError::new(format!("buffer {}: bad base64 ({e})", buffer.index())))?
            }
        };
        if data.len() < buffer.length() {
            crate::bail!("buffer {} holds {} bytes, {} announced", buffer.index(), data.len(), buffer.length());
        }
        buffers.push(data);
    }
    Ok(buffers)
}

fn multiply(a: &Matrix, b: &Matrix) -> Matrix {
    // Column-major as glTF stores them: m[column][row].
    let mut m = [[0.0; 4]; 4];
    for (c, column) in m.iter_mut().enumerate() {
        for (r, value) in column.iter_mut().enumerate() {
            *value = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

fn add_node(node: &gltf::Node, parent: &Matrix, buffers: &[Vec<u8>], builder: &mut WallBuilder, depth: usize) -> Result<(), FormatError> {
    if depth > 256 {
        crate::bail!("node hierarchy deeper than 256 levels (a cycle?) at node {}", node.index());
    }
    let local = node.transform().matrix().map(|column| column.map(f64::from));
    let world = multiply(parent, &local);
    if let Some(mesh) = node.mesh() {
        for primitive in mesh.primitives() {
            add_primitive(&primitive, &world, buffers, builder, mesh.index())?;
        }
    }
    for child in node.children() {
        add_node(&child, &world, buffers, builder, depth + 1)?;
    }
    Ok(())
}

fn add_primitive(primitive: &gltf::Primitive, world: &Matrix, buffers: &[Vec<u8>], builder: &mut WallBuilder, mesh: usize) -> Result<(), FormatError> {
    let mode = primitive.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(()); // points and lines are no walls
    }
    let Some(positions) = primitive.get(&Semantic::Positions) else {
        crate::bail!("mesh {mesh}: a primitive without POSITION");
    };
    if positions.data_type() != DataType::F32 || positions.dimensions() != Dimensions::Vec3 {
        crate::bail!("mesh {mesh}: POSITION must be float VEC3");
    }
    let raw = accessor_bytes(&positions, buffers, mesh)?;
    let mut vertices = Vec::with_capacity(positions.count());
    for (i, element) in raw.iter().enumerate() {
        let f = |k: usize| f32::from_le_bytes([element[4 * k], element[4 * k + 1], element[4 * k + 2], element[4 * k + 3]]) as f64;
        let p = [f(0), f(1), f(2)];
        let q: [f64; 3] = std::array::from_fn(|r| world[0][r] * p[0] + world[1][r] * p[1] + world[2][r] * p[2] + world[3][r]);
        vertices.push(builder.point(q, || format!("mesh {mesh}: vertex {i}"))?);
    }
    let indices: Vec<usize> = match primitive.indices() {
        None => (0..vertices.len()).collect(),
        Some(accessor) => {
            if accessor.dimensions() != Dimensions::Scalar {
                crate::bail!("mesh {mesh}: indices must be scalars");
            }
            let raw = accessor_bytes(&accessor, buffers, mesh)?;
            let mut out = Vec::with_capacity(raw.len());
            for element in raw {
                let i = match accessor.data_type() {
                    DataType::U8 => element[0] as usize,
                    DataType::U16 => u16::from_le_bytes([element[0], element[1]]) as usize,
                    DataType::U32 => u32::from_le_bytes([element[0], element[1], element[2], element[3]]) as usize,
                    other => crate::bail!("mesh {mesh}: indices of type {other:?}"),
                };
                if i >= vertices.len() {
                    crate::bail!("mesh {mesh}: index {i} out of range ({} vertices)", vertices.len());
                }
                out.push(i);
            }
            out
        }
    };
    let corners: Vec<[usize; 3]> = match mode {
        Mode::Triangles => {
            if indices.len() % 3 != 0 {
                crate::bail!("mesh {mesh}: {} triangle indices, not a multiple of 3", indices.len());
            }
            indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect()
        }
        Mode::TriangleStrip => (2..indices.len())
            .map(|k| if k % 2 == 0 { [indices[k - 2], indices[k - 1], indices[k]] } else { [indices[k - 1], indices[k - 2], indices[k]] })
            .collect(),
        _ => (2..indices.len()).map(|k| [indices[0], indices[k - 1], indices[k]]).collect(),
    };
    for t in corners {
        builder.cell(&t.map(|i| vertices[i]), WALL);
    }
    Ok(())
}

/// The bytes of each element of an accessor, bounds checked against its view and buffer.
fn accessor_bytes<'b>(accessor: &gltf::Accessor, buffers: &'b [Vec<u8>], mesh: usize) -> Result<Vec<&'b [u8]>, FormatError> {
    if accessor.sparse().is_some() {
        crate::bail!("mesh {mesh}: sparse accessors are not supported");
    }
    let Some(view) = accessor.view() else { crate::bail!("mesh {mesh}: accessor {} has no buffer view", accessor.index()) };
    let buffer = buffers.get(view.buffer().index()).ok_or_else(|| FormatError::new("a buffer view refers to a missing buffer"))?;
    let bad = || FormatError::new(format!("mesh {mesh}: accessor {} reaches beyond its buffer", accessor.index()));
    let view_end = view.offset().checked_add(view.length()).ok_or_else(bad)?;
    let data = buffer.get(view.offset()..view_end).ok_or_else(bad)?;
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        crate::bail!("mesh {mesh}: byte stride {stride} smaller than the element ({size} bytes)");
    }
    (0..accessor.count())
        .map(|i| {
            let start = i.checked_mul(stride).and_then(|s| s.checked_add(accessor.offset())).ok_or_else(bad)?;
            data.get(start..start.checked_add(size).ok_or_else(bad)?).ok_or_else(bad)
        })
        .collect()
}
