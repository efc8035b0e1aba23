//! The 3D side of the layer iteration ([`crate::iterate::layer_iteration`]): the layer cells are
//! prisms (wedges) on the wall triangles, measured by their 18 split tets
//! ([`WEDGE_SPLIT_TETS`]), and each aims at its wall triangle extruded along the triangle's normal
//! by the layer's target height. The air is the mesh of tetrahedra the input carries.
//!
//! Not measured in 3D yet: the room in front of a facet (so no room cap: the iteration refuses
//! one), a target that widens with height as the 2D width profile does, and an air mesher, so the
//! air mesh is never rebuilt (it stays valid: every air tet stays positive, only its quality drops).

use crate::formats::{names, Array, CellType, Mesh};
use crate::iterate::layer_iteration::{IterateError, IterationGeometry, MAX_CELL_CORNERS};
use crate::iterate::room_cap::RoomMeasure;
use crate::layered::cell_topology::{WEDGE_BOTTOM, WEDGE_SPLIT_TETS};
use crate::layered::layer_stack::LayerStacks;

/// The prism layers of a 3D mesh and their targets.
pub struct LayerIteration3d<'a> {
    stacks: &'a LayerStacks,
    /// The wall triangle of each stack, relative to its first corner: [0, b − a, c − a].
    walls: Vec<[[f64; 3]; 3]>,
    /// The unit normal of each stack's wall triangle (right-hand, into the fluid).
    normals: Vec<[f64; 3]>,
    /// Target height of every stack's cells, from the wall up.
    heights: Vec<Vec<f64>>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

impl<'a> LayerIteration3d<'a> {
    /// Reads each stack's wall triangle (the bottom of its first-layer prism).
    pub fn new(mesh: &'a Mesh, stacks: &'a LayerStacks) -> Result<Self, IterateError> {
        let mut walls = Vec::with_capacity(stacks.stacks.len());
        let mut normals = Vec::with_capacity(stacks.stacks.len());
        for stack in &stacks.stacks {
            let first = stack.cells[0];
            if let Some(&c) = stack.cells.iter().find(|&&c| mesh.cell_types[c] != CellType::Wedge) {
                return Err(IterateError::BadInput(format!(
                    "layer cell {c} is a {}: 3D layers are wedges",
                    mesh.cell_types[c].name()
                )));
            }
            let [a, b, c] = WEDGE_BOTTOM.map(|k| mesh.points[mesh.cell(first)[k]]);
            let wall = [[0.0; 3], sub(b, a), sub(c, a)];
            let n = cross(wall[1], wall[2]);
            let length = norm(n);
            if !(length > 0.0) || !length.is_finite() {
                return Err(IterateError::BadInput(format!("the wall triangle of layer cell {first} has no area")));
            }
            walls.push(wall);
            normals.push(n.map(|v| v / length));
        }
        Ok(LayerIteration3d { stacks, walls, normals, heights: Vec::new() })
    }
}

impl IterationGeometry<3> for LayerIteration3d<'_> {
    const AIR_CELL: CellType = CellType::Tetra;

    fn cell_simplices(kind: CellType) -> Option<&'static [[usize; 4]]> {
        match kind {
            CellType::Wedge => Some(&WEDGE_SPLIT_TETS),
            _ => None,
        }
    }

    /// The wall triangle and the same triangle moved along its normal by the target height.
    fn rest_corners(&self, stack: usize, layer: usize, corners: &mut [[f64; 3]; MAX_CELL_CORNERS]) {
        let h = self.heights[stack][layer];
        let n = self.normals[stack];
        for (k, p) in self.walls[stack].iter().enumerate() {
            corners[k] = *p;
            corners[k + 3] = [p[0] + h * n[0], p[1] + h * n[1], p[2] + h * n[2]];
        }
    }

    /// The heights as they come: the prism's cross-section is the wall triangle's at any height.
    fn set_target_heights(&mut self, heights: &[Vec<f64>], _x: &[[f64; 3]], _adapt: bool) {
        self.heights = heights.to_vec();
    }

    fn column_caps(&self, _x: &[[f64; 3]], _measure: RoomMeasure) -> Result<Vec<f64>, IterateError> {
        Err(IterateError::BadInput("the room of a 3D column is not measured yet: run without a room cap (--room-cap none)".into()))
    }

    fn rebuild_air(&self, _x: &[[f64; 3]]) -> Option<Vec<[usize; 4]>> {
        None
    }

    /// The smallest mean ratio 12·(3V)^(2/3) / Σ edge² (1 for a regular tet, ≤ 0 inverted).
    fn air_quality(&self, x: &[[f64; 3]], air: &[[usize; 4]]) -> f64 {
        air.iter()
            .map(|t| {
                let p = t.map(|v| x[v]);
                let volume = dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0;
                let mut squares = 0.0;
                for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
                    let e = sub(p[i], p[j]);
                    squares += dot(e, e);
                }
                let scaled = (3.0 * volume.abs()).powf(2.0 / 3.0).copysign(volume);
                if squares > 0.0 {
                    12.0 * scaled / squares
                } else {
                    0.0
                }
            })
            .fold(1.0, f64::min)
    }

    fn non_positive_air(&self, tet: [usize; 4]) -> IterateError {
        IterateError::BadInput(format!("air tetrahedron {tet:?} has non-positive volume (run bl-airmesh again)"))
    }

    /// `target_height`, when the mesh has the array.
    fn write_targets(&self, mesh: &mut Mesh) {
        let Some(h) = mesh.cell_float(names::TARGET_HEIGHT) else { return };
        let mut h = h.to_vec();
        for (stack, column) in self.stacks.stacks.iter().zip(&self.heights) {
            for (&c, &height) in stack.cells.iter().zip(column) {
                h[c] = height;
            }
        }
        mesh.cell_data.insert(names::TARGET_HEIGHT.into(), Array::Float { components: 1, values: h });
    }
}
