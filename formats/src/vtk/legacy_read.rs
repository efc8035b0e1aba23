//! Reader of legacy VTK files (`.vtk`, "VTK File Formats", simple legacy formats): versions 2.0 to
//! 5.1 (the OFFSETS/CONNECTIVITY cells of 5.x included), ascii and big-endian binary,
//! UNSTRUCTURED_GRID and POLYDATA (lines, triangles and quads), dataset-level FIELD data, every
//! attribute kind VTK writes (SCALARS, VECTORS, NORMALS, TEXTURE_COORDINATES, TENSORS, FIELD...),
//! METADATA blocks skipped.

use super::numbers::{self, Numbers, Scalar};
use super::{Grid, RawArray};
use crate::FormatError;

pub fn read(bytes: &[u8]) -> Result<Grid, FormatError> {
    let mut c = Cursor {
        s: bytes,
        pos: 0,
        binary: false,
    };
    read_inner(&mut c).map_err(|e| match c.line_number() {
        Some(n) => FormatError::new(format!("VTK legacy, line {n}: {e}")),
        None => FormatError::new(format!("VTK legacy: {e}")),
    })
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Dataset,
    PointData,
    CellData,
}

fn read_inner(c: &mut Cursor) -> Result<Grid, FormatError> {
    if c.s.iter().all(u8::is_ascii_whitespace) {
        crate::bail!("empty input, expected a legacy VTK file");
    }
    let first = c.line().unwrap_or("");
    if !first
        .to_ascii_lowercase()
        .starts_with("# vtk datafile version")
    {
        crate::bail!("not a legacy VTK file (the first line must be '# vtk DataFile Version x.y')");
    }
    let _title = c
        .line()
        .ok_or_else(|| FormatError::new("missing title line"))?;
    match c.line().map(|l| l.trim().to_ascii_uppercase()) {
        Some(t) if t == "ASCII" => c.binary = false,
        Some(t) if t == "BINARY" => c.binary = true,
        _ => crate::bail!("the third line must be ASCII or BINARY"),
    }

    let mut grid = Grid::default();
    let mut section = Section::Dataset;
    let mut dataset = None;
    let mut point_count = None;
    // POLYDATA: lines and polygons are separate lists; cells are lines first, then polygons.
    let mut poly_lines: Option<(Vec<usize>, Vec<usize>)> = None;
    let mut poly_polys: Option<(Vec<usize>, Vec<usize>)> = None;
    let mut cells: Option<(Vec<usize>, Vec<usize>)> = None;
    let mut cell_types: Option<Vec<usize>> = None;
    let mut section_size = 0usize;

    while let Some(line) = c.header_line() {
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        let keyword = words[0].to_ascii_uppercase();
        let word = |i: usize| -> Result<&str, FormatError> {
            words.get(i).copied().ok_or_else(|| {
                FormatError::new(format!("'{}' line is incomplete", numbers::clip(line)))
            })
        };
        let count = |i: usize| -> Result<usize, FormatError> {
            let w = word(i)?;
            w.parse()
                .map_err(|_| FormatError::new(format!("'{}' is not a count", numbers::clip(w))))
        };
        let scalar = |i: usize| -> Result<Scalar, FormatError> {
            let w = word(i)?;
            Scalar::from_legacy_name(w).ok_or_else(|| {
                FormatError::new(format!("unsupported data type '{}'", numbers::clip(w)))
            })
        };
        match keyword.as_str() {
            "DATASET" => {
                let kind = word(1)?.to_ascii_uppercase();
                if kind != "UNSTRUCTURED_GRID" && kind != "POLYDATA" {
                    crate::bail!("DATASET {kind} is not supported; blmesh reads UNSTRUCTURED_GRID and POLYDATA");
                }
                dataset = Some(kind);
            }
            "METADATA" => c.skip_metadata(),
            "FIELD" => {
                let arrays = count(2)?;
                let mut done = 0;
                while done < arrays {
                    let Some(header) = c.header_line() else {
                        crate::bail!("FIELD block is truncated")
                    };
                    let w: Vec<&str> = header.split_ascii_whitespace().collect();
                    if w[0].eq_ignore_ascii_case("METADATA") {
                        c.skip_metadata(); // belongs to the previous array
                        continue;
                    }
                    done += 1;
                    if w[0].eq_ignore_ascii_case("NULL_ARRAY") {
                        continue;
                    }
                    if w.len() < 4 {
                        crate::bail!(
                            "FIELD array line '{}' needs name, components, tuples and type",
                            numbers::clip(header)
                        );
                    }
                    let name = decode_name(w[0]);
                    let parse = |s: &str| {
                        s.parse::<usize>().map_err(|_| {
                            FormatError::new(format!("'{}' is not a count", numbers::clip(s)))
                        })
                    };
                    let (components, tuples) = (parse(w[1])?.max(1), parse(w[2])?);
                    if w[3].eq_ignore_ascii_case("string")
                        || w[3].eq_ignore_ascii_case("utf8_string")
                    {
                        c.skip_strings(numbers::product(components, tuples)?)?;
                        continue; // string arrays carry nothing of ours
                    }
                    let ty = Scalar::from_legacy_name(w[3]).ok_or_else(|| {
                        FormatError::new(format!(
                            "FIELD array '{name}' has unsupported type '{}'",
                            numbers::clip(w[3])
                        ))
                    })?;
                    let values = c.values(ty, numbers::product(components, tuples)?)?;
                    let raw = RawArray {
                        name,
                        components,
                        values,
                    };
                    match section {
                        Section::Dataset => grid.field_data.push(raw),
                        _ => push_attribute(&mut grid, section, section_size, raw)?,
                    }
                }
            }
            "POINTS" => {
                let n = count(1)?;
                grid.points = c.values(scalar(2)?, numbers::product(3, n)?)?.into_f64();
                point_count = Some(n);
            }
            "CELLS" => cells = Some(read_cells(c, count(1)?, count(2)?)?),
            "CELL_TYPES" => {
                let n = count(1)?;
                // Cell types are ints in either encoding.
                cell_types = Some(c.values(Scalar::Int32, n)?.into_indices("cell types")?);
            }
            "LINES" => poly_lines = Some(read_cells(c, count(1)?, count(2)?)?),
            "POLYGONS" => poly_polys = Some(read_cells(c, count(1)?, count(2)?)?),
            "VERTICES" | "TRIANGLE_STRIPS" => {
                crate::bail!("POLYDATA {keyword} are not supported (only lines and polygons)")
            }
            "POINT_DATA" => {
                section = Section::PointData;
                section_size = count(1)?;
            }
            "CELL_DATA" => {
                section = Section::CellData;
                section_size = count(1)?;
            }
            "SCALARS"
            | "VECTORS"
            | "NORMALS"
            | "TEXTURE_COORDINATES"
            | "TENSORS"
            | "TENSORS6"
            | "GLOBAL_IDS"
            | "PEDIGREE_IDS"
            | "COLOR_SCALARS"
            | "LOOKUP_TABLE" => {
                if section == Section::Dataset {
                    crate::bail!("{keyword} before POINT_DATA or CELL_DATA");
                }
                let name = decode_name(word(1)?);
                let (components, ty) = match keyword.as_str() {
                    "SCALARS" => {
                        let components = match words.get(3) {
                            Some(w) => w.parse().map_err(|_| {
                                FormatError::new(format!(
                                    "'{}' is not a component count",
                                    numbers::clip(w)
                                ))
                            })?,
                            None => 1,
                        };
                        let ty = scalar(2)?;
                        // "LOOKUP_TABLE name" follows SCALARS (optional in some writers).
                        c.skip_line_starting_with("LOOKUP_TABLE");
                        (components, ty)
                    }
                    "VECTORS" | "NORMALS" => (3, scalar(2)?),
                    "TEXTURE_COORDINATES" => (count(2)?, scalar(3)?),
                    "TENSORS" => (9, scalar(2)?),
                    "TENSORS6" => (6, scalar(2)?),
                    "GLOBAL_IDS" | "PEDIGREE_IDS" => (1, scalar(2)?),
                    "COLOR_SCALARS" => (
                        count(2)?,
                        if c.binary {
                            Scalar::UInt8
                        } else {
                            Scalar::Float32
                        },
                    ),
                    _ => {
                        // LOOKUP_TABLE name size: colour table, 4 values per entry; not ours.
                        let n = count(2)?;
                        c.values(
                            if c.binary {
                                Scalar::UInt8
                            } else {
                                Scalar::Float32
                            },
                            numbers::product(4, n)?,
                        )?;
                        continue;
                    }
                };
                if components == 0 {
                    crate::bail!("array '{name}' has 0 components");
                }
                let values = c.values(ty, numbers::product(components, section_size)?)?;
                push_attribute(
                    &mut grid,
                    section,
                    section_size,
                    RawArray {
                        name,
                        components,
                        values,
                    },
                )?;
            }
            _ => crate::bail!("unexpected '{}'", numbers::clip(line)),
        }
    }

    if dataset.is_none() {
        crate::bail!("no DATASET (the file is empty or truncated)");
    }
    let n_points = point_count.ok_or_else(|| FormatError::new("no POINTS section"))?;
    if dataset.as_deref() == Some("POLYDATA") {
        let mut offsets = vec![0];
        let mut connectivity = Vec::new();
        for (kind, list) in [("lines", poly_lines), ("polygons", poly_polys)] {
            let Some((starts, conn)) = list else { continue };
            for w in starts.windows(2) {
                let n = w[1] - w[0];
                grid.cell_types.push(match (kind, n) {
                    ("lines", 2) => 3,
                    ("polygons", 3) => 5,
                    ("polygons", 4) => 9,
                    _ => crate::bail!("POLYDATA {kind} with {n} vertices are not supported"),
                });
                connectivity.extend_from_slice(&conn[w[0]..w[1]]);
                offsets.push(connectivity.len());
            }
        }
        grid.offsets = offsets;
        grid.connectivity = connectivity;
    } else {
        let (offsets, connectivity) = cells.unwrap_or((vec![0], Vec::new()));
        let types = cell_types.unwrap_or_default();
        if types.len() + 1 != offsets.len() {
            crate::bail!("{} CELL_TYPES for {} CELLS", types.len(), offsets.len() - 1);
        }
        grid.offsets = offsets;
        grid.connectivity = connectivity;
        grid.cell_types = types;
    }
    let cell_count = grid.cell_types.len();
    for a in &grid.cell_data {
        if a.values.len() != a.components * cell_count {
            crate::bail!(
                "CELL_DATA array '{}' does not match the {} cells",
                a.name,
                cell_count
            );
        }
    }
    for a in &grid.point_data {
        if a.values.len() != a.components * n_points {
            crate::bail!(
                "POINT_DATA array '{}' does not match the {} points",
                a.name,
                n_points
            );
        }
    }
    Ok(grid)
}

