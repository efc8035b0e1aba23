//! A PNG picture of a 2D mesh, whole or a window of it, cells coloured by region or by equiangle
//! skewness. Inverted cells are magenta whatever the
//! colouring; boundary lines are drawn over the cells (wall black, front blue, far field grey).
//! A legend strip runs above the mesh when a font is available (`canvas.rs`).
//!
//! Cells are clipped to the window (Sutherland–Hodgman) before plotters fills them, so a deep zoom
//! never hands the rasteriser coordinates far outside the picture.

use super::canvas::{blank, encode_png, text_available};
use super::inverted::cell_is_inverted;
use super::skewness::cell_shape;
use crate::error::StageError;
use crate::formats::{CellType, Mesh, Region};
use plotters::prelude::*;

/// What decides a cell's colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coloring {
    Region,
    Skewness,
}

/// What to draw.
#[derive(Clone, Debug)]
pub struct PictureOptions {
    /// Width in pixels; the height follows the window's aspect ratio.
    pub width: u32,
    /// [x0, y0, x1, y1]; `None` = the whole mesh with a small margin.
    pub window: Option<[f64; 4]>,
    pub coloring: Coloring,
}

impl Default for PictureOptions {
    fn default() -> Self {
        PictureOptions { width: 1600, window: None, coloring: Coloring::Region }
    }
}

const MAX_SIDE: u32 = 8192;
const LEGEND_HEIGHT: u32 = 24;
const INVERTED: RGBColor = RGBColor(255, 0, 255);

/// The drawing area of a picture (the part below the legend strip).
pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn region_color(region: Option<Region>) -> RGBColor {
    match region {
        Some(Region::WallLayer) => RGBColor(107, 174, 214),
        Some(Region::Retention) => RGBColor(253, 174, 107),
        Some(Region::Air) => RGBColor(220, 220, 220),
        Some(Region::Fill) => RGBColor(161, 217, 155),
        _ => RGBColor(250, 250, 250),
    }
}

