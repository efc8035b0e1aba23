//! VRML 1.0 reader: the boundary loops of a triangulated 2D domain (as Pointwise exports it:
//! `Coordinate3 { point [ x y z, ... ] }` and `IndexedFaceSet { coordIndex [ a, b, c, -1, ... ] }`).
//!
//! The walls are the edges used by exactly one face; the loop of largest |area| is the far field
//! (marker 2), every other loop a wall (marker 1). Faces index the latest `Coordinate3`.

use crate::loops;
use crate::walls::{as_text, parse_finite, shorten, WallBuilder, FAR_FIELD, WALL};
use crate::{FormatError, Mesh};
use std::collections::{BTreeMap, HashMap};

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let text = as_text(bytes, ".wrl")?;
    if !text.trim_start_matches('\u{feff}').trim_start().starts_with("#VRML V1.0") {
        crate::bail!("not a VRML 1.0 file (it must start with '#VRML V1.0 ascii')");
    }
    let scene = parse(text)?;
    boundary(&scene)
}

struct Scene {
    points: Vec<[f64; 3]>,
    /// Faces as point indices into `points`.
    faces: Vec<Vec<usize>>,
}

#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

fn tokenize(text: &str) -> Vec<Token<'_>> {
    let mut tokens = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line_no = number + 1;
        let content = line.split('#').next().unwrap_or("");
        let mut start = None;
        for (i, c) in content.char_indices() {
            let is_separator = c.is_whitespace() || c == ',';
            let is_bracket = matches!(c, '{' | '}' | '[' | ']');
            if is_separator || is_bracket {
                if let Some(s) = start.take() {
                    tokens.push(Token { text: &content[s..i], line: line_no });
                }
                if is_bracket {
                    tokens.push(Token { text: &content[i..i + 1], line: line_no });
                }
            } else if start.is_none() {
                start = Some(i);
            }
        }
        if let Some(s) = start {
            tokens.push(Token { text: &content[s..], line: line_no });
        }
    }
    tokens
}

struct Parser<'a> {
    tokens: Vec<Token<'a>>,
    at: usize,
}

impl<'a> Parser<'a> {
    fn next(&mut self, expecting: &str) -> Result<Token<'a>, FormatError> {
        match self.tokens.get(self.at) {
            Some(&t) => {
                self.at += 1;
                Ok(t)
            }
            None => crate::bail!("truncated file: end of file while expecting {expecting}"),
        }
    }
    fn peek(&self) -> Option<&'a str> {
        self.tokens.get(self.at).map(|t| t.text)
    }
    fn expect(&mut self, text: &str) -> Result<Token<'a>, FormatError> {
        let t = self.next(&format!("'{text}'"))?;
        if t.text != text {
            crate::bail!("line {}: expected '{text}', found '{}'", t.line, shorten(t.text));
        }
        Ok(t)
    }
    /// The values of a field: `[ v, v, ... ]` or a single value of `arity` tokens.
    fn values(&mut self, field: &str, arity: usize) -> Result<Vec<Token<'a>>, FormatError> {
        if self.peek() != Some("[") {
            return (0..arity).map(|_| self.next(&format!("a value of '{field}'"))).collect();
        }
        let open = self.expect("[")?;
        let mut values = Vec::new();
        loop {
            let t = self.next(&format!("']' closing '{field} [' of line {}", open.line))?;
            match t.text {
                "]" => return Ok(values),
                "[" | "{" | "}" => crate::bail!("line {}: unexpected '{}' in '{field}' (opened on line {})", t.line, t.text, open.line),
                _ => values.push(t),
            }
        }
    }
    /// Skips a field value or a whole node body, brackets balanced.
    fn skip_value(&mut self) -> Result<(), FormatError> {
        let first = self.next("a value")?;
        let closing = match first.text {
            "[" => "]",
            "{" => "}",
            _ => {
                if self.peek() == Some("{") {
                    return self.skip_value(); // a nested node: Name { ... }
                }
                return Ok(());
            }
        };
        let mut depth = 1usize;
        while depth > 0 {
            let t = self.next(&format!("'{closing}' closing '{}' of line {}", first.text, first.line))?;
            match t.text {
                "[" | "{" => depth += 1,
                "]" | "}" => depth -= 1,
                _ => {}
            }
        }
        Ok(())
    }
}

