//! The rigid-mapping iteration of a 2D layered mesh (paper §4, DESIGN.md "Math" and "Decisions"):
//! the layers and the air mesh form one [`RigidMappingProblem`]; each iteration
//!
//! 1. adapts every wall segment's target column height by eq. 2 (first height kept, the growth
//!    ratio solved for — [`crate::iterate::adaptive_height`]), no higher than the room the column has
//!    ([`crate::iterate::room_cap`]), re-derives the target widths at the new heights from the width
//!    profile bl-target gave and pulls them towards the widths the levels have ([`adapt_widths`]),
//! 2. resets the air simplices' rest shapes to their current shapes and weighs each air simplex
//!    η·E_layers/|F_A| (scaffold-mapping style, so the air matters whatever the mesh size),
//! 3. runs one local/global step with the flip-free line search,
//! 4. rebuilds the air mesh (CDT of the fronts and the frame at the current positions) when its
//!    worst triangle has degraded, which redoes the symbolic factorisation.
//!
//! Fixed: the wall vertices (level 0) and the frame; every other layer point moves.

use crate::iterate::adaptive_height::{adapted_total_height, heights_for_total};
use crate::layered::layer_heights::LayerHeights;
use crate::air::air_mesh_2d::{air_quality, air_triangles, AirMeshError, AirTopology};
use crate::room::available_height::column_rooms;
use crate::formats::{names, parameter, Array, CellType, Mesh, Region};
use crate::layered::layer_stack::{layer_stacks, LayerStacks};
use crate::layered::mesh_cells::{self, CellTags};
use crate::layered::cell_topology::QUAD_CORNER_TRIANGLES;
use crate::iterate::room_cap::{self, RoomMeasure};
use crate::solver::rigid_mapping::rest_inverse_from_points;
use crate::solver::simplex::edge_matrix_of_points;
use crate::solver::{ConvergenceMonitor, IterationReport, Mat, RigidMappingProblem, SolverError, SolverOptions};
use rayon::prelude::*;
use std::fmt;
use std::time::Instant;

/// How the layer simplices are weighted in the energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerWeighting {
    /// Every simplex counts equally (the paper, §4.2.1).
    Unweighted,
    /// The authors' code: (Â^0.3 + Â^−0.3)/2 of the target area normalised by its mean.
    AreaPower,
}

/// Tunables of the iteration (bl-iterate's flags).
#[derive(Clone, Debug, PartialEq)]
pub struct IterateOptions {
    pub max_iterations: usize,
    /// Stop when the relative energy decrease averaged over the last 10 iterations is below this.
    pub tolerance: f64,
    /// η: the air mesh weighs η × the layer energy in total.
    pub air_weight: f64,
    /// Eq. 2 on (the target height follows the current height) or off (static ideal target).
    pub adapt_heights: bool,
    /// Rebuild the air mesh when its worst shape quality falls below this fraction of its value
    /// right after the last rebuild.
    pub air_rebuild_ratio: f64,
    pub layer_weighting: LayerWeighting,
    /// Extra weight of the first layer's simplices (1 = the paper), to hold the first height
    /// that y+ depends on. Default 10, measured on IMR (29 layers, converged): first heights
    /// within ±10% on 95.7% of the segments instead of 89.0%, max quad skewness 0.8871 instead of
    /// 0.8869, 54 iterations instead of 75; 100 gives 100% but lowers the median height.
    pub first_layer_weight: f64,
    /// Pull the target widths towards the current ones each iteration ([`adapt_widths`]; with
    /// `adapt_heights`, which recomputes the targets).
    pub adapt_widths: bool,
    /// Cap eq. 2's target height per column at the room it has ([`crate::iterate::room_cap`]); None: the
    /// paper (every column aims at V_ideal).
    pub room_cap: Option<RoomMeasure>,
    pub solver: SolverOptions,
}

