//! The 2D layer driver (bl-iterate's engine; paper §4 with DESIGN.md "Decisions"): grows a thin
//! layered mesh towards its targets with the rigid-mapping solver while an air mesh keeps the
//! fronts apart.
//!
//! Simplices: every layer quad (i_k, j_k, j_{k+1}, i_{k+1}) (SPEC.md §3) becomes its 4 corner
//! triangles (a,b,c), (a,c,d), (a,b,d), (b,c,d) — all positive ⇔ the quad is strictly convex —
//! with rest shapes from the cell's target trapezoid (bottom width, top width, height, centred);
//! a virtual segment's first-layer triangle (i_0, j_1, i_1) is one simplex whose rest shape has a
//! zero-width bottom. Layer simplices weigh 1 (each cell counts equally, paper §4.2.1). Air
//! triangles: rest shape = their own shape at the start of each iteration, weight
//! η·E_layers/|F_A| (SCAF-style, DESIGN.md), recomputed every iteration.
//!
//! Fixed: the wall vertices (level 0) and every boundary-line vertex (wall, far field, other
//! boundaries) — the frame. Every other point is free.
//!
//! Each iteration: (1) rebuild the air mesh from the current fronts when its worst triangle has
//! degraded (shape below `air_rebuild_fraction` × its value after the last rebuild) — a new
//! topology, hence a new problem and symbolic factorisation; (2) eq. 2: each column's target total
//! height V_e = √(V_current · V_ideal), distributed keeping the first height (`adaptive_height`),
//! widths re-read at the new level heights from the column's original width profile; (3) air rest
//! shapes and weights; (4) one solver iteration; (5) the convergence test.

use std::fmt;
use std::time::Instant;

use crate::adaptive_height::{adapted_total_height, LayerSpec};
use crate::air_mesh_2d::{air_quality, air_triangles, AirMeshError, AirTopology};
use crate::formats::{names, parameter, Array, CellType, Mesh, Region};
use crate::layer_stack::{layer_stacks, LayerStacks};
use crate::mesh_cells::{self, CellTags};

use super::rigid_mapping::rest_inverse_from_points;
use super::{ConvergenceMonitor, IterationReport, Mat, RigidMappingProblem, SolverError, SolverOptions};

/// Tunables of the layer driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerDriverOptions {
    /// η: each air triangle weighs η·E_layers/|F_A|.
    pub air_weight: f64,
    /// Convergence: mean relative energy decrease over `window` iterations below `tolerance`.
    pub tolerance: f64,
    pub window: usize,
    pub max_iterations: usize,
    /// Eq. 2 adaptive target heights (off: the targets stay as bl-target wrote them).
    pub adapt_heights: bool,
    /// Rebuild the air mesh when its worst shape quality falls below this fraction of its value
    /// right after the last rebuild.
    pub air_rebuild_fraction: f64,
    pub solver: SolverOptions,
}

impl Default for LayerDriverOptions {
    fn default() -> Self {
        Self {
            air_weight: 1e-3,
            tolerance: 1e-4,
            window: 10,
            max_iterations: 1000,
            adapt_heights: true,
            air_rebuild_fraction: 0.5,
            solver: SolverOptions::default(),
        }
    }
}

/// One iteration of the driver, for progress output and the CSV log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerIteration {
    pub iteration: usize,
    pub report: IterationReport,
    /// Energy of the layer simplices at the start of the iteration.
    pub layer_energy: f64,
    /// Weight of each air triangle in this iteration.
    pub air_weight: f64,
    pub air_triangles: usize,
    pub air_rebuilt: bool,
    /// Worst air shape quality at the start of the iteration (4√3·area/Σ edge², 1 = equilateral).
    pub air_min_shape: f64,
    /// Mesh cell of the simplex with the smallest volume ratio (None: an air triangle).
    pub worst_cell: Option<usize>,
    /// Columns whose first height had to be scaled down by eq. 2 (V_e < N·α).
    pub scaled_first_height: usize,
    /// Mean and smallest V_current / V_ideal over the columns at the start of the iteration.
    pub mean_height_ratio: f64,
    pub min_height_ratio: f64,
    /// Seconds spent in the driver's own updates (air rebuild, eq. 2, air weights).
    pub driver_seconds: f64,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerRunSummary {
    pub iterations: usize,
    pub converged: bool,
    pub air_rebuilds: usize,
    pub final_energy: f64,
    pub history: Vec<LayerIteration>,
}

/// Why the driver stopped without a mesh.
#[derive(Debug, Clone, PartialEq)]
pub enum LayerDriverError {
    /// The input mesh lacks what the driver needs (one line, naming the stage that should add it).
    Input(String),
    Air(AirMeshError),
    Solver(SolverError),
}