/// Green (0) → yellow (0.5) → orange (0.8) → red (0.95) → dark red (1), following the
/// good/acceptable/bad thresholds of docs/DESIGN.md's quality measures.
pub fn skewness_color(skew: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [26.0, 152.0, 80.0]),
        (0.5, [254.0, 224.0, 139.0]),
        (0.8, [244.0, 109.0, 67.0]),
        (0.95, [215.0, 48.0, 39.0]),
        (1.0, [110.0, 0.0, 20.0]),
    ];
    let s = skew.clamp(0.0, 1.0);
    let k = STOPS.iter().position(|&(v, _)| v >= s).unwrap_or(STOPS.len() - 1).max(1);
    let ((v0, c0), (v1, c1)) = (STOPS[k - 1], STOPS[k]);
    let t = if v1 > v0 { (s - v0) / (v1 - v0) } else { 0.0 };
    let mix = |i: usize| (c0[i] + t * (c1[i] - c0[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

/// The fill of cell `i` (a cell of the mesh's dimension): magenta when inverted, else by `coloring`.
pub(super) fn cell_color(mesh: &Mesh, i: usize, region: Option<Region>, coloring: Coloring) -> RGBColor {
    if cell_is_inverted(mesh, i) == Some(true) {
        return INVERTED;
    }
    match coloring {
        Coloring::Region => region_color(region),
        Coloring::Skewness => skewness_color(cell_shape(mesh, i).map_or(1.0, |s| s.skewness)),
    }
}

/// Colour and stroke width of a boundary cell's line: wall black, front blue, far field grey.
pub(super) fn boundary_style(region: Option<Region>) -> (RGBColor, u32) {
    match region {
        Some(Region::Wall) => (BLACK, 2),
        Some(Region::Front) => (RGBColor(8, 48, 107), 2),
        Some(Region::FarField) => (RGBColor(90, 90, 90), 2),
        _ => (RGBColor(106, 61, 154), 1),
    }
}

fn darker(c: RGBColor) -> RGBColor {
    RGBColor((c.0 as f64 * 0.55) as u8, (c.1 as f64 * 0.55) as u8, (c.2 as f64 * 0.55) as u8)
}

/// Clips a polygon to an axis-aligned rectangle [x0, y0, x1, y1].
fn clip_polygon(poly: &[[f64; 2]], rect: [f64; 4]) -> Vec<[f64; 2]> {
    let mut out = poly.to_vec();
    // Each edge of the rectangle as (axis, bound, keep-if-greater).
    for (axis, bound, greater) in
        [(0, rect[0], true), (0, rect[2], false), (1, rect[1], true), (1, rect[3], false)]
    {
        if out.is_empty() {
            break;
        }
        let inside = |p: &[f64; 2]| if greater { p[axis] >= bound } else { p[axis] <= bound };
        let input = std::mem::take(&mut out);
        for k in 0..input.len() {
            let (a, b) = (input[k], input[(k + 1) % input.len()]);
            let cross = |a: [f64; 2], b: [f64; 2]| {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            };
            match (inside(&a), inside(&b)) {
                (true, true) => out.push(b),
                (true, false) => out.push(cross(a, b)),
                (false, true) => {
                    out.push(cross(a, b));
                    out.push(b);
                }
                (false, false) => {}
            }
        }
    }
    out
}

/// The window to draw (`options.window`, else the points' bounding box with a small margin) and
/// the picture size, the window widened to the picture's aspect ratio.
pub(super) fn frame(
    points: impl Iterator<Item = [f64; 2]>,
    options: &PictureOptions,
) -> Result<([f64; 4], u32, u32), StageError> {
    let window = match options.window {
        Some(w) => w,
        None => {
            let mut w = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
            for p in points {
                w = [w[0].min(p[0]), w[1].min(p[1]), w[2].max(p[0]), w[3].max(p[1])];
            }
            let margin = 0.02 * (w[2] - w[0]).max(w[3] - w[1]);
            [w[0] - margin, w[1] - margin, w[2] + margin, w[3] + margin]
        }
    };
    let (dx, dy) = (window[2] - window[0], window[3] - window[1]);
    if !(dx > 0.0 && dy > 0.0 && dx.is_finite() && dy.is_finite()) {
        return Err(StageError::bad_input(format!("empty picture window {window:?} (x0 < x1 and y0 < y1 needed)")));
    }
    let width = options.width.clamp(16, MAX_SIDE);
    let height = ((width as f64 * dy / dx).round() as u32).clamp(16, MAX_SIDE);
    // Widen the window so that one pixel has the same size on both axes.
    let scale = (dx / width as f64).max(dy / height as f64);
    let (cx, cy) = (0.5 * (window[0] + window[2]), 0.5 * (window[1] + window[3]));
    let (hx, hy) = (0.5 * scale * width as f64, 0.5 * scale * height as f64);
    Ok(([cx - hx, cy - hy, cx + hx, cy + hy], width, height))
}

/// Where the window's points land in the picture, and the rectangle cells are clipped to.
pub(super) struct PixelMap {
    window: [f64; 4],
    width: u32,
    height: u32,
}

impl PixelMap {
    pub(super) fn new(window: [f64; 4], width: u32, height: u32) -> PixelMap {
        PixelMap { window, width, height }
    }
    pub(super) fn pixel(&self, p: [f64; 2]) -> (i32, i32) {
        let w = self.window;
        let x = (p[0] - w[0]) / (w[2] - w[0]) * self.width as f64;
        let y = (w[3] - p[1]) / (w[3] - w[1]) * self.height as f64;
        (x.round() as i32, y.round() as i32)
    }
    /// The window and a little more, so that edges on the picture's border are drawn whole.
    pub(super) fn clip_rect(&self) -> [f64; 4] {
        let w = self.window;
        let pad = 2.0 * (w[2] - w[0]) / self.width as f64;
        [w[0] - pad, w[1] - pad, w[2] + pad, w[3] + pad]
    }
    fn overlaps(&self, poly: &[[f64; 2]]) -> bool {
        let r = self.clip_rect();
        let (lo_x, hi_x) = poly.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
        let (lo_y, hi_y) = poly.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[1]), b.max(p[1])));
        !(hi_x < r[0] || lo_x > r[2] || hi_y < r[1] || lo_y > r[3])
    }
}

fn draw_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> StageError {
    StageError::failed(format!("drawing: {e}"))
}

/// Fills a polygon (clipped to the picture) and outlines it a shade darker.
pub(super) fn draw_polygon(root: &Area, map: &PixelMap, poly: &[[f64; 2]], fill: RGBColor) -> Result<(), StageError> {
    if !map.overlaps(poly) {
        return Ok(());
    }
    let clipped = clip_polygon(poly, map.clip_rect());
    if clipped.len() < 3 {
        return Ok(());
    }
    let mut pixels: Vec<(i32, i32)> = clipped.iter().map(|&p| map.pixel(p)).collect();
    root.draw(&Polygon::new(pixels.clone(), fill.filled())).map_err(draw_error)?;
    pixels.push(pixels[0]);
    root.draw(&PathElement::new(pixels, darker(fill).stroke_width(1))).map_err(draw_error)
}