fn parse(text: &str) -> Result<Scene, FormatError> {
    let mut p = Parser { tokens: tokenize(text), at: 0 };
    let mut scene = Scene { points: Vec::new(), faces: Vec::new() };
    // Points of the latest Coordinate3: scene.points[base..base + count].
    let (mut base, mut count) = (0usize, 0usize);
    let mut depth: Vec<Token> = Vec::new();
    while let Some(word) = p.peek() {
        let t = p.next("a node")?;
        match word {
            "{" | "[" => depth.push(t),
            "}" | "]" => {
                let Some(open) = depth.pop() else { crate::bail!("line {}: unbalanced '{}'", t.line, t.text) };
                if (open.text == "{") != (t.text == "}") {
                    crate::bail!("line {}: '{}' closes '{}' of line {}", t.line, t.text, open.text, open.line);
                }
            }
            "Coordinate3" => {
                p.expect("{")?;
                base = scene.points.len();
                while p.peek() != Some("}") {
                    let field = p.next("'}' closing Coordinate3")?;
                    if matches!(field.text, "[" | "]" | "{") {
                        crate::bail!("line {}: unexpected '{}' in Coordinate3", field.line, field.text);
                    }
                    if field.text != "point" {
                        p.skip_value()?;
                        continue;
                    }
                    let values = p.values("point", 3)?;
                    if values.len() % 3 != 0 {
                        crate::bail!("line {}: {} point coordinates, not a multiple of 3", field.line, values.len());
                    }
                    for xyz in values.chunks(3) {
                        let mut q = [0.0; 3];
                        for (k, v) in xyz.iter().enumerate() {
                            q[k] = parse_finite(v.text, || format!("line {}: point coordinate", v.line))?;
                        }
                        scene.points.push(q);
                    }
                }
                p.expect("}")?;
                count = scene.points.len() - base;
            }
            "IndexedFaceSet" => {
                p.expect("{")?;
                while p.peek() != Some("}") {
                    let field = p.next("'}' closing IndexedFaceSet")?;
                    if matches!(field.text, "[" | "]" | "{") {
                        crate::bail!("line {}: unexpected '{}' in IndexedFaceSet", field.line, field.text);
                    }
                    if field.text != "coordIndex" {
                        p.skip_value()?;
                        continue;
                    }
                    let mut face = Vec::new();
                    for v in p.values("coordIndex", 1)? {
                        let index: i64 = v.text.parse().map_err(|_| FormatError::new(format!("line {}: '{}' is not a vertex index", v.line, shorten(v.text))))?;
                        if index == -1 {
                            scene.add_face(std::mem::take(&mut face), v.line)?;
                        } else if index < 0 || index as usize >= count {
                            crate::bail!("line {}: vertex index {index} out of range (the coordinates hold {count} points)", v.line);
                        } else {
                            face.push(base + index as usize);
                        }
                    }
                    if !face.is_empty() {
                        scene.add_face(face, field.line)?;
                    }
                }
                p.expect("}")?;
            }
            _ => {}
        }
    }
    if let Some(open) = depth.last() {
        crate::bail!("truncated file: '{}' of line {} is never closed", open.text, open.line);
    }
    Ok(scene)
}

impl Scene {
    fn add_face(&mut self, face: Vec<usize>, line: usize) -> Result<(), FormatError> {
        if face.len() < 3 {
            crate::bail!("line {line}: a face with {} vertices", face.len());
        }
        if (0..face.len()).any(|i| face[i + 1..].contains(&face[i])) {
            crate::bail!("line {line}: a face repeats a vertex");
        }
        self.faces.push(face);
        Ok(())
    }
}

/// The edges used by one face, their loops and markers.
fn boundary(scene: &Scene) -> Result<Mesh, FormatError> {
    if scene.faces.is_empty() {
        crate::bail!("no faces (IndexedFaceSet coordIndex) in the file");
    }
    let mut uses: HashMap<(usize, usize), (usize, [usize; 2])> = HashMap::new();
    let mut order = Vec::new();
    for face in &scene.faces {
        for i in 0..face.len() {
            let (a, b) = (face[i], face[(i + 1) % face.len()]);
            let entry = uses.entry((a.min(b), a.max(b))).or_insert_with(|| {
                order.push((a.min(b), a.max(b)));
                (0, [a, b])
            });
            entry.0 += 1;
            if entry.0 > 2 {
                let p = scene.points[a];
                crate::bail!("non-manifold domain: an edge at ({}, {}) is shared by more than two faces", p[0], p[1]);
            }
        }
    }
    let extent = scene.points.iter().flat_map(|p| [p[0].abs(), p[1].abs()]).fold(0.0, f64::max);
    if let Some(p) = scene.points.iter().find(|p| p[2].abs() > 1e-6 * extent.max(1e-300)) {
        crate::bail!("not a planar domain: a point has z = {} (a 2D domain keeps z = 0)", p[2]);
    }
    let mut builder = WallBuilder::new(2);
    let mut segments = Vec::new();
    for key in order {
        let (n, [a, b]) = uses[&key];
        if n == 1 {
            let what = || "a point".to_string();
            let sa = builder.point(scene.points[a], what)?;
            let sb = builder.point(scene.points[b], what)?;
            if sa != sb {
                segments.push([sa, sb]);
            }
        }
    }
    if segments.is_empty() {
        crate::bail!("the domain has no boundary edge");
    }
    let points: Vec<[f64; 3]> = (0..=segments.iter().flatten().copied().max().unwrap_or(0)).map(|i| builder.point_position(i)).collect();
    let loops = loops::group(&points, &segments)?;
    let far_field = (0..loops.len())
        .max_by(|&i, &j| loops[i].doubled_area(&points).abs().total_cmp(&loops[j].doubled_area(&points).abs()))
        .unwrap_or(0);
    for (l, lp) in loops.iter().enumerate() {
        let marker = if l == far_field { FAR_FIELD } else { WALL };
        for i in 0..lp.vertices.len() {
            builder.cell(&[lp.vertices[i], lp.vertices[(i + 1) % lp.vertices.len()]], marker);
        }
    }
    builder.finish(&BTreeMap::new())
}
