//! Text files of Hang Si's TetGen 1.5 (https://wias-berlin.de/software/tetgen/1.5/doc/manual/,
//! chapter 5 "File formats"): the `.smesh` piecewise linear complex (node section inline, facets
//! with boundary markers, holes, regions), the `.mtr` sizes, and the `.node` / `.ele` results.
//!
//! Text only, every index 0-based (TetGen is run with `-z`, so its output counts from 0 too):
//! which facets to give it and what to do with the tetrahedra is decided in
//! `blmesh::mesher::tetgen`. Coordinates are written as the shortest decimal that reads back to
//! the same f64; TetGen writes `%.17g`, so points round-trip exactly both ways.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// A region point of the `.smesh`: the tetrahedra of the subdomain holding `point` get
/// `attribute` (TetGen `-A`) and, with `max_volume`, a volume bound (TetGen `-a` without a number).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetgenRegion {
    pub point: [f64; 3],
    pub attribute: i32,
    pub max_volume: Option<f64>,
}

fn not_finite(what: &str, index: usize) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("{what} {index} has a non-finite coordinate"))
}

fn xyz(s: &mut String, p: [f64; 3]) {
    let _ = write!(s, " {:?} {:?} {:?}", p[0], p[1], p[2]);
}

/// Writes the `.smesh` of a piecewise linear complex: `points` (node section inline, 0-based),
/// `facets` (polygons as 0-based point indices, one polygon per facet) with `facet_markers` (one
/// per facet), hole points and region points. Refuses non-finite coordinates, out-of-range
/// indices, facets with fewer than 3 corners and a marker count that differs from the facets'.
pub fn write_smesh(
    path: &Path,
    points: &[[f64; 3]],
    facets: &[Vec<usize>],
    facet_markers: &[i32],
    holes: &[[f64; 3]],
    regions: &[TetgenRegion],
) -> io::Result<()> {
    let invalid = |m: String| io::Error::new(io::ErrorKind::InvalidInput, m);
    if facet_markers.len() != facets.len() {
        return Err(invalid(format!("{} facet markers for {} facets", facet_markers.len(), facets.len())));
    }
    let mut s = String::with_capacity(64 * (points.len() + facets.len()));
    let _ = writeln!(s, "# part 1: nodes (0-based)\n{} 3 0 0", points.len());
    for (i, p) in points.iter().enumerate() {
        if !p.iter().all(|x| x.is_finite()) {
            return Err(not_finite("point", i));
        }
        let _ = write!(s, "{i}");
        xyz(&mut s, *p);
        s.push('\n');
    }
    let _ = writeln!(s, "# part 2: facets with boundary markers\n{} 1", facets.len());
    for (f, (facet, marker)) in facets.iter().zip(facet_markers).enumerate() {
        if facet.len() < 3 {
            return Err(invalid(format!("facet {f} has {} corners", facet.len())));
        }
        let _ = write!(s, "{}", facet.len());
        for &v in facet {
            if v >= points.len() {
                return Err(invalid(format!("facet {f} uses point {v} of {}", points.len())));
            }
            let _ = write!(s, " {v}");
        }
        let _ = writeln!(s, " {marker}");
    }
    let _ = writeln!(s, "# part 3: holes\n{}", holes.len());
    for (i, h) in holes.iter().enumerate() {
        if !h.iter().all(|x| x.is_finite()) {
            return Err(not_finite("hole", i));
        }
        let _ = write!(s, "{i}");
        xyz(&mut s, *h);
        s.push('\n');
    }
    let _ = writeln!(s, "# part 4: regions (point, attribute, maximum volume or -1)\n{}", regions.len());
    for (i, r) in regions.iter().enumerate() {
        if !r.point.iter().all(|x| x.is_finite()) || r.max_volume.is_some_and(|v| !v.is_finite()) {
            return Err(not_finite("region", i));
        }
        let _ = write!(s, "{i}");
        xyz(&mut s, r.point);
        let _ = writeln!(s, " {} {:?}", r.attribute, r.max_volume.unwrap_or(-1.0));
    }
    std::fs::write(path, s)
}

