//! STL reader, ASCII and binary; vertices welded by exact position.
//!
//! A binary file may start with "solid" too, so the binary layout is recognised by its size
//! (80-byte header, triangle count, 50 bytes per triangle) before the text is tried.

use crate::walls::{as_text, parse_finite, shorten, WallBuilder, WALL};
use crate::{FormatError, Mesh};
use std::collections::BTreeMap;

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        crate::bail!("empty file");
    }
    if let Some(count) = binary_count(bytes) {
        if bytes.len() as u64 == 84 + 50 * count {
            return read_binary(bytes, count as usize);
        }
    }
    let looks_ascii = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes).trim_ascii_start().starts_with(b"solid");
    if looks_ascii && std::str::from_utf8(bytes).is_ok() {
        return read_ascii(as_text(bytes, ".stl")?);
    }
    match binary_count(bytes) {
        Some(count) => crate::bail!(
            "binary STL: the header announces {count} triangles ({} bytes) but the file has {} bytes",
            84 + 50 * count,
            bytes.len()
        ),
        None => crate::bail!("not an STL file: too short for binary STL and not ASCII 'solid ...'"),
    }
}

fn binary_count(bytes: &[u8]) -> Option<u64> {
    let count = bytes.get(80..84)?;
    Some(u32::from_le_bytes([count[0], count[1], count[2], count[3]]) as u64)
}

fn read_binary(bytes: &[u8], count: usize) -> Result<Mesh, FormatError> {
    let mut builder = WallBuilder::new(3);
    for t in 0..count {
        let record = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let mut vertices = [0usize; 3];
        for (k, vertex) in vertices.iter_mut().enumerate() {
            let at = 12 + 12 * k; // after the facet normal
            let mut p = [0.0; 3];
            for (c, value) in p.iter_mut().enumerate() {
                let b = &record[at + 4 * c..at + 4 * c + 4];
                *value = f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64;
            }
            *vertex = builder.point(p, || format!("triangle {t}"))?;
        }
        builder.cell(&vertices, WALL);
    }
    builder.finish(&BTreeMap::new())
}

fn read_ascii(text: &str) -> Result<Mesh, FormatError> {
    let mut builder = WallBuilder::new(3);
    let mut facet: Vec<usize> = Vec::new();
    let mut in_loop = false;
    let mut facets = 0usize;
    let mut open_solid = false;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
    let mut last_line = 0;
    for (number, line) in &mut lines {
        last_line = number;
        let mut words = line.split_whitespace();
        let keyword = words.next().unwrap_or("");
        match keyword {
            "solid" => open_solid = true,
            "endsolid" => open_solid = false,
            "facet" => {
                if in_loop {
                    crate::bail!("line {number}: 'facet' inside an open 'outer loop'");
                }
            }
            "outer" => {
                in_loop = true;
                facet.clear();
            }
            "vertex" => {
                if !in_loop {
                    crate::bail!("line {number}: 'vertex' outside 'outer loop'");
                }
                let coords: Vec<&str> = words.collect();
                if coords.len() != 3 {
                    crate::bail!("line {number}: 'vertex' with {} coordinates", coords.len());
                }
                let mut p = [0.0; 3];
                for (c, token) in coords.iter().enumerate() {
                    p[c] = parse_finite(token, || format!("line {number}: vertex coordinate"))?;
                }
                facet.push(builder.point(p, || format!("line {number}: vertex"))?);
            }
            "endloop" => {
                if !in_loop {
                    crate::bail!("line {number}: 'endloop' without 'outer loop'");
                }
                if facet.len() < 3 {
                    crate::bail!("line {number}: a facet with {} vertices", facet.len());
                }
                // Polygonal facets (some exporters) become a fan.
                for k in 1..facet.len() - 1 {
                    builder.cell(&[facet[0], facet[k], facet[k + 1]], WALL);
                }
                in_loop = false;
                facets += 1;
            }
            "endfacet" => {}
            other => crate::bail!("line {number}: unexpected '{}' in an ASCII STL", shorten(other)),
        }
    }
    if in_loop {
        crate::bail!("truncated file: the facet open at the end (line {last_line}) has no 'endloop'");
    }
    if open_solid {
        crate::bail!("truncated file: no 'endsolid' after line {last_line}");
    }
    if facets == 0 {
        crate::bail!("no facets in the ASCII STL");
    }
    builder.finish(&BTreeMap::new())
}
