//! The layer cells of a layered mesh grouped per wall segment: the stack of cells that grows from
//! one segment, indexed by layer (formats/SPEC.md §3).

use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::{layer_cell_bottom, layer_cell_top};
use std::collections::HashMap;

/// The cells of one wall segment, from the wall (layer 0) up to the retention layer (layer N).
#[derive(Clone, Debug, PartialEq)]
pub struct Stack {
    /// The wall segment (`source`).
    pub source: usize,
    /// Cell index per layer, `cells[k]` = the cell of layer k.
    pub cells: Vec<usize>,
}

impl Stack {
    /// True for a virtual (zero-length) fan segment, whose first-layer cell is a triangle.
    pub fn is_virtual(&self, mesh: &Mesh) -> bool {
        mesh.cell_types[self.cells[0]] == CellType::Triangle
    }

    /// The side edges of the column up to the top of layer `k` (k = 0..=N): for each corner of
    /// the wall segment (facet), its wall vertex and the vertex above it at the top of layer k.
    /// A fan stack's wall corners are both its one wall vertex.
    pub fn side_edges<'m>(&self, mesh: &'m Mesh, k: usize) -> impl Iterator<Item = (usize, usize)> + 'm {
        let corners = |c: usize, table: fn(CellType) -> Option<&'static [usize]>| {
            let cell = mesh.cell(c);
            table(mesh.cell_types[c]).expect("layer_stacks admits layer cells only").iter().map(move |&v| cell[v])
        };
        corners(self.cells[0], layer_cell_bottom).zip(corners(self.cells[k], layer_cell_top))
    }

    /// The two wall vertices of a 2D segment (equal for a virtual segment) and the two column
    /// points at the top of layer `k` (k = 0..=N), the top edge in the wall's direction.
    pub fn wall_and_top(&self, mesh: &Mesh, k: usize) -> ([usize; 2], [usize; 2]) {
        let mut wall = [0; 2];
        let mut top = [0; 2];
        for (i, (w, t)) in self.side_edges(mesh, k).take(2).enumerate() {
            wall[i] = w;
            top[i] = t;
        }
        (wall, top)
    }
}

/// All stacks of a layered mesh, with N (regular layers; the retention layer is layer N).
#[derive(Clone, Debug, PartialEq)]
pub struct LayerStacks {
    pub regular_layers: usize,
    pub stacks: Vec<Stack>,
}

impl LayerStacks {
    /// For each stack, the stacks sharing a wall point with it, sorted: its neighbours along the
    /// wall, and at a fan corner every copy there (coincident wall points are matched by their
    /// position in `points`).
    pub fn wall_neighbours(&self, mesh: &Mesh, points: &[[f64; 2]]) -> Vec<Vec<usize>> {
        let key = |v: usize| (points[v][0].to_bits(), points[v][1].to_bits());
        let mut at_point: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
        for (s, stack) in self.stacks.iter().enumerate() {
            let [a, b] = stack.wall_and_top(mesh, 0).0;
            at_point.entry(key(a)).or_default().push(s);
            if b != a {
                at_point.entry(key(b)).or_default().push(s);
            }
        }
        let mut neighbours = vec![Vec::new(); self.stacks.len()];
        for group in at_point.values() {
            for &s in group {
                neighbours[s].extend(group.iter().copied().filter(|&t| t != s));
            }
        }
        for n in &mut neighbours {
            n.sort_unstable();
            n.dedup();
        }
        neighbours
    }
}

/// Groups the layer cells (regions wall layer and retention) by `source` and `layer`.
/// Fails with a one-line reason when the mesh is not a complete layered mesh.
pub fn layer_stacks(mesh: &Mesh) -> Result<LayerStacks, String> {
    let region = mesh.cell_int(names::REGION).ok_or("no 'region' cell array (run bl-initial first)")?;
    let layer = mesh.cell_int(names::LAYER).ok_or("no 'layer' cell array (run bl-initial first)")?;
    let source = mesh.cell_int(names::SOURCE).ok_or("no 'source' cell array (run bl-initial first)")?;
    let is_layer_cell =
        |c: usize| region[c] == Region::WallLayer.code() || region[c] == Region::Retention.code();
    let mut top_layer = None::<usize>;
    let mut max_source = None::<usize>;
    for c in (0..mesh.cell_count()).filter(|&c| is_layer_cell(c)) {
        if layer[c] < 0 || source[c] < 0 {
            return Err(format!("layer cell {c} has layer {} and source {}", layer[c], source[c]));
        }
        let kind = mesh.cell_types[c];
        if layer_cell_bottom(kind).is_none() || kind.dimension() != mesh.dimension {
            return Err(format!("layer cell {c} is a {} in a {}D mesh", kind.name(), mesh.dimension));
        }
        top_layer = top_layer.max(Some(layer[c] as usize));
        max_source = max_source.max(Some(source[c] as usize));
    }
    let (Some(top_layer), Some(max_source)) = (top_layer, max_source) else {
        return Err("the mesh has no layer cells".into());
    };
    let mut grid = vec![vec![usize::MAX; top_layer + 1]; max_source + 1];
    for c in (0..mesh.cell_count()).filter(|&c| is_layer_cell(c)) {
        let slot = &mut grid[source[c] as usize][layer[c] as usize];
        if *slot != usize::MAX {
            return Err(format!("two cells for segment {} layer {}", source[c], layer[c]));
        }
        *slot = c;
    }
    let mut stacks = Vec::new();
    for (s, cells) in grid.into_iter().enumerate() {
        if cells.iter().all(|&c| c == usize::MAX) {
            continue; // not a wall segment (e.g. a far-field line's source id)
        }
        if let Some(k) = cells.iter().position(|&c| c == usize::MAX) {
            return Err(format!("wall segment {s} has no cell in layer {k}: the layers are truncated"));
        }
        stacks.push(Stack { source: s, cells });
    }
    Ok(LayerStacks { regular_layers: top_layer, stacks })
}
