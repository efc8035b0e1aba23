//! A PNG picture of a plane cut through a 3D mesh, so that a 3D mesh can be looked at without
//! ParaView: every volume cell the plane crosses becomes its section polygon, filled by region or
//! by equiangle skewness and outlined as in the 2D picture (`picture.rs`: the same colours, legend
//! and window); boundary triangles and quads the plane crosses become lines over them (wall
//! black, front blue, far field grey). Inverted cells are magenta.
//!
//! A cell's section is where the plane meets its edges (the edges of its faces, `cell_topology`),
//! ordered by angle around their centroid in the plane: exact for convex cells, the convex hull of
//! the section for a hexahedron with warped faces. A vertex on the plane counts as being on its
//! positive side (a symbolic shift of the plane against its normal), so a face lying in the plane
//! is drawn once, by the cell on its negative side, and cells only touching the plane are skipped.
//!
//! The picture looks at the plane from the side its normal points to. Its vertical axis is the
//! projection of +z on the plane, or of +y when the plane is within 45° of horizontal; its
//! horizontal axis completes a right-handed frame with the normal (right × up = normal). A
//! `window` [x0, y0, x1, y1] is given in these picture coordinates, measured from the plane's point.

use crate::geometry::vec3::{add, cross, dot, unit, scale, sub, P3};
use super::picture::{
    boundary_style, cell_color, draw_polygon, draw_segment, frame, render_png, PictureOptions, PixelMap,
};
use crate::error::StageError;
use crate::formats::Mesh;
use crate::layered::cell_topology::faces;

/// The plane through `point` orthogonal to `normal` (any length but zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutPlane {
    pub point: P3,
    pub normal: P3,
}

/// The plane's orthonormal frame: picture axes `right` and `up`, and the unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneFrame {
    pub origin: P3,
    pub right: P3,
    pub up: P3,
    pub normal: P3,
}

impl PlaneFrame {
    pub fn new(plane: &CutPlane) -> Result<PlaneFrame, StageError> {
        let finite = plane.point.iter().chain(&plane.normal).all(|c| c.is_finite());
        let normal = unit(plane.normal).filter(|_| finite).ok_or_else(|| {
            StageError::bad_input(format!(
                "cut plane: point {:?} and normal {:?} (a finite point and a nonzero normal needed)",
                plane.point, plane.normal
            ))
        })?;
        let vertical = if normal[2].abs() > 0.5f64.sqrt() { [0.0, 1.0, 0.0] } else { [0.0, 0.0, 1.0] };
        let up = unit(sub(vertical, scale(normal, dot(vertical, normal)))).expect("an axis off the normal");
        Ok(PlaneFrame { origin: plane.point, right: cross(up, normal), up, normal })
    }
    /// Signed distance of `p` from the plane, positive on the normal's side.
    pub fn height(&self, p: P3) -> f64 {
        dot(sub(p, self.origin), self.normal)
    }
    /// Picture coordinates of a point (of the plane).
    pub fn coordinates(&self, p: P3) -> [f64; 2] {
        let r = sub(p, self.origin);
        [dot(r, self.right), dot(r, self.up)]
    }
}

/// The section of one cell: its index and the section's corners in picture coordinates
/// (counter-clockwise for a volume cell, the two ends for a boundary cell's line).
#[derive(Clone, Debug, PartialEq)]
pub struct CutCell {
    pub cell: usize,
    pub corners: Vec<[f64; 2]>,
}

/// What the plane cuts out of a mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// Sections of the volume cells (3D cells), in cell order.
    pub polygons: Vec<CutCell>,
    /// Sections of the boundary cells (triangles and quads), in cell order.
    pub lines: Vec<CutCell>,
}