/// Writes the `.mtr` for TetGen's `-m`: one target edge length per point of the `.smesh`.
pub fn write_mtr(path: &Path, sizes: &[f64]) -> io::Result<()> {
    let mut s = String::with_capacity(24 * sizes.len() + 16);
    let _ = writeln!(s, "{} 1", sizes.len());
    for (i, h) in sizes.iter().enumerate() {
        if !(h.is_finite() && *h > 0.0) {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("size {i} is {h}, not a positive number")));
        }
        let _ = writeln!(s, "{h:?}");
    }
    std::fs::write(path, s)
}

/// Non-empty, non-comment lines split into fields, with their 1-based line numbers.
fn records(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(n, line)| {
        let line = line.split('#').next().unwrap_or("");
        let fields: Vec<&str> = line.split_whitespace().collect();
        (!fields.is_empty()).then_some((n + 1, fields))
    })
}

/// Field `k` of a record, parsed, or "FILE line N: expected WHAT".
fn field<T: std::str::FromStr>(fields: &[&str], k: usize, file: &str, line: usize, what: &str) -> Result<T, String> {
    fields.get(k).and_then(|f| f.parse().ok()).ok_or_else(|| format!("{file} line {line}: expected {what}"))
}

fn read_text(path: &Path) -> Result<(String, String), String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
    Ok((name, text))
}

/// The header's count, then exactly that many records numbered 0, 1, 2 … (TetGen `-z`).
fn numbered_records<'t>(
    name: &str,
    text: &'t str,
    what: &str,
    whats: &str,
) -> Result<(Vec<&'t str>, Vec<(usize, Vec<&'t str>)>), String> {
    let mut lines = records(text);
    let (line, header) = lines.next().ok_or_else(|| format!("{name}: empty file"))?;
    let count: usize = field(&header, 0, name, line, &format!("the number of {whats}"))?;
    let mut body = Vec::with_capacity(count);
    let mut last_line = line;
    for (line, fields) in lines.by_ref().take(count) {
        let index: usize = field(&fields, 0, name, line, &format!("a {what} number"))?;
        if index != body.len() {
            return Err(format!(
                "{name} line {line}: {what} {index} where {} was expected (zero-based numbering, tetgen -z)",
                body.len()
            ));
        }
        last_line = line;
        body.push((line, fields));
    }
    if body.len() != count {
        return Err(format!(
            "{name} line {last_line}: the file ends after {} of its {count} {whats} (truncated?)",
            body.len()
        ));
    }
    Ok((header, body))
}

/// The points of a `.node` file, in file order (numbered from 0).
pub fn read_node(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let (name, text) = read_text(path)?;
    let (header, body) = numbered_records(&name, &text, "point", "points")?;
    let dim: usize = field(&header, 1, &name, 1, "the dimension")?;
    if dim != 3 {
        return Err(format!("{name}: dimension {dim}, expected 3"));
    }
    body.iter()
        .map(|(line, fields)| {
            let mut p = [0.0; 3];
            for (k, x) in p.iter_mut().enumerate() {
                *x = field::<f64>(fields, 1 + k, &name, *line, "three coordinates")?;
                if !x.is_finite() {
                    return Err(format!("{name} line {line}: non-finite coordinate"));
                }
            }
            Ok(p)
        })
        .collect()
}