fn push_attribute(
    grid: &mut Grid,
    section: Section,
    size: usize,
    raw: RawArray,
) -> Result<(), FormatError> {
    if raw.values.len() != raw.components * size {
        crate::bail!(
            "array '{}' has {} values for {} tuples of {}",
            raw.name,
            raw.values.len(),
            size,
            raw.components
        );
    }
    match section {
        Section::PointData => grid.point_data.push(raw),
        _ => grid.cell_data.push(raw),
    }
    Ok(())
}

/// Reads a cell list `n size`: the classic `count v0 v1 ...` list, or (version 5) OFFSETS and
/// CONNECTIVITY arrays. Returns (offsets with a leading 0, connectivity).
fn read_cells(
    c: &mut Cursor,
    n: usize,
    size: usize,
) -> Result<(Vec<usize>, Vec<usize>), FormatError> {
    let save = c.pos;
    if let Some(line) = c.header_line() {
        let w: Vec<&str> = line.split_ascii_whitespace().collect();
        if w[0].eq_ignore_ascii_case("OFFSETS") {
            let ty = w
                .get(1)
                .and_then(|t| Scalar::from_legacy_name(t))
                .unwrap_or(Scalar::Int64);
            let offsets = c.values(ty, n)?.into_indices("OFFSETS")?;
            let Some(line) = c.header_line() else {
                crate::bail!("CONNECTIVITY is missing")
            };
            let w: Vec<&str> = line.split_ascii_whitespace().collect();
            if !w[0].eq_ignore_ascii_case("CONNECTIVITY") {
                crate::bail!("expected CONNECTIVITY after OFFSETS");
            }
            let ty = w
                .get(1)
                .and_then(|t| Scalar::from_legacy_name(t))
                .unwrap_or(Scalar::Int64);
            let connectivity = c.values(ty, size)?.into_indices("CONNECTIVITY")?;
            let monotone = offsets.windows(2).all(|w| w[0] <= w[1]);
            if !monotone
                || offsets.first().is_some_and(|&o| o != 0)
                || offsets.last().is_some_and(|&o| o != size)
                || offsets.is_empty() && size != 0
            {
                crate::bail!("OFFSETS do not match CONNECTIVITY");
            }
            let offsets = if offsets.is_empty() { vec![0] } else { offsets };
            return Ok((offsets, connectivity));
        }
    }
    c.pos = save;
    let list = c.values(Scalar::Int32, size)?.into_indices("CELLS")?;
    let mut offsets = Vec::with_capacity(n.min(list.len()) + 1);
    offsets.push(0);
    let mut connectivity = Vec::with_capacity(list.len().saturating_sub(n));
    let mut i = 0;
    for cell in 0..n {
        let k = *list
            .get(i)
            .ok_or_else(|| FormatError::new(format!("CELLS list ends at cell {cell} of {n}")))?;
        let vertices = list
            .get(i + 1..i + 1 + k)
            .ok_or_else(|| FormatError::new(format!("CELLS list ends inside cell {cell}")))?;
        connectivity.extend_from_slice(vertices);
        offsets.push(connectivity.len());
        i += 1 + k;
    }
    if i != list.len() {
        crate::bail!("CELLS size {size} does not match its {n} cells");
    }
    Ok((offsets, connectivity))
}