/// Where the plane crosses the edges of cell `i`, each point once, in picture coordinates.
fn crossings(mesh: &Mesh, i: usize, frame: &PlaneFrame) -> Vec<[f64; 2]> {
    let cell = mesh.cell(i);
    let heights: Vec<f64> = cell.iter().map(|&v| frame.height(mesh.points[v])).collect();
    let below = |k: usize| heights[k] < 0.0;
    let count_below = (0..cell.len()).filter(|&k| below(k)).count();
    if count_below == 0 || count_below == cell.len() {
        return Vec::new();
    }
    let mut edges: Vec<[usize; 2]> = faces(mesh.cell_types[i])
        .into_iter()
        .flat_map(|f| (0..f.len()).map(move |k| [f[k], f[(k + 1) % f.len()]]))
        .filter(|&[a, b]| below(a) != below(b))
        // By global index, so that the cells sharing an edge compute the same point.
        .map(|[a, b]| if cell[a] < cell[b] { [a, b] } else { [b, a] })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let mut on_plane = Vec::new();
    let mut points = Vec::new();
    for [a, b] in edges {
        let (ha, hb) = (heights[a], heights[b]);
        if ha == 0.0 || hb == 0.0 {
            // The point is that vertex itself: keep it once however many edges reach it.
            let v = if ha == 0.0 { a } else { b };
            if !on_plane.contains(&v) {
                on_plane.push(v);
                points.push(frame.coordinates(mesh.points[cell[v]]));
            }
            continue;
        }
        let (pa, pb) = (mesh.points[cell[a]], mesh.points[cell[b]]);
        points.push(frame.coordinates(add(pa, scale(sub(pb, pa), ha / (ha - hb)))));
    }
    points
}

/// Orders points counter-clockwise around their centroid.
fn around_centroid(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let n = points.len().max(1) as f64;
    let c = points.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0] / n, s[1] + p[1] / n]);
    points.sort_by(|p, q| (p[1] - c[1]).atan2(p[0] - c[0]).total_cmp(&(q[1] - c[1]).atan2(q[0] - c[0])));
    points
}

/// The plane's section of every volume and boundary cell it crosses.
pub fn cut_section(mesh: &Mesh, plane: &CutPlane) -> Result<Section, StageError> {
    mesh.validate().map_err(StageError::bad_input)?;
    if mesh.dimension != 3 {
        return Err(StageError::bad_input("plane cuts are of 3D meshes only"));
    }
    let frame = PlaneFrame::new(plane)?;
    let mut section = Section::default();
    for i in 0..mesh.cell_count() {
        let dimension = mesh.cell_types[i].dimension();
        if dimension < 2 {
            continue;
        }
        let points = crossings(mesh, i, &frame);
        if dimension == 3 && points.len() >= 3 {
            section.polygons.push(CutCell { cell: i, corners: around_centroid(points) });
        } else if dimension == 2 && points.len() == 2 {
            section.lines.push(CutCell { cell: i, corners: points });
        }
    }
    Ok(section)
}