/// The tetrahedra of an `.ele` file (0-based corners, in file order) and, when the file has one
/// attribute per tetrahedron (TetGen `-A`), that region attribute.
pub fn read_ele(path: &Path) -> Result<(Vec<[usize; 4]>, Option<Vec<f64>>), String> {
    let (name, text) = read_text(path)?;
    let (header, body) = numbered_records(&name, &text, "tetrahedron", "tetrahedra")?;
    let corners: usize = field(&header, 1, &name, 1, "the number of corners per tetrahedron")?;
    if corners != 4 {
        return Err(format!("{name}: {corners} corners per tetrahedron, expected 4 (no -o2)"));
    }
    let attributes: usize = if header.len() > 2 { field(&header, 2, &name, 1, "the number of attributes")? } else { 0 };
    let mut tets = Vec::with_capacity(body.len());
    let mut values = Vec::with_capacity(if attributes > 0 { body.len() } else { 0 });
    for (line, fields) in &body {
        let mut t = [0; 4];
        for (k, v) in t.iter_mut().enumerate() {
            *v = field(fields, 1 + k, &name, *line, "four corner numbers")?;
        }
        if attributes > 0 {
            values.push(field::<f64>(fields, 5, &name, *line, "a region attribute")?);
        }
        tets.push(t);
    }
    Ok((tets, (attributes > 0).then_some(values)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("blmesh-tetgen-io-{}-{:?}", std::process::id(), std::thread::current().id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_smesh_lists_nodes_facets_holes_and_regions_zero_based() {
        let d = dir();
        let path = d.join("a.smesh");
        let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.1, 0.2, 1e-300]];
        let facets = vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![2, 0, 3]];
        let region = TetgenRegion { point: [0.1, 0.1, 0.1], attribute: 3, max_volume: None };
        write_smesh(&path, &points, &facets, &[7, 7, 7, 8], &[[5.0, 5.0, 5.0]], &[region]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(lines[0], "4 3 0 0");
        assert_eq!(lines[4], "3 0.1 0.2 1e-300");
        assert_eq!(lines[5], "4 1");
        assert_eq!(lines[6], "3 0 2 1 7");
        assert_eq!(lines[9], "3 2 0 3 8");
        assert_eq!(lines[10..], ["1", "0 5.0 5.0 5.0", "1", "0 0.1 0.1 0.1 3 -1.0"]);
        assert!(write_smesh(&path, &points, &facets, &[7], &[], &[]).is_err());
        assert!(write_smesh(&path, &points, &[vec![0, 9, 1]], &[1], &[], &[]).is_err());
        assert!(write_smesh(&path, &[[f64::NAN, 0.0, 0.0]], &[], &[], &[], &[]).is_err());
        let mtr = d.join("a.mtr");
        write_mtr(&mtr, &[0.5, 0.25]).unwrap();
        assert_eq!(std::fs::read_to_string(&mtr).unwrap(), "2 1\n0.5\n0.25\n");
        assert!(write_mtr(&mtr, &[0.0]).is_err());
    }

    #[test]
    fn node_and_ele_files_read_back_with_attributes_and_errors_name_file_and_line() {
        let d = dir();
        let node = d.join("b.node");
        std::fs::write(&node, "3  3  0  0\n  0  0 0 0\n  1  1 0.5 0\n  2  0.33333333319223712 1 2\n# Generated by tetgen\n").unwrap();
        let points = read_node(&node).unwrap();
        assert_eq!(points, vec![[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [0.33333333319223712, 1.0, 2.0]]);
        let ele = d.join("b.ele");
        std::fs::write(&ele, "2 4 1\n 0 0 1 2 3 7\n 1 3 2 1 0 -1\n").unwrap();
        let (tets, attributes) = read_ele(&ele).unwrap();
        assert_eq!(tets, vec![[0, 1, 2, 3], [3, 2, 1, 0]]);
        assert_eq!(attributes, Some(vec![7.0, -1.0]));
        std::fs::write(&ele, "2 4 0\n 0 0 1 2 3\n 1 3 2 1 0\n").unwrap();
        assert_eq!(read_ele(&ele).unwrap().1, None);
        // truncated: the count promises three tetrahedra, the file has two and a half
        std::fs::write(&ele, "3 4 0\n 0 0 1 2 3\n 1 3 2 1 0\n 2 3 2").unwrap();
        let e = read_ele(&ele).unwrap_err();
        assert!(e.contains("b.ele line 4") && e.contains("four corner numbers"), "{e}");
        std::fs::write(&ele, "3 4 0\n 0 0 1 2 3\n 1 3 2 1 0\n").unwrap();
        let e = read_ele(&ele).unwrap_err();
        assert!(e.contains("b.ele") && e.contains("truncated"), "{e}");
        std::fs::write(&node, "2 3 0 0\n 1 0 0 0\n 2 1 1 1\n").unwrap();
        let e = read_node(&node).unwrap_err();
        assert!(e.contains("b.node line 2") && e.contains("zero-based"), "{e}");
        let e = read_node(&d.join("missing.node")).unwrap_err();
        assert!(e.contains("missing.node"), "{e}");
    }
}