/// Draws a segment (clipped to the picture).
pub(super) fn draw_segment(
    root: &Area,
    map: &PixelMap,
    a: [f64; 2],
    b: [f64; 2],
    style: (RGBColor, u32),
) -> Result<(), StageError> {
    if !map.overlaps(&[a, b]) {
        return Ok(());
    }
    if let Some((a, b)) = clip_segment(a, b, map.clip_rect()) {
        root.draw(&PathElement::new(vec![map.pixel(a), map.pixel(b)], style.0.stroke_width(style.1)))
            .map_err(draw_error)?;
    }
    Ok(())
}

/// PNG bytes of a `width` × `height` picture that `draw` paints, under the legend strip of the
/// mesh's regions or of the skewness scale.
pub(super) fn render_png(
    width: u32,
    height: u32,
    mesh: &Mesh,
    coloring: Coloring,
    draw: impl FnOnce(&Area) -> Result<(), StageError>,
) -> Result<Vec<u8>, StageError> {
    let strip = legend_height();
    let mut buffer = blank(width, height + strip);
    {
        let whole = BitMapBackend::with_buffer(&mut buffer, (width, height + strip)).into_drawing_area();
        let (legend, root) = whole.split_vertically(strip);
        draw(&root)?;
        if strip > 0 {
            draw_legend(&legend, mesh, coloring).map_err(draw_error)?;
        }
        whole.present().map_err(draw_error)?;
    }
    encode_png(&buffer, width, height + strip)
}

/// PNG bytes of a picture of a 2D mesh.
pub fn mesh_png(mesh: &Mesh, options: &PictureOptions) -> Result<Vec<u8>, StageError> {
    mesh.validate().map_err(StageError::bad_input)?;
    if mesh.dimension != 2 {
        return Err(StageError::bad_input("pictures are of 2D meshes only"));
    }
    let (window, width, height) = frame(mesh.points.iter().map(|p| [p[0], p[1]]), options)?;
    let map = PixelMap::new(window, width, height);
    let regions = mesh.regions();
    let region_of = |i: usize| regions.as_ref().and_then(|r| r[i]);
    render_png(width, height, mesh, options.coloring, |root| {
        // Cells first, then boundary lines over them.
        for pass in [2usize, 1] {
            for i in 0..mesh.cell_count() {
                let kind = mesh.cell_types[i];
                if kind.dimension() != pass {
                    continue;
                }
                let poly: Vec<[f64; 2]> =
                    mesh.cell(i).iter().map(|&v| [mesh.points[v][0], mesh.points[v][1]]).collect();
                if kind == CellType::Line {
                    draw_segment(root, &map, poly[0], poly[1], boundary_style(region_of(i)))?;
                } else {
                    draw_polygon(root, &map, &poly, cell_color(mesh, i, region_of(i), options.coloring))?;
                }
            }
        }
        Ok(())
    })
}

/// Clips a segment to a rectangle (Liang–Barsky).
fn clip_segment(a: [f64; 2], b: [f64; 2], rect: [f64; 4]) -> Option<([f64; 2], [f64; 2])> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a[0] - rect[0]), (dx, rect[2] - a[0]), (-dy, a[1] - rect[1]), (dy, rect[3] - a[1])] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then(|| ([a[0] + t0 * dx, a[1] + t0 * dy], [a[0] + t1 * dx, a[1] + t1 * dy]))
}

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    mesh: &Mesh,
    coloring: Coloring,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let entries: Vec<(String, RGBColor)> = match coloring {
        Coloring::Region => {
            let mut present: Vec<Region> = mesh.regions().unwrap_or_default().into_iter().flatten().collect();
            present.sort();
            present.dedup();
            present
                .into_iter()
                .filter(|r| matches!(r, Region::WallLayer | Region::Retention | Region::Air | Region::Fill))
                .map(|r| (r.name().replace('_', " "), region_color(Some(r))))
                .collect()
        }
        Coloring::Skewness => {
            [0.0, 0.5, 0.8, 0.95, 1.0].iter().map(|&s| (format!("skewness {s}"), skewness_color(s))).collect()
        }
    };
    let entries: Vec<(String, RGBColor)> =
        entries.into_iter().chain([("inverted".to_string(), INVERTED)]).collect();
    // One row of swatches and labels; about 8 px per character at 14 px.
    let mut x = 8;
    for (label, color) in &entries {
        root.draw(&Rectangle::new([(x, 6), (x + 12, 18)], color.filled()))?;
        root.draw(&Text::new(label.clone(), (x + 17, 5), ("sans-serif", 14).into_font().color(&BLACK)))?;
        x += 17 + 8 * label.len() as i32 + 16;
    }
    Ok(())
}

/// Height in pixels of the legend strip above the mesh: 0 when no font is available.
pub fn legend_height() -> u32 {
    if text_available() {
        LEGEND_HEIGHT
    } else {
        0
    }
}
