//! Reader of VTK XML unstructured grids (`.vtu`) as VTK 9, ParaView, pyvista and vtkio write them:
//! ascii, inline binary and appended (raw or base64) data, zlib or none, UInt32/UInt64 headers,
//! dataset-level FieldData. A small pull scanner over the bytes, no DOM: files reach 100 MB.

use super::binary::{self, Layout};
use super::numbers::{self, Numbers, Scalar};
use super::{Grid, RawArray};
use crate::FormatError;

pub fn read(bytes: &[u8]) -> Result<Grid, FormatError> {
    read_inner(bytes).map_err(|e| FormatError::new(format!("VTK XML: {e}")))
}

/// Where a DataArray sits, which decides what it means.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Place {
    Field,
    PointData,
    CellData,
    Points,
    Cells,
}

/// A DataArray element before decoding (its text may refer to appended data).
struct Pending<'a> {
    place: Place,
    attrs: Vec<(&'a str, String)>,
    text: Vec<&'a [u8]>,
}

impl Pending<'_> {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| v.as_str())
    }
    fn name(&self) -> &str {
        self.attr("Name").unwrap_or("")
    }
}

enum Appended<'a> {
    None,
    Raw(&'a [u8]),
    Base64(&'a [u8]),
}

fn read_inner(bytes: &[u8]) -> Result<Grid, FormatError> {
    let mut scanner = Scanner { s: bytes, pos: 0 };
    let mut stack: Vec<&str> = Vec::new();
    let mut layout = Layout {
        little_endian: true,
        header64: false,
        zlib: false,
    };
    let mut seen_root = false;
    let mut pieces = 0;
    let mut number_of_points = 0usize;
    let mut number_of_cells = 0usize;
    let mut arrays: Vec<Pending> = Vec::new();
    let mut current: Option<Pending> = None;
    let mut appended = Appended::None;

    while let Some(event) = scanner.next()? {
        match event {
            Event::Start { name, attrs, empty } => {
                if !seen_root {
                    if name != "VTKFile" {
                        crate::bail!("not a VTK XML file (root element <{name}>)");
                    }
                    seen_root = true;
                    layout = file_layout(&attrs)?;
                } else if stack.is_empty() {
                    crate::bail!("content after </VTKFile>");
                }
                match name {
                    "Piece" if stack.last() == Some(&"UnstructuredGrid") => {
                        pieces += 1;
                        if pieces > 1 {
                            crate::bail!("more than one <Piece>; blmesh reads single-piece files");
                        }
                        number_of_points = count_attr(&attrs, "NumberOfPoints")?;
                        number_of_cells = count_attr(&attrs, "NumberOfCells")?;
                    }
                    "DataArray" if current.is_none() => {
                        let place = match stack.last().copied() {
                            Some("FieldData") => Some(Place::Field),
                            Some("PointData") => Some(Place::PointData),
                            Some("CellData") => Some(Place::CellData),
                            Some("Points") => Some(Place::Points),
                            Some("Cells") => Some(Place::Cells),
                            _ => None,
                        };
                        if let Some(place) = place {
                            let pending = Pending {
                                place,
                                attrs,
                                text: Vec::new(),
                            };
                            if empty {
                                arrays.push(pending);
                            } else {
                                current = Some(pending);
                            }
                        }
                    }
                    "AppendedData" if !empty => {
                        let encoding = attrs
                            .iter()
                            .find(|(k, _)| *k == "encoding")
                            .map(|(_, v)| v.as_str());
                        let data = scanner.appended_data()?;
                        appended = match encoding {
                            Some("raw") => Appended::Raw(data),
                            Some("base64") | None => Appended::Base64(data),
                            Some(other) => crate::bail!("unknown AppendedData encoding '{other}'"),
                        };
                        continue;
                    }
                    _ => {}
                }
                if stack.len() == 1
                    && name != "UnstructuredGrid"
                    && name != "AppendedData"
                    && name != "FieldData"
                {
                    crate::bail!(
                        "the file holds a {name}; blmesh reads UnstructuredGrid (.vtu) files"
                    );
                }
                if !empty {
                    stack.push(name);
                }
            }
            Event::End(name) => {
                match stack.pop() {
                    Some(open) if open == name => {}
                    Some(open) => crate::bail!("</{name}> closes <{open}>"),
                    None => crate::bail!("unexpected </{name}>"),
                }
                if name == "DataArray"
                    && current.is_some()
                    && stack.last().is_some_and(|p| {
                        matches!(
                            *p,
                            "FieldData" | "PointData" | "CellData" | "Points" | "Cells"
                        )
                    })
                {
                    arrays.extend(current.take());
                }
            }
            Event::Text(t) => {
                if !seen_root {
                    crate::bail!("not a VTK XML file (text before the <VTKFile> element)");
                }
                // Only text directly inside the DataArray, not in its <InformationKey> children.
                if let Some(c) = current.as_mut() {
                    if stack.last() == Some(&"DataArray") {
                        c.text.push(t);
                    }
                }
            }
        }
    }
    if !seen_root {
        crate::bail!("empty input, expected a VTK XML file");
    }
    if !stack.is_empty() {
        crate::bail!(
            "the file is truncated (<{}> is not closed)",
            stack.last().copied().unwrap_or("")
        );
    }
    if pieces == 0 {
        crate::bail!("no <Piece> in the unstructured grid");
    }

    let mut grid = Grid::default();
    let mut connectivity = None;
    let mut offsets = None;
    let mut types = None;
    for a in &arrays {
        let name = a.name().to_string();
        let components = count_attr(&a.attrs, "NumberOfComponents")?.max(1);
        // FieldData arrays carry their own NumberOfTuples (ascii ones may omit it).
        let tuples = match a.place {
            Place::Field if a.attr("NumberOfTuples").is_none() => None,
            Place::Field => Some(count_attr(&a.attrs, "NumberOfTuples")?),
            Place::PointData | Place::Points => Some(number_of_points),
            Place::CellData => Some(number_of_cells),
            Place::Cells => None, // sizes of the cell arrays follow from each other, below
        };
        let expected = tuples
            .map(|t| numbers::product(components, t))
            .transpose()?;
        match a.place {
            Place::Points => {
                if components != 3 {
                    crate::bail!("<Points> has {components} components, expected 3");
                }
                grid.points = decode(a, layout, &appended, expected)?.into_f64();
            }
            Place::Cells => match name.as_str() {
                "connectivity" => connectivity = Some(a),
                "offsets" => offsets = Some(a),
                "types" => types = Some(a),
                _ => {}
            },
            Place::Field | Place::PointData | Place::CellData => {
                if a.attr("type") == Some("String") {
                    continue; // string arrays carry nothing of ours
                }
                let values = decode(a, layout, &appended, expected)
                    .map_err(|e| FormatError::new(format!("array '{name}': {e}")))?;
                let raw = RawArray {
                    name,
                    components,
                    values,
                };
                match a.place {
                    Place::Field => grid.field_data.push(raw),
                    Place::PointData => grid.point_data.push(raw),
                    _ => grid.cell_data.push(raw),
                }
            }
        }
    }
    if number_of_points > 0 && grid.points.is_empty() {
        crate::bail!("the piece has {number_of_points} points but no <Points>");
    }
    if number_of_cells > 0 {
        let missing =
            || FormatError::new("<Cells> needs DataArrays connectivity, offsets and types");
        let (connectivity, offsets, types) = (
            connectivity.ok_or_else(missing)?,
            offsets.ok_or_else(missing)?,
            types.ok_or_else(missing)?,
        );
        grid.cell_types =
            decode(types, layout, &appended, Some(number_of_cells))?.into_indices("cell types")?;
        let ends = decode(offsets, layout, &appended, Some(number_of_cells))?
            .into_indices("cell offsets")?;
        let total = ends.last().copied().unwrap_or(0);
        grid.connectivity = decode(connectivity, layout, &appended, Some(total))?
            .into_indices("cell connectivity")?;
        grid.offsets = std::iter::once(0).chain(ends).collect();
    } else {
        grid.offsets = vec![0];
    }
    Ok(grid)
}

fn file_layout(attrs: &[(&str, String)]) -> Result<Layout, FormatError> {
    let get = |k: &str| attrs.iter().find(|(a, _)| *a == k).map(|(_, v)| v.as_str());
    if let Some(t) = get("type") {
        if t != "UnstructuredGrid" {
            crate::bail!("the file holds a {t}; blmesh reads UnstructuredGrid (.vtu) files");
        }
    }
    let little_endian = match get("byte_order") {
        None | Some("LittleEndian") => true,
        Some("BigEndian") => false,
        Some(o) => crate::bail!("unknown byte_order '{o}'"),
    };
    let header64 = match get("header_type") {
        None | Some("UInt32") => false,
        Some("UInt64") => true,
        Some(h) => crate::bail!("unknown header_type '{h}'"),
    };
    let zlib = match get("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(c) => crate::bail!("compressor '{c}' is not supported (write with zlib or none)"),
    };
    Ok(Layout {
        little_endian,
        header64,
        zlib,
    })
}

fn count_attr(attrs: &[(&str, String)], key: &str) -> Result<usize, FormatError> {
    match attrs.iter().find(|(k, _)| *k == key) {
        None => Ok(0),
        Some((_, v)) => v.trim().parse().map_err(|_| {
            FormatError::new(format!("{key}=\"{}\" is not a count", numbers::clip(v)))
        }),
    }
}

/// Decodes one array into `expected` values (when known).
fn decode(
    a: &Pending,
    layout: Layout,
    appended: &Appended,
    expected: Option<usize>,
) -> Result<Numbers, FormatError> {
    let type_name = a.attr("type").unwrap_or("");
    let scalar = Scalar::from_xml_name(type_name).ok_or_else(|| {
        FormatError::new(format!(
            "DataArray '{}' has unsupported type '{type_name}'",
            a.name()
        ))
    })?;
    let text: std::borrow::Cow<[u8]> = match a.text.len() {
        0 => std::borrow::Cow::Borrowed(&[][..]),
        1 => std::borrow::Cow::Borrowed(a.text[0]),
        _ => std::borrow::Cow::Owned(
            a.text
                .iter()
                .flat_map(|t| t.iter().copied().chain([b' ']))
                .collect(),
        ),
    };
    let expected_bytes = |n: usize| {
        n.checked_mul(scalar.size())
            .ok_or_else(|| FormatError::new("array size is out of range"))
    };
    let values = match a.attr("format").unwrap_or("ascii") {
        "ascii" | "ASCII" => numbers::parse_ascii_all(&text, scalar)?,
        "binary" => {
            let n = expected.ok_or_else(|| FormatError::new("binary array of unknown size"))?;
            numbers::from_bytes(
                &binary::decode_inline(&text, layout, expected_bytes(n)?)?,
                scalar,
                layout.little_endian,
            )?
        }
        "appended" => {
            let n = expected.ok_or_else(|| FormatError::new("appended array of unknown size"))?;
            let offset: usize = a
                .attr("offset")
                .and_then(|o| o.trim().parse().ok())
                .ok_or_else(|| {
                    FormatError::new(format!(
                        "appended DataArray '{}' has no valid offset",
                        a.name()
                    ))
                })?;
            let bytes = match appended {
                Appended::None => {
                    crate::bail!("DataArray '{}' refers to missing <AppendedData>", a.name())
                }
                Appended::Raw(data) => {
                    binary::decode_appended_raw(data, offset, layout, expected_bytes(n)?)?
                }
                Appended::Base64(text) => {
                    binary::decode_appended_base64(text, offset, layout, expected_bytes(n)?)?
                }
            };
            numbers::from_bytes(&bytes, scalar, layout.little_endian)?
        }
        f => crate::bail!("DataArray '{}' has unknown format '{f}'", a.name()),
    };
    if let Some(n) = expected {
        if values.len() != n {
            crate::bail!(
                "DataArray '{}' has {} values, expected {n}",
                a.name(),
                values.len()
            );
        }
    }
    Ok(values)
}

enum Event<'a> {
    Start {
        name: &'a str,
        attrs: Vec<(&'a str, String)>,
        empty: bool,
    },
    End(&'a str),
    Text(&'a [u8]),
}

/// A minimal XML pull scanner: elements, attributes, text; skips declarations, comments and
/// processing instructions.
struct Scanner<'a> {
    s: &'a [u8],
    pos: usize,
}

impl<'a> Scanner<'a> {
    fn find(&self, pattern: &[u8]) -> Option<usize> {
        self.s[self.pos..]
            .windows(pattern.len())
            .position(|w| w == pattern)
            .map(|i| self.pos + i)
    }

    fn next(&mut self) -> Result<Option<Event<'a>>, FormatError> {
        loop {
            if self.pos >= self.s.len() {
                return Ok(None);
            }
            if self.s[self.pos] != b'<' {
                let end = self.s[self.pos..]
                    .iter()
                    .position(|&b| b == b'<')
                    .map_or(self.s.len(), |i| self.pos + i);
                let text = &self.s[self.pos..end];
                self.pos = end;
                if text.iter().all(u8::is_ascii_whitespace) {
                    continue;
                }
                return Ok(Some(Event::Text(text)));
            }
            let rest = &self.s[self.pos..];
            if rest.starts_with(b"<?") {
                self.skip_past(b"?>")?;
            } else if rest.starts_with(b"<!--") {
                self.skip_past(b"-->")?;
            } else if rest.starts_with(b"<![CDATA[") {
                let start = self.pos + 9;
                let end = self.find(b"]]>").ok_or_else(truncated)?;
                self.pos = end + 3;
                return Ok(Some(Event::Text(&self.s[start..end])));
            } else if rest.starts_with(b"<!") {
                self.skip_past(b">")?;
            } else if rest.starts_with(b"</") {
                let end = self.find(b">").ok_or_else(truncated)?;
                let name = text_of(&self.s[self.pos + 2..end])?.trim();
                self.pos = end + 1;
                return Ok(Some(Event::End(name)));
            } else {
                return self.start_tag().map(Some);
            }
        }
    }

    fn skip_past(&mut self, pattern: &[u8]) -> Result<(), FormatError> {
        let end = self.find(pattern).ok_or_else(truncated)?;
        self.pos = end + pattern.len();
        Ok(())
    }

    fn start_tag(&mut self) -> Result<Event<'a>, FormatError> {
        let s = self.s;
        let mut i = self.pos + 1;
        let name_start = i;
        while i < s.len() && !s[i].is_ascii_whitespace() && s[i] != b'/' && s[i] != b'>' {
            i += 1;
        }
        let name = text_of(&s[name_start..i])?;
        if name.is_empty() {
            crate::bail!("malformed XML at byte {}", self.pos);
        }
        let mut attrs = Vec::new();
        loop {
            while i < s.len() && s[i].is_ascii_whitespace() {
                i += 1;
            }
            match s.get(i) {
                None => return Err(truncated()),
                Some(b'>') => {
                    self.pos = i + 1;
                    return Ok(Event::Start {
                        name,
                        attrs,
                        empty: false,
                    });
                }
                Some(b'/') if s.get(i + 1) == Some(&b'>') => {
                    self.pos = i + 2;
                    return Ok(Event::Start {
                        name,
                        attrs,
                        empty: true,
                    });
                }
                Some(_) => {
                    let key_start = i;
                    while i < s.len() && s[i] != b'=' && !s[i].is_ascii_whitespace() && s[i] != b'>'
                    {
                        i += 1;
                    }
                    let key = text_of(&s[key_start..i])?;
                    while i < s.len() && s[i].is_ascii_whitespace() {
                        i += 1;
                    }
                    if s.get(i) != Some(&b'=') {
                        crate::bail!("malformed attribute '{}' in <{name}>", numbers::clip(key));
                    }
                    i += 1;
                    while i < s.len() && s[i].is_ascii_whitespace() {
                        i += 1;
                    }
                    let quote = *s.get(i).ok_or_else(truncated)?;
                    if quote != b'"' && quote != b'\'' {
                        crate::bail!("unquoted attribute '{key}' in <{name}>");
                    }
                    let value_start = i + 1;
                    let value_end = s[value_start..]
                        .iter()
                        .position(|&b| b == quote)
                        .ok_or_else(truncated)?
                        + value_start;
                    attrs.push((key, unescape(text_of(&s[value_start..value_end])?)));
                    i = value_end + 1;
                }
            }
        }
    }

    /// The content of `<AppendedData>` after its leading `_`, up to the last `</AppendedData>`;
    /// raw binary may contain any byte, so this is not scanned as XML.
    fn appended_data(&mut self) -> Result<&'a [u8], FormatError> {
        let close = b"</AppendedData>";
        let end = self.s[self.pos..]
            .windows(close.len())
            .rposition(|w| w == close)
            .map(|i| self.pos + i)
            .ok_or_else(truncated)?;
        let mut start = self.pos;
        while start < end && self.s[start].is_ascii_whitespace() {
            start += 1;
        }
        if self.s.get(start) != Some(&b'_') {
            crate::bail!("<AppendedData> does not start with '_'");
        }
        self.pos = end + close.len();
        Ok(&self.s[start + 1..end])
    }
}

fn truncated() -> FormatError {
    FormatError::new("the file is truncated (unterminated XML markup)")
}

fn text_of(b: &[u8]) -> Result<&str, FormatError> {
    std::str::from_utf8(b).map_err(|_| FormatError::new("XML markup is not valid UTF-8"))
}

fn unescape(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}