impl Default for IterateOptions {
    fn default() -> Self {
        IterateOptions {
            max_iterations: 1000,
            tolerance: 1e-4,
            air_weight: 1e-3,
            adapt_heights: true,
            air_rebuild_ratio: 0.5,
            layer_weighting: LayerWeighting::Unweighted,
            first_layer_weight: 10.0,
            room_cap: Some(RoomMeasure::Ray),
            adapt_widths: true,
            solver: SolverOptions::default(),
        }
    }
}

/// Window of the convergence test (iterations).
pub const CONVERGENCE_WINDOW: usize = 10;

/// One iteration, as printed on stderr and written to the `--log` CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationRecord {
    pub iteration: usize,
    /// Total energy (layers + weighted air) after the step, with this iteration's targets.
    pub energy: f64,
    /// Layer energy after the step, estimated as E / (1 + 4η): each air simplex weighs
    /// η·E_layers/|F_A| and starts the iteration at its minimum energy 4 (2·dimension).
    pub layer_energy: f64,
    pub relative_decrease: f64,
    pub step: f64,
    pub max_step: f64,
    /// What set the largest flip-free step: "layer", "air" or "" (nothing would invert).
    pub step_limited_by: &'static str,
    /// Smallest det J (current area / target area) over the layer simplices.
    pub worst_layer_ratio: f64,
    /// Column heights (top of the regular layers) / ideal: min and median over the segments.
    pub min_height_ratio: f64,
    pub median_height_ratio: f64,
    /// Non-positive simplices after the step (the guarantee: always 0).
    pub non_positive: usize,
    pub air_triangles: usize,
    pub air_rebuilt: bool,
    pub seconds_local: f64,
    pub seconds_assembly: f64,
    pub seconds_factorization: f64,
    pub seconds_solve: f64,
    pub seconds_line_search: f64,
    /// Target update, air weights and rebuild decisions: the driver's own share.
    pub seconds_driver: f64,
    pub seconds_total: f64,
}

impl IterationRecord {
    pub const CSV_HEADER: &'static str = "iteration,energy,layer_energy,relative_decrease,step,max_step,step_limited_by,worst_layer_ratio,min_height_ratio,median_height_ratio,non_positive,air_triangles,air_rebuilt,seconds_local,seconds_assembly,seconds_factorization,seconds_solve,seconds_line_search,seconds_driver,seconds_total";

    pub fn csv_row(&self) -> String {
        format!(
            "{},{:e},{:e},{:e},{:e},{:e},{},{:e},{:.6},{:.6},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            self.iteration,
            self.energy,
            self.layer_energy,
            self.relative_decrease,
            self.step,
            self.max_step,
            self.step_limited_by,
            self.worst_layer_ratio,
            self.min_height_ratio,
            self.median_height_ratio,
            self.non_positive,
            self.air_triangles,
            self.air_rebuilt as u8,
            self.seconds_local,
            self.seconds_assembly,
            self.seconds_factorization,
            self.seconds_solve,
            self.seconds_line_search,
            self.seconds_driver,
            self.seconds_total
        )
    }
}

