//! Text files of Shewchuk's Triangle (https://www.cs.cmu.edu/~quake/triangle.html, file formats
//! `.poly`, `.node`, `.ele`), the exchange with an external 2D triangulator: bl-fill writes the
//! cavity as a `.poly`, the triangulator writes `.node` + `.ele`, bl-fill reads them back.
//!
//! Text only: which points and segments make the cavity, and whether a triangulation fills it, is
//! decided in `blmesh::fill::fill_exchange`.

use crate::FormatError;
use std::fmt::Write;

/// A planar straight-line graph: points, segments with markers, hole points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pslg {
    pub points: Vec<[f64; 2]>,
    /// (0-based point indices, boundary marker).
    pub segments: Vec<([usize; 2], i32)>,
    pub holes: Vec<[f64; 2]>,
}

/// A triangulation read back: points (0-based, in file order) and counter-clockwise triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangulation {
    pub points: Vec<[f64; 2]>,
    pub triangles: Vec<[usize; 3]>,
}

/// The `.poly` text of `pslg`, 1-based, coordinates written exactly (shortest round-trip form).
pub fn write_poly(pslg: &Pslg, comment: &str) -> String {
    let mut s = String::new();
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(s, "{} 2 0 0", pslg.points.len());
    for (i, p) in pslg.points.iter().enumerate() {
        let _ = writeln!(s, "{} {:?} {:?}", i + 1, p[0], p[1]);
    }
    let _ = writeln!(s, "{} 1", pslg.segments.len());
    for (i, (e, marker)) in pslg.segments.iter().enumerate() {
        let _ = writeln!(s, "{} {} {} {marker}", i + 1, e[0] + 1, e[1] + 1);
    }
    let _ = writeln!(s, "{}", pslg.holes.len());
    for (i, h) in pslg.holes.iter().enumerate() {
        let _ = writeln!(s, "{} {:?} {:?}", i + 1, h[0], h[1]);
    }
    s
}

/// Non-empty, non-comment lines split into fields, with their 1-based line numbers.
fn records(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(n, line)| {
        let line = line.split('#').next().unwrap_or("");
        let fields: Vec<&str> = line.split_whitespace().collect();
        (!fields.is_empty()).then_some((n + 1, fields))
    })
}

fn field<T: std::str::FromStr>(fields: &[&str], k: usize, line: usize, what: &str) -> Result<T, FormatError> {
    fields
        .get(k)
        .and_then(|f| f.parse().ok())
        .ok_or_else(|| FormatError::new(format!("line {line}: expected {what}")))
}

/// Points of a `.node` file, by position in the file, and the number the file gives its first
/// point (0 or 1: `.ele` indices count from it).
pub fn read_node(text: &str) -> Result<(Vec<[f64; 2]>, usize), FormatError> {
    let mut lines = records(text);
    let (line, header) = lines.next().ok_or_else(|| FormatError::new("empty .node file"))?;
    let count: usize = field(&header, 0, line, "the number of points")?;
    let dim: usize = field(&header, 1, line, "the dimension")?;
    if dim != 2 {
        return Err(FormatError::new(format!("line {line}: dimension {dim}, expected 2")));
    }
    let mut points = Vec::with_capacity(count);
    let mut first = None;
    for (line, fields) in lines.by_ref().take(count) {
        let index: usize = field(&fields, 0, line, "a point number")?;
        let base = *first.get_or_insert(index);
        if index != base + points.len() {
            return Err(FormatError::new(format!("line {line}: point {index} out of sequence")));
        }
        let x: f64 = field(&fields, 1, line, "x")?;
        let y: f64 = field(&fields, 2, line, "y")?;
        if !(x.is_finite() && y.is_finite()) {
            return Err(FormatError::new(format!("line {line}: non-finite coordinate")));
        }
        points.push([x, y]);
    }
    if points.len() != count {
        return Err(FormatError::new(format!(".node file announces {count} points but has {}", points.len())));
    }
    Ok((points, first.unwrap_or(0)))
}

/// The triangulation of a `.node` file and its `.ele` file (corner indices made 0-based).
pub fn read_triangulation(node: &str, ele: &str) -> Result<Triangulation, FormatError> {
    let (points, first) = read_node(node)?;
    let triangles = read_ele(ele, first, points.len())?;
    Ok(Triangulation { points, triangles })
}