impl fmt::Display for LayerDriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LayerDriverError::Input(message) => write!(f, "{message}"),
            LayerDriverError::Air(e) => write!(f, "air mesh: {e}"),
            LayerDriverError::Solver(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LayerDriverError {}

impl From<SolverError> for LayerDriverError {
    fn from(e: SolverError) -> Self {
        LayerDriverError::Solver(e)
    }
}

impl From<AirMeshError> for LayerDriverError {
    fn from(e: AirMeshError) -> Self {
        LayerDriverError::Air(e)
    }
}

/// Corner triangles of a quad (a, b, c, d), as local indices.
const QUAD_CORNERS: [[usize; 3]; 4] = [[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]];

/// One layer cell as the driver sees it.
#[derive(Debug, Clone)]
struct LayerCell {
    mesh_cell: usize,
    vertices: Vec<usize>,
    is_triangle: bool,
    stack: usize,
    layer: usize,
}

/// A column's original targets: level offsets z_l and widths w_l (l = 0..=N+1), layer heights.
#[derive(Debug, Clone)]
struct ColumnTargets {
    level_offset: Vec<f64>,
    level_width: Vec<f64>,
    heights: Vec<f64>,
    spec: LayerSpec,
    ideal: f64,
    /// Wall vertices and the top of the regular layers (level N), for V_current.
    wall: [usize; 2],
    top: [usize; 2],
}

impl ColumnTargets {
    /// Width at offset z from the original profile (piecewise linear, extrapolated linearly),
    /// floored at 1e-3 of the column's widest level.
    fn width_at(&self, z: f64) -> f64 {
        let (zs, ws) = (&self.level_offset, &self.level_width);
        let n = zs.len();
        let mut i = 0;
        while i + 2 < n && z > zs[i + 1] {
            i += 1;
        }
        let span = zs[i + 1] - zs[i];
        let w = if span > 0.0 { ws[i] + (z - zs[i]) / span * (ws[i + 1] - ws[i]) } else { ws[i + 1] };
        let widest = ws.iter().copied().fold(0.0, f64::max);
        w.max(1e-3 * widest)
    }
}

/// The rest shape (T⁻¹) of each of a cell's simplices, from its trapezoid.
fn cell_rest_inverses(cell: &LayerCell, bottom: f64, top: f64, height: f64) -> Option<Vec<Mat<2>>> {
    if cell.is_triangle {
        // (i_0, j_1, i_1): apex at the bottom centre, top edge i_1 → j_1 reversed.
        let points = [[0.0, 0.0], [0.5 * top, height], [-0.5 * top, height]];
        return Some(vec![rest_inverse_from_points(&points)?]);
    }
    let corners = [[-0.5 * bottom, 0.0], [0.5 * bottom, 0.0], [0.5 * top, height], [-0.5 * top, height]];
    QUAD_CORNERS.iter().map(|c| rest_inverse_from_points(&c.map(|l| corners[l]))).collect()
}

fn xy(points: &[[f64; 3]]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p[0], p[1]]).collect()
}

fn midpoint(x: &[[f64; 2]], e: [usize; 2]) -> [f64; 2] {
    [0.5 * (x[e[0]][0] + x[e[1]][0]), 0.5 * (x[e[0]][1] + x[e[1]][1])]
}

/// Everything fixed for a given layered mesh (the layers' topology never changes).
struct LayerModel {
    cells: Vec<LayerCell>,
    columns: Vec<ColumnTargets>,
    /// Layer simplices: vertices and owning cell.
    simplices: Vec<[usize; 3]>,
    simplex_cell: Vec<usize>,
    fixed: Vec<bool>,
}