/// Area of a polygon (shoelace; positive when counter-clockwise).
pub fn polygon_area(corners: &[[f64; 2]]) -> f64 {
    let n = corners.len();
    0.5 * (0..n)
        .map(|k| {
            let (p, q) = (corners[k], corners[(k + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}

/// PNG bytes of the plane's cut through a 3D mesh, drawn as `options` says (width, colouring,
/// and a window in picture coordinates; without one, the whole section with a small margin).
/// Errors on a 2D mesh, a zero normal, a plane that misses every volume cell, or an empty window.
pub fn cut_plane_png(mesh: &Mesh, plane: &CutPlane, options: &PictureOptions) -> Result<Vec<u8>, StageError> {
    let section = cut_section(mesh, plane)?;
    if section.polygons.is_empty() {
        return Err(StageError::bad_input(format!(
            "the cut plane through {:?} with normal {:?} crosses no volume cell",
            plane.point, plane.normal
        )));
    }
    let (window, width, height) = frame(section.polygons.iter().flat_map(|p| p.corners.iter().copied()), options)?;
    let map = PixelMap::new(window, width, height);
    let regions = mesh.regions();
    let region_of = |i: usize| regions.as_ref().and_then(|r| r[i]);
    render_png(width, height, mesh, options.coloring, |root| {
        for p in &section.polygons {
            draw_polygon(root, &map, &p.corners, cell_color(mesh, p.cell, region_of(p.cell), options.coloring))?;
        }
        for l in &section.lines {
            draw_segment(root, &map, l.corners[0], l.corners[1], boundary_style(region_of(l.cell)))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::{names, Array, CellType, Region};
    use crate::layered::cell_topology::WEDGE_SPLIT_TETS;
    use crate::quality::picture::Coloring;

    /// The unit cube: two layers of wedges (z 0–0.2–0.4) over a 2 × 2 grid of squares cut into
    /// triangles, and above them each triangle's prism up to z = 1 split into 3 tets; wall
    /// triangles at z = 0.
    fn wedges_and_tets() -> Mesh {
        let mut m = Mesh::new(3);
        let levels = [0.0, 0.2, 0.4, 1.0];
        for &z in &levels {
            for j in 0..3 {
                for i in 0..3 {
                    m.points.push([i as f64 * 0.5, j as f64 * 0.5, z]);
                }
            }
        }
        let at = |i: usize, j: usize, k: usize| 9 * k + 3 * j + i;
        let mut triangles = Vec::new();
        for j in 0..2 {
            for i in 0..2 {
                triangles.push([at(i, j, 0), at(i + 1, j, 0), at(i + 1, j + 1, 0)]);
                triangles.push([at(i, j, 0), at(i + 1, j + 1, 0), at(i, j + 1, 0)]);
            }
        }
        let mut region = Vec::new();
        for k in 0..3 {
            for t in &triangles {
                let prism: Vec<usize> = (0..6).map(|c| t[c % 3] + 9 * (k + c / 3)).collect();
                if k < 2 {
                    m.push_cell(CellType::Wedge, &prism);
                    region.push(Region::WallLayer.code());
                } else {
                    for tet in &WEDGE_SPLIT_TETS[..3] {
                        m.push_cell(CellType::Tetra, &tet.map(|c| prism[c]));
                        region.push(Region::Fill.code());
                    }
                }
            }
        }
        for t in &triangles {
            m.push_cell(CellType::Triangle, t);
            region.push(Region::Wall.code());
        }
        m.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: region });
        m.validate().unwrap();
        m
    }

    /// The box [0, 2] × [0, 1] × [0, 1]: the unit cube as 6 pyramids around its centre, beside it
    /// 2 × 2 × 2 hexahedra.
    fn pyramids_and_hexahedra() -> Mesh {
        let mut m = Mesh::new(3);
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    m.points.push([1.0 + i as f64 * 0.5, j as f64 * 0.5, k as f64 * 0.5]);
                }
            }
        }
        let at = |i: usize, j: usize, k: usize| 9 * k + 3 * j + i;
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..2 {
                    let bottom = [at(i, j, k), at(i + 1, j, k), at(i + 1, j + 1, k), at(i, j + 1, k)];
                    let hex: Vec<usize> = bottom.iter().chain(&bottom.map(|v| v + 9)).copied().collect();
                    m.push_cell(CellType::Hexahedron, &hex);
                }
            }
        }
        let cube = m.points.len();
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..2 {
                    m.points.push([i as f64, j as f64, k as f64]);
                }
            }
        }
        let centre = m.points.len();
        m.points.push([0.5; 3]);
        let c = |i: usize, j: usize, k: usize| cube + 4 * k + 2 * j + i;
        // Each face, counter-clockwise seen from the centre.
        let bases = [
            [c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)],
            [c(0, 0, 1), c(0, 1, 1), c(1, 1, 1), c(1, 0, 1)],
            [c(0, 0, 0), c(0, 0, 1), c(1, 0, 1), c(1, 0, 0)],
            [c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)],
            [c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)],
            [c(1, 0, 0), c(1, 0, 1), c(1, 1, 1), c(1, 1, 0)],
        ];
        for b in bases {
            m.push_cell(CellType::Pyramid, &[b[0], b[1], b[2], b[3], centre]);
        }
        m.validate().unwrap();
        m
    }

    fn total_area(mesh: &Mesh, point: P3, normal: P3) -> f64 {
        let section = cut_section(mesh, &CutPlane { point, normal }).unwrap();
        section
            .polygons
            .iter()
            .map(|p| {
                let a = polygon_area(&p.corners);
                assert!(a >= 0.0, "cell {} clockwise", p.cell);
                a
            })
            .sum()
    }

    #[test]
    fn every_cell_is_valid_in_the_samples() {
        for mesh in [wedges_and_tets(), pyramids_and_hexahedra()] {
            for i in 0..mesh.cell_count() {
                assert_ne!(crate::quality::inverted::cell_is_inverted(&mesh, i), Some(true), "cell {i}");
            }
        }
    }

    #[test]
    fn section_areas_add_up_to_the_boxes_section() {
        let m = wedges_and_tets();
        // x + y + z = 3/2 cuts the unit cube in a regular hexagon of side √2/2.
        let hexagon = 3.0 * 3f64.sqrt() / 4.0;
        assert!((total_area(&m, [0.5; 3], [1.0, 1.0, 1.0]) - hexagon).abs() < 1e-12);
        // A tilted plane across both wedge layers and the tets: a parallelogram of area √5/2.
        assert!((total_area(&m, [0.5; 3], [0.0, 1.0, 2.0]) - 5f64.sqrt() / 2.0).abs() < 1e-12);
        // Planes through vertices, edges and faces: each face in the plane counted once.
        for (point, normal) in [
            ([0.5, 0.5, 0.4], [0.0, 0.0, 1.0]),
            ([0.5, 0.3, 0.7], [-1.0, 0.0, 0.0]),
            ([0.5, 0.5, 0.2], [0.0, 0.0, -3.0]),
        ] {
            assert!((total_area(&m, point, normal) - 1.0).abs() < 1e-12, "{point:?} {normal:?}");
        }
        // Through the diagonal of the squares' triangles.
        assert!((total_area(&m, [0.5, 0.5, 0.5], [1.0, -1.0, 0.0]) - 2f64.sqrt()).abs() < 1e-12);

        let m = pyramids_and_hexahedra();
        // x + z = 3/2 crosses pyramids and hexahedra: a rectangle 1 × √2.
        assert!((total_area(&m, [1.0, 0.5, 0.5], [1.0, 0.0, 1.0]) - 2f64.sqrt()).abs() < 1e-12);
        // Through the pyramids' apex and the hexahedra's middle layer of faces.
        assert!((total_area(&m, [0.5; 3], [0.0, 0.0, 1.0]) - 2.0).abs() < 1e-12);
        // An oblique plane through the cube's centre: over (x, z) ∈ [0, 2] × [0, 1] it is the graph
        // y = 0.5 − 0.3 (x − 0.5) − 0.2 (z − 0.5), which leaves the box (y < 0) only in the triangle
        // at the corner (2, 1) with legs 1/6 along x and 1/4 along z; the area is that of the
        // shadow in (x, z), 2 − 1/48, times |n| / |n_y|.
        let shadow = 2.0 - 1.0 / 48.0;
        let expected = shadow * (0.09f64 + 1.0 + 0.04).sqrt();
        assert!((total_area(&m, [0.5; 3], [0.3, 1.0, 0.2]) - expected).abs() < 1e-12);
    }

    #[test]
    fn boundary_lines_and_the_picture() {
        let m = wedges_and_tets();
        let plane = CutPlane { point: [0.5, 0.3, 0.5], normal: [0.0, 1.0, 0.0] };
        let section = cut_section(&m, &plane).unwrap();
        // The plane y = 0.3 crosses the 4 wall triangles of the row j = 0 along z = 0.
        assert_eq!(section.lines.len(), 4);
        let wall_length: f64 = section.lines.iter().map(|l| (l.corners[1][0] - l.corners[0][0]).abs()).sum();
        assert!((wall_length - 1.0).abs() < 1e-12);
        // Seen from +y with z up, x runs to the left.
        let frame = PlaneFrame::new(&plane).unwrap();
        assert_eq!((frame.up, frame.right), ([0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]));
        for coloring in [Coloring::Region, Coloring::Skewness] {
            let options = PictureOptions { width: 300, window: None, coloring };
            let bytes = cut_plane_png(&m, &plane, &options).unwrap();
            let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
            let mut reader = decoder.read_info().unwrap();
            let mut pixels = vec![0; reader.output_buffer_size()];
            let info = reader.next_frame(&mut pixels).unwrap();
            assert_eq!(info.width, 300);
            // The section is a square: the picture is square below the legend.
            assert_eq!(info.height, 300 + crate::quality::picture::legend_height());
            let coloured = pixels.chunks(3).filter(|p| p != &[255, 255, 255]).count();
            assert!(coloured > 300 * 300 / 2, "{coloured} coloured pixels");
        }
        let window = PictureOptions { width: 200, window: Some([-0.5, 0.0, 0.0, 0.5]), coloring: Coloring::Region };
        let bytes = cut_plane_png(&m, &plane, &window).unwrap();
        let path = std::env::temp_dir().join(format!("blmesh-cut-plane-{}.png", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        let written = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(written.len() > 8 && written.starts_with(b"\x89PNG"), "{} bytes", written.len());
    }

    #[test]
    fn bad_planes_are_errors() {
        let m = wedges_and_tets();
        let options = PictureOptions::default();
        assert!(cut_plane_png(&m, &CutPlane { point: [0.5; 3], normal: [0.0; 3] }, &options).is_err());
        assert!(cut_plane_png(&m, &CutPlane { point: [f64::NAN; 3], normal: [0.0, 0.0, 1.0] }, &options).is_err());
        let miss = cut_plane_png(&m, &CutPlane { point: [0.0, 0.0, 5.0], normal: [0.0, 0.0, 1.0] }, &options);
        assert!(miss.unwrap_err().message.contains("crosses no volume cell"));
        let flat = Mesh::new(2);
        assert!(cut_section(&flat, &CutPlane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] }).is_err());
    }
}