/// Triangles of an `.ele` file (corner indices, 0-based given the `.node` file's first number;
/// the extra nodes of 6-node triangles are ignored).
pub fn read_ele(text: &str, first_index: usize, point_count: usize) -> Result<Vec<[usize; 3]>, FormatError> {
    let mut lines = records(text);
    let (line, header) = lines.next().ok_or_else(|| FormatError::new("empty .ele file"))?;
    let count: usize = field(&header, 0, line, "the number of triangles")?;
    let per: usize = field(&header, 1, line, "the nodes per triangle")?;
    if per != 3 && per != 6 {
        return Err(FormatError::new(format!("line {line}: {per} nodes per triangle, expected 3 or 6")));
    }
    let mut triangles = Vec::with_capacity(count);
    for (line, fields) in lines.by_ref().take(count) {
        let mut t = [0usize; 3];
        for (k, slot) in t.iter_mut().enumerate() {
            let v: usize = field(&fields, k + 1, line, "a corner index")?;
            if v < first_index || v - first_index >= point_count {
                return Err(FormatError::new(format!("line {line}: corner {v} is not a point of the .node file")));
            }
            *slot = v - first_index;
        }
        triangles.push(t);
    }
    if triangles.len() != count {
        return Err(FormatError::new(format!(".ele file announces {count} triangles but has {}", triangles.len())));
    }
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poly_is_triangle_syntax_and_exact() {
        let pslg = Pslg {
            points: vec![[0.1, 0.0], [1.0, 1.0 / 3.0], [0.0, 1.0]],
            segments: vec![([0, 1], 2), ([1, 2], 6), ([2, 0], 2)],
            holes: vec![[0.3, 0.3]],
        };
        let text = write_poly(&pslg, "cavity\nof a test");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# cavity");
        assert_eq!(lines[2], "3 2 0 0");
        assert_eq!(lines[4], "2 1.0 0.3333333333333333");
        assert_eq!(lines[6], "3 1");
        assert_eq!(lines[8], "2 2 3 6");
        assert_eq!(lines[10], "1");
        // The vertex section reads back exactly as a .node file.
        let (points, first) = read_node(&text.lines().skip(2).take(4).collect::<Vec<_>>().join("\n")).unwrap();
        assert_eq!(first, 1);
        assert_eq!(points, pslg.points);
    }

    #[test]
    fn node_and_ele_as_triangle_writes_them() {
        let node = "4  2  0  1\n   0    0  0    1\n   1    1  0    1\n   2    1  1    1\n   3    0  1    1\n# Generated by triangle -pYq test.poly\n";
        let ele = "2  3  0\n   0     0     1     2\n   1     0     2     3\n";
        let (points, first) = read_node(node).unwrap();
        assert_eq!((points.len(), first), (4, 0));
        assert_eq!(read_ele(ele, first, points.len()).unwrap(), vec![[0, 1, 2], [0, 2, 3]]);
        assert!(read_ele("1 3 0\n0 0 1 4\n", 0, 4).is_err());
        assert!(read_node("2 2 0 0\n1 0 0\n3 1 1\n").is_err());
        assert!(read_node("2 3 0 0\n1 0 0 0\n2 1 1 1\n").is_err());
        assert!(read_node("3 2 0 0\n1 0 0\n2 1 1\n").is_err());
        assert!(read_ele("1 4 0\n0 0 1 2 3\n", 0, 4).is_err());
    }

    #[test]
    fn triangulation_counts_from_the_node_files_first_number() {
        let one_based = read_triangulation("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n", "1 3 0\n1 1 2 3\n").unwrap();
        let zero_based = read_triangulation("3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n", "1 3 0\n0 0 1 2\n").unwrap();
        assert_eq!(one_based, zero_based);
        assert_eq!(one_based.triangles, vec![[0, 1, 2]]);
        assert_eq!(one_based.points[2], [0.0, 1.0]);
        // A corner the .node file does not have is refused, with its line.
        let error = read_triangulation("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n", "1 3 0\n1 1 2 4\n").unwrap_err();
        assert!(error.to_string().starts_with("line 2:"), "{error}");
    }
}