impl LayerModel {
    fn new(mesh: &Mesh) -> Result<Self, LayerDriverError> {
        if mesh.dimension != 2 {
            return Err(LayerDriverError::Input(format!("the layer driver is 2D; the mesh is {}D", mesh.dimension)));
        }
        mesh.validate().map_err(LayerDriverError::Input)?;
        let input = |m: &str| LayerDriverError::Input(m.to_string());
        let regions = mesh_cells::cell_regions(mesh).map_err(LayerDriverError::Input)?;
        let width = mesh
            .cell_float(names::TARGET_WIDTH)
            .ok_or_else(|| input("no 'target_width' cell array: run bl-target first"))?;
        let height = mesh
            .cell_float(names::TARGET_HEIGHT)
            .ok_or_else(|| input("no 'target_height' cell array: run bl-target first"))?;
        if width.len() != 2 * mesh.cell_count() {
            return Err(input("'target_width' must have 2 components"));
        }
        let LayerStacks { regular_layers: n, stacks } = layer_stacks(mesh).map_err(LayerDriverError::Input)?;
        if n == 0 {
            return Err(input("the mesh has only a retention layer; at least one regular layer is needed"));
        }
        let mut cells = Vec::new();
        let mut columns = Vec::new();
        for (s, stack) in stacks.iter().enumerate() {
            let mut level_offset = vec![0.0];
            let mut level_width = Vec::new();
            let mut heights = Vec::new();
            for (k, &c) in stack.cells.iter().enumerate() {
                let h = height[c];
                if !(h > 0.0) || !h.is_finite() {
                    return Err(LayerDriverError::Input(format!("layer cell {c} has target height {h}")));
                }
                let (bottom, top) = (width[2 * c], width[2 * c + 1]);
                if !(bottom >= 0.0 && top > 0.0 && bottom.is_finite() && top.is_finite()) {
                    return Err(LayerDriverError::Input(format!("layer cell {c} has target widths {bottom}, {top}")));
                }
                let kind = mesh.cell_types[c];
                let is_triangle = match kind {
                    CellType::Quad => false,
                    CellType::Triangle if k == 0 => true,
                    _ => {
                        return Err(LayerDriverError::Input(format!(
                            "layer cell {c} is a {} in layer {k} (quads, or a first-layer triangle)",
                            kind.name()
                        )))
                    }
                };
                if !is_triangle && !(bottom > 0.0) {
                    return Err(LayerDriverError::Input(format!("layer quad {c} has a zero bottom width")));
                }
                // Level widths: the bottom of cell k (the top of cell k − 1 if they differ: average).
                if k == 0 {
                    level_width.push(if is_triangle { 0.0 } else { bottom });
                } else {
                    let last = level_width.last_mut().expect("level width");
                    *last = 0.5 * (*last + bottom);
                }
                level_width.push(top);
                level_offset.push(level_offset[k] + h);
                heights.push(h);
                cells.push(LayerCell { mesh_cell: c, vertices: mesh.cell(c).to_vec(), is_triangle, stack: s, layer: k });
            }
            let first = heights[0];
            let growth = if n >= 2 { heights[1] / heights[0] } else { 1.0 };
            let retention = heights[n] / heights[n - 1];
            let spec = LayerSpec { first_height: first, growth, layers: n, retention };
            let ideal: f64 = heights[..n].iter().sum();
            let (wall, _) = stack.wall_and_top(mesh, 0);
            let (_, top) = stack.wall_and_top(mesh, n - 1);
            columns.push(ColumnTargets { level_offset, level_width, heights, spec, ideal, wall, top });
        }
        let mut simplices = Vec::new();
        let mut simplex_cell = Vec::new();
        for cell in &cells {
            if cell.is_triangle {
                simplices.push([cell.vertices[0], cell.vertices[1], cell.vertices[2]]);
                simplex_cell.push(cell.mesh_cell);
            } else {
                for c in QUAD_CORNERS {
                    simplices.push(c.map(|l| cell.vertices[l]));
                    simplex_cell.push(cell.mesh_cell);
                }
            }
        }
        // Fixed: level 0 and every boundary-line vertex; points used by no layer cell nor any
        // boundary stay fixed too unless the air mesh uses them (decided by the caller).
        let mut fixed = vec![false; mesh.point_count()];
        if let Some(level) = mesh.point_int(names::LEVEL) {
            for (v, &l) in level.iter().enumerate() {
                if l == 0 {
                    fixed[v] = true;
                }
            }
        }
        for (c, region) in regions.iter().enumerate() {
            if matches!(region, Some(Region::Wall | Region::FarField | Region::Boundary))
                && mesh.cell_types[c] == CellType::Line
            {
                for &v in mesh.cell(c) {
                    fixed[v] = true;
                }
            }
        }
        for cell in &cells {
            if cell.layer == 0 {
                // The wall vertices of the first layer, also without a 'level' array.
                let wall: &[usize] = if cell.is_triangle { &cell.vertices[..1] } else { &cell.vertices[..2] };
                for &v in wall {
                    fixed[v] = true;
                }
            }
        }
        Ok(Self { cells, columns, simplices, simplex_cell, fixed })
    }

