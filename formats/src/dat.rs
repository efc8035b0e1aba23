//! Airfoil coordinate reader (.dat): Selig or Lednicer, one wall loop per file.
//!
//! Selig: an optional title line, then x y from the trailing edge over the upper side to the
//! leading edge and back along the lower side. Lednicer: a title line, a line with the two point
//! counts ("61. 61."), then the upper side from leading to trailing edge and the lower side from
//! leading to trailing edge. Exact consecutive duplicates (the closing point, a repeated leading
//! edge) are merged; a blunt trailing edge is closed with one segment.

use crate::walls::{as_text, parse_finite, WallBuilder, WALL};
use crate::{FormatError, Mesh};
use std::collections::BTreeMap;

pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    let text = as_text(bytes, ".dat")?;
    let lines: Vec<(usize, &str)> =
        text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty()).collect();
    let Some(&(_, first)) = lines.first() else { crate::bail!("empty file") };
    // A title is any first line that is not a pair of numbers.
    let body = if pair(first).is_some() { &lines[..] } else { &lines[1..] };
    let mut rows = Vec::with_capacity(body.len());
    for &(number, line) in body {
        let Some([x, y]) = pair(line) else {
            crate::bail!("line {number}: expected two numbers 'x y', found '{}'", crate::walls::shorten(line));
        };
        let x = parse_finite(x, || format!("line {number}: x"))?;
        let y = parse_finite(y, || format!("line {number}: y"))?;
        rows.push((number, [x, y]));
    }
    let outline = match lednicer_counts(&rows)? {
        Some((upper, lower)) => {
            let (upper, lower) = (&rows[1..1 + upper], &rows[1 + upper..1 + upper + lower]);
            // TE → upper → LE → lower → TE, the Selig order.
            upper.iter().rev().chain(lower.iter()).copied().collect()
        }
        None => rows,
    };
    let mut points: Vec<(usize, [f64; 2])> = Vec::with_capacity(outline.len());
    for (number, p) in outline {
        if points.last().map(|q| q.1) != Some(p) {
            points.push((number, p));
        }
    }
    if points.len() > 1 && points.first().map(|q| q.1) == points.last().map(|q| q.1) {
        points.pop(); // closed outline: the last point repeats the first
    }
    if points.len() < 3 {
        crate::bail!("an airfoil needs at least 3 distinct points, found {}", points.len());
    }
    let mut builder = WallBuilder::new(2);
    let mut vertices = Vec::with_capacity(points.len());
    for &(number, [x, y]) in &points {
        vertices.push(builder.point([x, y, 0.0], || format!("line {number}"))?);
    }
    let n = vertices.len();
    for i in 0..n {
        // The last segment closes the loop: across a blunt trailing edge it is the gap itself.
        builder.cell(&[vertices[i], vertices[(i + 1) % n]], WALL);
    }
    builder.finish(&BTreeMap::new())
}

/// The two whitespace- or comma-separated tokens of a line, if it has exactly two that parse as
/// numbers (NaN included, so that it is reported as such).
fn pair(line: &str) -> Option<[&str; 2]> {
    let mut tokens = line.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty());
    let (x, y) = (tokens.next()?, tokens.next()?);
    if tokens.next().is_some() || x.parse::<f64>().is_err() || y.parse::<f64>().is_err() {
        return None;
    }
    Some([x, y])
}

/// Lednicer: the first row holds two whole counts (≥ 2 each, which no normalised coordinate pair
/// is) that must add up to the rows that follow.
fn lednicer_counts(rows: &[(usize, [f64; 2])]) -> Result<Option<(usize, usize)>, FormatError> {
    let Some(&(line, [a, b])) = rows.first() else { return Ok(None) };
    let whole = |v: f64| v >= 2.0 && v.fract() == 0.0 && v < 1e9;
    if !(whole(a) && whole(b)) {
        return Ok(None);
    }
    let (upper, lower) = (a as usize, b as usize);
    if upper + lower != rows.len() - 1 {
        crate::bail!(
            "line {line}: Lednicer counts {upper} + {lower} do not match the {} coordinate lines that follow",
            rows.len() - 1
        );
    }
    Ok(Some((upper, lower)))
}
