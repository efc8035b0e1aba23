//! Wavefront OBJ reader (tobj): faces triangulated, positions welded by exact position across
//! objects. Materials, normals, texture coordinates, points and lines are ignored.

use crate::walls::{as_text, WallBuilder, WALL};
use crate::{FormatError, Mesh};
use std::collections::BTreeMap;

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let text = as_text(bytes, ".obj")?;
    // `..Default::default()` keeps this compiling should a tobj feature add fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        // Separate position indices: a shared corner stays one vertex (single_index would split
        // it by normal / texture coordinate).
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| FormatError::new(format!("malformed OBJ: {e}")))?;
    let mut builder = WallBuilder::new(3);
    for model in &models {
        let mesh = &model.mesh;
        if mesh.positions.len() % 3 != 0 || mesh.indices.len() % 3 != 0 {
            crate::bail!("malformed OBJ object '{}'", model.name);
        }
        let mut vertices = Vec::with_capacity(mesh.positions.len() / 3);
        for (i, p) in mesh.positions.chunks(3).enumerate() {
            let q = [p[0] as f64, p[1] as f64, p[2] as f64];
            vertices.push(builder.point(q, || format!("vertex {} of object '{}'", i + 1, model.name))?);
        }
        for tri in mesh.indices.chunks(3) {
            let mut corner = [0usize; 3];
            for (k, &i) in tri.iter().enumerate() {
                corner[k] = *vertices
                    .get(i as usize)
                    .ok_or_else(|| FormatError::new(format!("face refers to vertex {}, out of range", i as u64 + 1)))?;
            }
            builder.cell(&corner, WALL);
        }
    }
    builder.finish(&BTreeMap::new())
}