    /// Eq. 2 for every column: new (bottom width, top width, height) per layer cell (in `cells`
    /// order), the ratio statistics and how many columns needed a smaller first height.
    fn adapted_targets(&self, x: &[[f64; 2]], adapt: bool) -> (Vec<[f64; 3]>, f64, f64, usize) {
        let mut per_column = Vec::with_capacity(self.columns.len());
        let (mut ratio_sum, mut ratio_min, mut scaled_count) = (0.0, f64::INFINITY, 0);
        for column in &self.columns {
            let (a, b) = (midpoint(x, column.wall), midpoint(x, column.top));
            let current = (b[0] - a[0]).hypot(b[1] - a[1]);
            let ratio = current / column.ideal;
            ratio_sum += ratio;
            ratio_min = ratio_min.min(ratio);
            if adapt {
                let (heights, scaled) =
                    column.spec.heights_for_total(adapted_total_height(current, column.ideal));
                scaled_count += scaled as usize;
                let mut offsets = vec![0.0];
                for h in &heights {
                    offsets.push(offsets.last().unwrap() + h);
                }
                per_column.push((heights, offsets));
            } else {
                per_column.push((column.heights.clone(), column.level_offset.clone()));
            }
        }
        let targets = self
            .cells
            .iter()
            .map(|cell| {
                let column = &self.columns[cell.stack];
                let (heights, offsets) = &per_column[cell.stack];
                let k = cell.layer;
                let bottom = if cell.is_triangle { 0.0 } else { column.width_at(offsets[k]) };
                [bottom, column.width_at(offsets[k + 1]), heights[k]]
            })
            .collect();
        let mean = ratio_sum / self.columns.len().max(1) as f64;
        (targets, mean, ratio_min, scaled_count)
    }

    fn rest_inverses(&self, targets: &[[f64; 3]]) -> Result<Vec<Mat<2>>, LayerDriverError> {
        let mut rest = Vec::with_capacity(self.simplices.len());
        for (cell, t) in self.cells.iter().zip(targets) {
            let shapes = cell_rest_inverses(cell, t[0], t[1], t[2]).ok_or_else(|| {
                LayerDriverError::Input(format!("layer cell {} has a degenerate target {:?}", cell.mesh_cell, t))
            })?;
            rest.extend(shapes);
        }
        Ok(rest)
    }
}

/// Builds the solver problem for the layer simplices plus `air`.
fn build_problem(
    model: &LayerModel,
    layer_rest: &[Mat<2>],
    air: &[[usize; 3]],
    x: &[[f64; 2]],
    options: &LayerDriverOptions,
) -> Result<RigidMappingProblem<2>, LayerDriverError> {
    let mut simplices = model.simplices.clone();
    simplices.extend_from_slice(air);
    let mut rest = layer_rest.to_vec();
    for t in air {
        let points = t.map(|v| x[v]);
        rest.push(rest_inverse_from_points(&points).ok_or_else(|| {
            LayerDriverError::Input(format!("air triangle {t:?} is degenerate"))
        })?);
    }
    let mut weights = vec![1.0; model.simplices.len()];
    weights.extend(std::iter::repeat_n(0.0, air.len()));
    // Points in no simplex carry no energy: fixed, so the system stays small and definite.
    let mut used = vec![false; x.len()];
    for s in &simplices {
        for &v in s {
            used[v] = true;
        }
    }
    let fixed: Vec<bool> = model.fixed.iter().zip(&used).map(|(&f, &u)| f || !u).collect();
    Ok(RigidMappingProblem::<2>::new(&simplices, rest, weights, fixed, options.solver)?)
}