/// The iterated mesh and how it got there.
#[derive(Clone, Debug)]
pub struct IterateOutcome {
    pub mesh: Mesh,
    pub history: Vec<IterationRecord>,
    pub converged: bool,
    /// Segments whose final target column was lower than N·α, so the first height was scaled.
    pub segments_with_scaled_first_height: usize,
    pub air_rebuilds: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub enum IterateError {
    /// The input lacks what this stage needs (exit 2).
    BadInput(String),
    /// The solver failed (exit 1); the positivity guarantee is among these.
    Solver(SolverError),
    Air(AirMeshError),
}

impl fmt::Display for IterateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IterateError::BadInput(m) => f.write_str(m),
            IterateError::Solver(e) => write!(f, "{e}"),
            IterateError::Air(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for IterateError {}

impl From<SolverError> for IterateError {
    fn from(e: SolverError) -> Self {
        IterateError::Solver(e)
    }
}

/// The target of one layer simplex: which column cell it belongs to and which corner triangle.
#[derive(Clone, Copy, Debug)]
struct LayerSimplex {
    stack: usize,
    layer: usize,
    /// Quad vertex positions used (indices into the trapezoid corners), or the 3 triangle corners.
    corners: [usize; 3],
    triangle_cell: bool,
}

/// Width of a column's target as a function of height above the wall: piecewise linear through
/// the widths bl-target gave at its level heights.
#[derive(Clone, Debug)]
struct WidthProfile {
    heights: Vec<f64>,
    widths: Vec<f64>,
}

impl WidthProfile {
    fn at(&self, z: f64) -> f64 {
        let h = &self.heights;
        let w = &self.widths;
        let n = h.len();
        let k = match h.iter().position(|&hk| hk > z) {
            Some(0) => 1,
            Some(k) => k,
            None => n - 1,
        };
        let (z0, z1, w0, w1) = (h[k - 1], h[k], w[k - 1], w[k]);
        let t = if z1 > z0 { (z - z0) / (z1 - z0) } else { 0.0 };
        // Above the profile (layers grown past their initial height) a narrowing column's
        // extrapolated width reaches 0: a degenerate rest shape, and bl-iterate stopped with
        // "rest shape of simplex K has non-positive volume" (issue 7, random geometry). Keep a
        // sliver instead.
        let widest = w.iter().copied().fold(0.0, f64::max);
        (w0 + t * (w1 - w0)).max(1e-3 * widest)
    }
}

/// Runs the iteration to convergence (or `max_iterations`), calling `on_iteration` after each.
pub fn iterate_layers(
    input: &Mesh,
    options: &IterateOptions,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> Result<IterateOutcome, IterateError> {
    let bad = |m: String| IterateError::BadInput(m);
    if input.dimension != 2 {
        return Err(bad(format!("bl-iterate handles 2D meshes, this one has dimension {}", input.dimension)));
    }
    let spec = LayerHeights::from_parameters(input).map_err(|e| bad(e.message))?;
    let stacks = layer_stacks(input).map_err(bad)?;
    if stacks.regular_layers != spec.layers {
        return Err(bad(format!(
            "the mesh has {} regular layers but its parameters say {}",
            stacks.regular_layers, spec.layers
        )));
    }
    let profiles = width_profiles(input, &stacks)?;
    let regions = mesh_cells::cell_regions(input).map_err(bad)?;
    let topology = AirTopology::from_mesh(input).map_err(IterateError::Air)?;

    let mut x: Vec<[f64; 2]> = input.points.iter().map(|p| [p[0], p[1]]).collect();
    let layer_simplices = layer_simplices(input, &stacks);
    let layer_vertex_ids: Vec<[usize; 3]> = layer_simplices
        .iter()
        .map(|s| {
            let cell = input.cell(stacks.stacks[s.stack].cells[s.layer]);
            s.corners.map(|c| cell[c])
        })
        .collect();
    let mut air: Vec<[usize; 3]> = (0..input.cell_count())
        .filter(|&c| regions[c] == Some(Region::Air) && input.cell_types[c] == CellType::Triangle)
        .map(|c| {
            let v = input.cell(c);
            [v[0], v[1], v[2]]
        })
        .collect();
    if air.is_empty() {
        return Err(bad("the mesh has no air triangles (run bl-airmesh first)".into()));
    }
    let fixed = fixed_vertices(input, &regions, &layer_vertex_ids, &air)?;

    let ideal_total = spec.ideal_total_height();
    let column_caps: Vec<f64> = if let Some(measure) = options.room_cap {
        let rooms = column_rooms(input, &x, &stacks, &spec, measure == RoomMeasure::Medial).map_err(bad)?;
        room_cap::column_caps(input, &x, &stacks, &spec, &rooms, measure)
    } else {
        vec![ideal_total; stacks.stacks.len()]
    };
    let heights = initial_heights(input, &stacks)?;
    let mut targets: Vec<Vec<Trapezoid>> =
        heights.iter().zip(&profiles).map(|(h, p)| column_targets(h, p)).collect();
    let mut base_weights = layer_weights(&layer_simplices, &targets, options.layer_weighting);
    for (w, s) in base_weights.iter_mut().zip(&layer_simplices) {
        if s.layer == 0 {
            *w *= options.first_layer_weight;
        }
    }
    let mut problem = build_problem(&layer_vertex_ids, &air, &layer_simplices, &targets, &base_weights, &x, &fixed, options)?;
    let mut quality_after_rebuild = air_quality(&x, &air).min_shape;
    let mut history: Vec<IterationRecord> = Vec::new();
    let mut convergence = ConvergenceMonitor::new(CONVERGENCE_WINDOW, options.tolerance);
    let mut converged = false;
    let mut air_rebuilds = 0;
    let mut scaled = 0;
    let n_layer = layer_simplices.len();
    let mut air_simplices: Vec<usize> = (n_layer..n_layer + air.len()).collect();
    let mut layer_energy = problem.energy_of(&x, 0..n_layer);

    for iteration in 1..=options.max_iterations {
        let started = Instant::now();
        // 1. targets: eq. 2 per column, widths from the profile at the new heights
        if options.adapt_heights {
            let updated: Vec<(Vec<f64>, bool)> = stacks
                .stacks
                .par_iter()
                .zip(&column_caps)
                .map(|(stack, &cap)| {
                    // eq. 2 as in the paper, then no higher than the column's room: aiming eq. 2
                    // at the room instead, √(V·A), pushed the columns that lag below their room
                    // less (IMR: 5th percentile of height / A 0.68 instead of 0.73)
                    let current = column_height(input, &x, stack, spec.layers);
                    heights_for_total(&spec, adapted_total_height(current, ideal_total).min(cap))
                })
                .collect();
            scaled = updated.iter().filter(|(_, was_scaled)| *was_scaled).count();
            targets = updated.par_iter().zip(&profiles).map(|((h, _), p)| column_targets(h, p)).collect();
            if options.adapt_widths {
                adapt_widths(&mut targets, input, &stacks, &x);
            }
            let rests: Vec<Mat<2>> = layer_simplices
                .par_iter()
                .map(|s| edge_matrix_of_points(&rest_triangle(s, &targets)))
                .collect();
            problem.set_rest_edges(0, &rests)?;
        }
        // 2. air: rest shape = current shape, weight relative to the layer energy, estimated
        //    from the previous step's total (see `IterationRecord::layer_energy`; the targets
        //    moved a little since): a scale factor needs no extra energy evaluation.
        problem.reset_rest_shapes_to_current(&air_simplices, &x)?;
        let air_each = options.air_weight * layer_energy / air.len() as f64;
        for &f in &air_simplices {
            problem.set_weight(f, air_each)?;
        }
        let driver_seconds = started.elapsed().as_secs_f64();
        // 3. one local/global step with the flip-free line search
        let report: IterationReport = problem.iterate(&mut x)?;
        if report.non_positive != 0 {
            return Err(SolverError::PositivityViolated { count: report.non_positive }.into());
        }
        // 4. rebuild the air mesh when it has degraded
        let rebuild_start = Instant::now();
        let quality = air_quality(&x, &air);
        let mut air_rebuilt = false;
        if quality.min_shape < options.air_rebuild_ratio * quality_after_rebuild {
            // A rebuild that fails (near-coincident front points, say) keeps the current air
            // mesh: it is still valid, since every air triangle stayed positive.
            if let Ok(rebuilt) = air_triangles(&x, &topology) {
                air = rebuilt;
                problem = build_problem(&layer_vertex_ids, &air, &layer_simplices, &targets, &base_weights, &x, &fixed, options)?;
                air_simplices = (n_layer..n_layer + air.len()).collect();
                air_rebuilt = true;
                air_rebuilds += 1;
            }
            quality_after_rebuild = air_quality(&x, &air).min_shape;
        }
        layer_energy = report.energy_after / (1.0 + 4.0 * options.air_weight);
        let (min_ratio, median_ratio) = height_ratios(input, &x, &stacks, spec.layers, ideal_total);
        let t = &report.timings;
        let record = IterationRecord {
            iteration,
            energy: report.energy_after,
            layer_energy,
            relative_decrease: report.relative_decrease(),
            step: report.step,
            max_step: report.max_step,
            step_limited_by: match report.max_step_simplex {
                Some(f) if f < n_layer => "layer",
                Some(_) => "air",
                None => "",
            },
            worst_layer_ratio: worst_layer_ratio(&layer_vertex_ids, &layer_simplices, &targets, &x),
            min_height_ratio: min_ratio,
            median_height_ratio: median_ratio,
            non_positive: report.non_positive,
            air_triangles: air.len(),
            air_rebuilt,
            seconds_local: t.local_step,
            seconds_assembly: t.assembly,
            seconds_factorization: t.factorization,
            seconds_solve: t.solve,
            seconds_line_search: t.line_search,
            seconds_driver: driver_seconds + rebuild_start.elapsed().as_secs_f64(),
            seconds_total: started.elapsed().as_secs_f64(),
        };
        on_iteration(&record);
        let decrease = record.relative_decrease;
        history.push(record);
        if convergence.record_decrease(decrease) {
            converged = true;
            break;
        }
    }

    let mesh = output_mesh(input, &x, &air, &stacks, &targets, &history)?;
    Ok(IterateOutcome { mesh, history, converged, segments_with_scaled_first_height: scaled, air_rebuilds })
}

/// The target heights bl-target stored, per stack and layer (N + 1 values).
fn initial_heights(mesh: &Mesh, stacks: &LayerStacks) -> Result<Vec<Vec<f64>>, IterateError> {
    let h = mesh.cell_float(names::TARGET_HEIGHT).ok_or_else(|| {
        IterateError::BadInput("no 'target_height' cell array (run bl-target first)".into())
    })?;
    Ok(stacks.stacks.iter().map(|s| s.cells.iter().map(|&c| h[c]).collect()).collect())
}

/// Each column's width profile w(z) from bl-target's widths and heights.
fn width_profiles(mesh: &Mesh, stacks: &LayerStacks) -> Result<Vec<WidthProfile>, IterateError> {
    let w = mesh.cell_float(names::TARGET_WIDTH).ok_or_else(|| {
        IterateError::BadInput("no 'target_width' cell array (run bl-target first)".into())
    })?;
    let h = mesh.cell_float(names::TARGET_HEIGHT).ok_or_else(|| {
        IterateError::BadInput("no 'target_height' cell array (run bl-target first)".into())
    })?;
    let mut profiles = Vec::with_capacity(stacks.stacks.len());
    for stack in &stacks.stacks {
        let mut heights = vec![0.0];
        let mut widths = vec![w[2 * stack.cells[0]]];
        for &c in &stack.cells {
            let (bottom, top, height) = (w[2 * c], w[2 * c + 1], h[c]);
            if !(height > 0.0) || !(bottom >= 0.0) || !(top > 0.0) || !height.is_finite() || !top.is_finite() {
                return Err(IterateError::BadInput(format!(
                    "cell {c} has target width ({bottom}, {top}) and height {height}"
                )));
            }
            // where neighbouring cells disagree on the shared level, take the mean
            let last = widths.len() - 1;
            widths[last] = 0.5 * (widths[last] + bottom);
            heights.push(heights[last] + height);
            widths.push(top);
        }
        profiles.push(WidthProfile { heights, widths });
    }
    Ok(profiles)
}

/// The corner triangles of every layer cell: 4 per quad (both diagonal splits), 1 per virtual
/// segment's first-layer triangle.
fn layer_simplices(mesh: &Mesh, stacks: &LayerStacks) -> Vec<LayerSimplex> {
    let mut out = Vec::new();
    for (s, stack) in stacks.stacks.iter().enumerate() {
        for (k, &c) in stack.cells.iter().enumerate() {
            match mesh.cell_types[c] {
                CellType::Triangle => {
                    out.push(LayerSimplex { stack: s, layer: k, corners: [0, 1, 2], triangle_cell: true })
                }
                _ => {
                    for corners in QUAD_CORNER_TRIANGLES {
                        out.push(LayerSimplex { stack: s, layer: k, corners, triangle_cell: false });
                    }
                }
            }
        }
    }
    out
}

/// The target of one layer cell: a symmetric trapezoid.
#[derive(Clone, Copy, Debug)]
struct Trapezoid {
    bottom: f64,
    top: f64,
    height: f64,
}

/// e of the width adaptation ([`adapt_widths`]). Measured on the pipelines' cases, quad skewness
/// p99 for e = 0 / 0.25 / 0.3 / 0.35 / 0.4 / 0.5: crmhl 0.573 / 0.591 / 0.597 / 0.595 / 0.607 /
/// 0.612, bunny 0.605 / 0.601 / 0.601 / 0.598 / 0.597 / 0.589, IMR 0.573 / 0.550 / 0.545 / 0.541 /
/// 0.542 / 0.546, twocube 0.521 / 0.509 / 0.508 / 0.507 / 0.502 / 0.494: 0.35 is where all four
/// stay at or below 0.6. IMR converges in 34 iterations instead of 47.
pub const WIDTH_ADAPTATION_EXPONENT: f64 = 0.35;

/// The retention layer's target height is at least this fraction of its bottom width (the front
/// edge under it). bl-retain removes the retention layers, and the gap they leave between two
/// fronts that met is all the room the isotropic fill gets: its triangles reach 20° only where the
/// gap is ≳ 0.2 × the front edge (base angle atan(2·gap/edge)). Where the layers are compressed, β
/// × the last layer's height was far less (IMR's notch: gaps of 0.03 under edges of 0.4, fill
/// angles down to 4.8°). Measured with [`crate::iterate::room_cap::NO_ROOM_FRACTION`]: fill triangles
/// below 20° on IMR 19 → 3, crmhl 14 → 12, twocube 4 → 0.
pub const RETENTION_HEIGHT_PER_WIDTH: f64 = 0.5;

/// The target trapezoids of a column with the given layer heights (the last one the retention
/// layer): widths read off the column's width profile at the level heights.
fn column_targets(heights: &[f64], profile: &WidthProfile) -> Vec<Trapezoid> {
    let mut z = 0.0;
    let mut bottom = profile.at(0.0);
    let last = heights.len() - 1;
    heights
        .iter()
        .enumerate()
        .map(|(k, &height)| {
            let height = if k == last { height.max(RETENTION_HEIGHT_PER_WIDTH * bottom) } else { height };
            z += height;
            let top = profile.at(z);
            let t = Trapezoid { bottom, top, height };
            bottom = top;
            t
        })
        .collect()
}

/// Target widths pulled towards the widths the levels have: w_target ← w^e · w_profile^(1−e) at
/// the top of every cell (the next cell's bottom is the same level), e =
/// [`WIDTH_ADAPTATION_EXPONENT`]. The width profile comes from the wall alone (its offset curve);
/// where the layers of two walls meet, in a notch or a gap, the level lines are cut short and a
/// width they cannot have shears the columns sideways, as eq. 2 avoids for heights.
fn adapt_widths(targets: &mut [Vec<Trapezoid>], mesh: &Mesh, stacks: &LayerStacks, x: &[[f64; 2]]) {
    let e = WIDTH_ADAPTATION_EXPONENT;
    targets.par_iter_mut().zip(&stacks.stacks).for_each(|(column, stack)| {
        for k in 0..column.len() {
            let (_, top) = stack.wall_and_top(mesh, k);
            let width = ((x[top[0]][0] - x[top[1]][0]).powi(2) + (x[top[0]][1] - x[top[1]][1]).powi(2)).sqrt();
            let adapted = width.powf(e) * column[k].top.powf(1.0 - e);
            column[k].top = adapted;
            if let Some(next) = column.get_mut(k + 1) {
                next.bottom = adapted;
            }
        }
    });
}

/// Rest coordinates of a layer simplex: its cell's target trapezoid (bottom width centred on the
/// origin, top width at height h), restricted to the simplex's corners.
fn rest_triangle(s: &LayerSimplex, targets: &[Vec<Trapezoid>]) -> [[f64; 2]; 3] {
    let Trapezoid { bottom, top, height: h } = targets[s.stack][s.layer];
    if s.triangle_cell {
        // (i_0, j_1, i_1): apex on the wall, the top edge from i_1 (left) to j_1 (right)
        return [[0.0, 0.0], [0.5 * top, h], [-0.5 * top, h]];
    }
    let corners = [[-0.5 * bottom, 0.0], [0.5 * bottom, 0.0], [0.5 * top, h], [-0.5 * top, h]];
    s.corners.map(|c| corners[c])
}

fn layer_weights(
    simplices: &[LayerSimplex],
    targets: &[Vec<Trapezoid>],
    weighting: LayerWeighting,
) -> Vec<f64> {
    match weighting {
        LayerWeighting::Unweighted => vec![1.0; simplices.len()],
        LayerWeighting::AreaPower => {
            let areas: Vec<f64> = simplices
                .iter()
                .map(|s| {
                    let [a, b, c] = rest_triangle(s, targets);
                    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
                })
                .collect();
            let mean = areas.iter().sum::<f64>() / areas.len() as f64;
            areas.iter().map(|a| ((a / mean).powf(0.3) + (a / mean).powf(-0.3)) / 2.0).collect()
        }
    }
}

/// Wall vertices (level 0), frame vertices and points no simplex uses are fixed.
fn fixed_vertices(
    mesh: &Mesh,
    regions: &[Option<Region>],
    layer: &[[usize; 3]],
    air: &[[usize; 3]],
) -> Result<Vec<bool>, IterateError> {
    let level = mesh
        .point_int(names::LEVEL)
        .ok_or_else(|| IterateError::BadInput("no 'level' point array (run bl-initial first)".into()))?;
    let mut used = vec![false; mesh.point_count()];
    for t in layer.iter().chain(air) {
        for &v in t {
            used[v] = true;
        }
    }
    let mut fixed: Vec<bool> = (0..mesh.point_count()).map(|p| level[p] == 0 || !used[p]).collect();
    for c in 0..mesh.cell_count() {
        if matches!(regions[c], Some(Region::FarField | Region::Boundary | Region::Wall)) {
            for &v in mesh.cell(c) {
                fixed[v] = true;
            }
        }
    }
    Ok(fixed)
}

#[allow(clippy::too_many_arguments)]
fn build_problem(
    layer_ids: &[[usize; 3]],
    air: &[[usize; 3]],
    layer_simplices: &[LayerSimplex],
    targets: &[Vec<Trapezoid>],
    base_weights: &[f64],
    x: &[[f64; 2]],
    fixed: &[bool],
    options: &IterateOptions,
) -> Result<RigidMappingProblem<2>, IterateError> {
    let mut simplices: Vec<[usize; 3]> = layer_ids.to_vec();
    simplices.extend_from_slice(air);
    let mut rest: Vec<Mat<2>> = Vec::with_capacity(simplices.len());
    for (f, s) in layer_simplices.iter().enumerate() {
        let r = rest_triangle(s, targets);
        rest.push(rest_inverse_from_points(&r).ok_or_else(|| {
            IterateError::BadInput(format!("layer simplex {f} has a degenerate target"))
        })?);
    }
    for (a, t) in air.iter().enumerate() {
        let r = t.map(|v| x[v]);
        rest.push(rest_inverse_from_points(&r).ok_or_else(|| {
            IterateError::Air(AirMeshError::Inverted { triangle: air[a] })
        })?);
    }
    let mut weights = base_weights.to_vec();
    weights.extend(std::iter::repeat_n(0.0, air.len()));
    Ok(RigidMappingProblem::new(&simplices, rest, weights, fixed.to_vec(), options.solver)?)
}

/// V_current of eq. 2: mean distance from the segment's wall vertices to the top of its regular
/// layers (level N).
fn column_height(mesh: &Mesh, x: &[[f64; 2]], stack: &crate::layered::layer_stack::Stack, layers: usize) -> f64 {
    let (wall, top) = stack.wall_and_top(mesh, layers - 1);
    let d = |a: usize, b: usize| ((x[a][0] - x[b][0]).powi(2) + (x[a][1] - x[b][1]).powi(2)).sqrt();
    0.5 * (d(wall[0], top[0]) + d(wall[1], top[1]))
}

fn height_ratios(mesh: &Mesh, x: &[[f64; 2]], stacks: &LayerStacks, layers: usize, ideal: f64) -> (f64, f64) {
    let mut r: Vec<f64> = stacks.stacks.par_iter().map(|s| column_height(mesh, x, s, layers) / ideal).collect();
    r.sort_by(f64::total_cmp);
    (r[0], r[r.len() / 2])
}

/// Smallest det J = current area / target area over the layer simplices.
fn worst_layer_ratio(
    ids: &[[usize; 3]],
    simplices: &[LayerSimplex],
    targets: &[Vec<Trapezoid>],
    x: &[[f64; 2]],
) -> f64 {
    let area = |[a, b, c]: [[f64; 2]; 3]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    ids.par_iter()
        .zip(simplices)
        .map(|(t, s)| area(t.map(|v| x[v])) / area(rest_triangle(s, targets)))
        .reduce(|| f64::INFINITY, f64::min)
}

/// The input with the iterated positions, the final air mesh and the final targets.
fn output_mesh(
    input: &Mesh,
    x: &[[f64; 2]],
    air: &[[usize; 3]],
    stacks: &LayerStacks,
    targets: &[Vec<Trapezoid>],
    history: &[IterationRecord],
) -> Result<Mesh, IterateError> {
    let mut mesh = input.clone();
    for (p, q) in mesh.points.iter_mut().zip(x) {
        *p = [q[0], q[1], 0.0];
    }
    if let (Some(w), Some(h)) = (mesh.cell_float(names::TARGET_WIDTH), mesh.cell_float(names::TARGET_HEIGHT)) {
        let (mut w, mut h) = (w.to_vec(), h.to_vec());
        for (stack, column) in stacks.stacks.iter().zip(targets) {
            for (&c, t) in stack.cells.iter().zip(column) {
                w[2 * c] = if mesh.cell_types[c] == CellType::Triangle { 0.0 } else { t.bottom };
                w[2 * c + 1] = t.top;
                h[c] = t.height;
            }
        }
        mesh.cell_data.insert(names::TARGET_WIDTH.into(), Array::Float { components: 2, values: w });
        mesh.cell_data.insert(names::TARGET_HEIGHT.into(), Array::Float { components: 1, values: h });
    }
    let regions = mesh_cells::cell_regions(&mesh).map_err(IterateError::BadInput)?;
    mesh_cells::retain_cells(&mut mesh, |c| regions[c] != Some(Region::Air));
    for t in air {
        mesh_cells::push_tagged_cell(&mut mesh, CellType::Triangle, t, CellTags::volume(Region::Air));
    }
    let done = mesh.parameters.get(parameter::ITERATION).copied().unwrap_or(0.0);
    mesh.parameters.insert(parameter::ITERATION.into(), done + history.len() as f64);
    if let Some(last) = history.last() {
        mesh.parameters.insert(parameter::ENERGY.into(), last.energy);
    }
    Ok(mesh)
}