/// VTK's legacy writer encodes special characters of names as %XX.
fn decode_name(name: &str) -> String {
    if !name.contains('%') {
        return name.to_string();
    }
    let b = name.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(v) = hex {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

struct Cursor<'a> {
    s: &'a [u8],
    pos: usize,
    binary: bool,
}

impl<'a> Cursor<'a> {
    /// The line number of the current position (1-based), for errors.
    fn line_number(&self) -> Option<usize> {
        let upto = &self.s[..self.pos.min(self.s.len())];
        if self.binary {
            return None; // binary payloads make line numbers meaningless
        }
        Some(upto.iter().filter(|&&b| b == b'\n').count() + 1)
    }

    /// The next line (without its line ending), or None at the end.
    fn line(&mut self) -> Option<&'a str> {
        if self.pos >= self.s.len() {
            return None;
        }
        let rest = &self.s[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += (end + 1).min(rest.len());
        let line = &rest[..end];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        Some(std::str::from_utf8(line).unwrap_or("\u{fffd}"))
    }

    /// The next non-blank line.
    fn header_line(&mut self) -> Option<&'a str> {
        loop {
            let l = self.line()?;
            if !l.trim().is_empty() {
                return Some(l.trim());
            }
        }
    }

    /// Skips the next line if it starts with `word` (case-insensitive).
    fn skip_line_starting_with(&mut self, word: &str) {
        let save = self.pos;
        match self.header_line() {
            Some(l) if l.to_ascii_uppercase().starts_with(word) => {}
            _ => self.pos = save,
        }
    }

    /// Skips `count` strings of a string array: one %-encoded string per line in ascii; in binary
    /// each is prefixed by its length, whose top two bits say how wide the prefix is (VTK's
    /// vtkDataWriter: 11 → 6-bit length in 1 byte, 10 → 14 bits in 2, 01 → 30 bits in 4, 00 → 8).
    fn skip_strings(&mut self, count: usize) -> Result<(), FormatError> {
        let truncated = || FormatError::new("string array is truncated");
        for _ in 0..count {
            if !self.binary {
                self.line().ok_or_else(truncated)?;
                continue;
            }
            let b = *self.s.get(self.pos).ok_or_else(truncated)?;
            let width = match b >> 6 {
                3 => 1,
                2 => 2,
                1 => 4,
                _ => 8,
            };
            let prefix = self
                .s
                .get(self.pos..self.pos + width)
                .ok_or_else(truncated)?;
            let mut len = (b & 0x3f) as u64;
            for &x in &prefix[1..] {
                len = (len << 8) | x as u64;
            }
            if width == 8 {
                len = u64::from_be_bytes(prefix.try_into().expect("8 bytes"));
            }
            let end = usize::try_from(len)
                .ok()
                .and_then(|l| (self.pos + width).checked_add(l))
                .filter(|&e| e <= self.s.len())
                .ok_or_else(truncated)?;
            self.pos = end;
        }
        Ok(())
    }

    /// Skips a METADATA block: lines up to an empty line.
    fn skip_metadata(&mut self) {
        while let Some(l) = self.line() {
            if l.trim().is_empty() {
                break;
            }
        }
    }

    /// `count` values of type `ty`: ascii tokens, or big-endian bytes right after the header line.
    fn values(&mut self, ty: Scalar, count: usize) -> Result<Numbers, FormatError> {
        if self.binary {
            let n = count
                .checked_mul(ty.size())
                .ok_or_else(|| FormatError::new("array size is out of range"))?;
            let bytes = self
                .s
                .get(self.pos..self.pos.saturating_add(n))
                .ok_or_else(|| {
                    FormatError::new(format!(
                        "binary data is truncated (expected {count} values)"
                    ))
                })?;
            self.pos += n;
            return numbers::from_bytes(bytes, ty, false);
        }
        let s = self.s;
        let mut pos = self.pos;
        let values = {
            let mut tokens = std::iter::from_fn(|| {
                while pos < s.len() && s[pos].is_ascii_whitespace() {
                    pos += 1;
                }
                if pos >= s.len() {
                    return None;
                }
                let start = pos;
                while pos < s.len() && !s[pos].is_ascii_whitespace() {
                    pos += 1;
                }
                Some(&s[start..pos])
            });
            numbers::parse_ascii(&mut tokens, ty, count)
        };
        self.pos = pos;
        values
    }
}