/// Runs the driver on a layered mesh with targets (bl-target's output, with or without air cells)
/// and returns the grown mesh — points moved, the air cells replaced by the final air mesh, the
/// target arrays set to the final (adapted) targets, parameters `iteration` and `energy` — and the
/// run's history. `progress` is called after every iteration.
pub fn iterate_layers_2d(
    mesh: &Mesh,
    options: &LayerDriverOptions,
    progress: &mut dyn FnMut(&LayerIteration),
) -> Result<(Mesh, LayerRunSummary), LayerDriverError> {
    if !(options.air_weight >= 0.0) || !(options.tolerance >= 0.0) || options.window == 0 {
        return Err(LayerDriverError::Input("air weight and tolerance must be ≥ 0, window ≥ 1".into()));
    }
    let model = LayerModel::new(mesh)?;
    let mut x = xy(&mesh.points);
    let topology = AirTopology::from_mesh(mesh)?;
    let regions = mesh_cells::cell_regions(mesh).map_err(LayerDriverError::Input)?;
    let existing_air: Vec<[usize; 3]> = (0..mesh.cell_count())
        .filter(|&c| regions[c] == Some(Region::Air) && mesh.cell_types[c] == CellType::Triangle)
        .map(|c| {
            let v = mesh.cell(c);
            [v[0], v[1], v[2]]
        })
        .collect();
    let mut air = if existing_air.is_empty() { air_triangles(&x, &topology)? } else { existing_air };

    let (mut targets, _, _, _) = model.adapted_targets(&x, false);
    let layer_rest = model.rest_inverses(&targets)?;
    let mut problem = build_problem(&model, &layer_rest, &air, &x, options)?;
    let n_layer = model.simplices.len();
    let mut air_reference_shape = air_quality(&x, &air).min_shape;
    let mut monitor = ConvergenceMonitor::new(options.window, options.tolerance);
    let mut history = Vec::new();
    let mut air_rebuilds = 0;
    let mut final_energy = problem.energy(&x);

    for iteration in 0..options.max_iterations {
        let driver_clock = Instant::now();
        // (1) Air rebuild when its worst triangle degraded.
        let shape = air_quality(&x, &air).min_shape;
        let mut air_rebuilt = false;
        if iteration > 0 && shape < options.air_rebuild_fraction * air_reference_shape {
            // A failed rebuild (fronts nearly touching) keeps the old, still valid air mesh.
            if let Ok(fresh) = air_triangles(&x, &topology) {
                let current_rest: Vec<Mat<2>> = problem.rest_inverses()[..n_layer].to_vec();
                air = fresh;
                problem = build_problem(&model, &current_rest, &air, &x, options)?;
                air_reference_shape = air_quality(&x, &air).min_shape;
                air_rebuilds += 1;
                air_rebuilt = true;
            }
        }
        // (2) Eq. 2.
        let (adapted, mean_ratio, min_ratio, scaled) = model.adapted_targets(&x, options.adapt_heights);
        if options.adapt_heights {
            let rest = model.rest_inverses(&adapted)?;
            for (f, t) in rest.into_iter().enumerate() {
                problem.set_rest_inverse(f, t)?;
            }
            targets = adapted;
        }
        // (3) Air rest shapes and weights.
        let air_ids: Vec<usize> = (n_layer..n_layer + air.len()).collect();
        problem.reset_rest_shapes_to_current(&air_ids, &x)?;
        let layer_energy = problem.energy_of(&x, 0..n_layer);
        let air_weight = if air.is_empty() { 0.0 } else { options.air_weight * layer_energy / air.len() as f64 };
        for &f in &air_ids {
            problem.set_weight(f, air_weight)?;
        }
        let driver_seconds = driver_clock.elapsed().as_secs_f64();
        // (4) One solver iteration (Err if the guarantee were ever violated).
        let report = problem.iterate(&mut x)?;
        final_energy = report.energy_after;
        let worst = report.worst.min_volume_ratio_simplex;
        let record = LayerIteration {
            iteration,
            report,
            layer_energy,
            air_weight,
            air_triangles: air.len(),
            air_rebuilt,
            air_min_shape: shape,
            worst_cell: model.simplex_cell.get(worst).copied(),
            scaled_first_height: scaled,
            mean_height_ratio: mean_ratio,
            min_height_ratio: min_ratio,
            driver_seconds,
        };
        progress(&record);
        history.push(record);
        // (5) Convergence.
        if monitor.record(&report) {
            break;
        }
    }

    // The grown mesh: positions, final targets, final air mesh.
    let mut out = mesh.clone();
    for (p, q) in out.points.iter_mut().zip(&x) {
        p[0] = q[0];
        p[1] = q[1];
    }
    let mut width = out.cell_float(names::TARGET_WIDTH).map(<[f64]>::to_vec).unwrap_or_default();
    let mut height = out.cell_float(names::TARGET_HEIGHT).map(<[f64]>::to_vec).unwrap_or_default();
    for (cell, t) in model.cells.iter().zip(&targets) {
        width[2 * cell.mesh_cell] = t[0];
        width[2 * cell.mesh_cell + 1] = t[1];
        height[cell.mesh_cell] = t[2];
    }
    out.cell_data.insert(names::TARGET_WIDTH.into(), Array::Float { components: 2, values: width });
    out.cell_data.insert(names::TARGET_HEIGHT.into(), Array::Float { components: 1, values: height });
    mesh_cells::retain_cells(&mut out, |c| regions[c] != Some(Region::Air));
    for t in &air {
        mesh_cells::push_tagged_cell(&mut out, CellType::Triangle, t, CellTags::volume(Region::Air));
    }
    out.parameters.insert(parameter::ITERATION.into(), history.len() as f64);
    out.parameters.insert(parameter::ENERGY.into(), final_energy);
    let summary = LayerRunSummary {
        iterations: history.len(),
        converged: monitor.converged(),
        air_rebuilds,
        final_energy,
        history,
    };
    Ok((out, summary))
}
