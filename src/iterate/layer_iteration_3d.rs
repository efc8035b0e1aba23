//! The 3D side of the layer iteration ([`crate::iterate::layer_iteration`]): the layer cells are
//! prisms (wedges) on the wall triangles, measured by their 18 split tets
//! ([`WEDGE_SPLIT_TETS`]), and each aims at its wall triangle extruded along the triangle's normal
//! by the layer's target height. The air is the mesh of tetrahedra the input carries.
//!
//! Not measured in 3D yet: the room in front of a facet (so no room cap: the iteration refuses
//! one), a target that widens with height as the 2D width profile does, and an air mesher, so the
//! air mesh is never rebuilt (it stays valid: every air tet stays positive, only its quality drops).

use crate::air::air_mesh_3d::tet_shape;
use crate::formats::{names, Array, CellType, Mesh};
use crate::error::StageError;
use crate::iterate::layer_iteration::{IterationGeometry, MAX_CELL_CORNERS};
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
    pub fn new(mesh: &'a Mesh, stacks: &'a LayerStacks) -> Result<Self, StageError> {
        let mut walls = Vec::with_capacity(stacks.stacks.len());
        let mut normals = Vec::with_capacity(stacks.stacks.len());
        for stack in &stacks.stacks {
            let first = stack.cells[0];
            if let Some(&c) = stack.cells.iter().find(|&&c| mesh.cell_types[c] != CellType::Wedge) {
                return Err(StageError::bad_input(format!(
                    "layer cell {c} is a {}: 3D layers are wedges",
                    mesh.cell_types[c].name()
                )));
            }
            let [a, b, c] = WEDGE_BOTTOM.map(|k| mesh.points[mesh.cell(first)[k]]);
            let wall = [[0.0; 3], sub(b, a), sub(c, a)];
            let n = cross(wall[1], wall[2]);
            let length = norm(n);
            if !(length > 0.0) || !length.is_finite() {
                return Err(StageError::bad_input(format!("the wall triangle of layer cell {first} has no area")));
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

    fn column_caps(&self, _x: &[[f64; 3]], _measure: RoomMeasure) -> Result<Vec<f64>, StageError> {
        Err(StageError::bad_input("the room of a 3D column is not measured yet: run without a room cap (--room-cap none)"))
    }

    fn rebuild_air(&self, _x: &[[f64; 3]]) -> Option<Vec<[usize; 4]>> {
        None
    }

    /// The smallest mean ratio 12·(3V)^(2/3) / Σ edge² (1 for a regular tet, ≤ 0 inverted).
    fn air_quality(&self, x: &[[f64; 3]], air: &[[usize; 4]]) -> f64 {
        air.iter().map(|t| tet_shape(t.map(|v| x[v]))).fold(1.0, f64::min)
    }

    fn non_positive_air(&self, tet: [usize; 4]) -> StageError {
        StageError::bad_input(format!("air tetrahedron {tet:?} has non-positive volume (run bl-airmesh again)"))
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

#[cfg(test)]
mod tests {
    use crate::formats::{names, parameter, Array, CellType, Mesh, Region};
    use crate::iterate::layer_iteration::{iterate_layers, IterateOptions, IterateOutcome};
    use crate::layered::cell_topology::WEDGE_SPLIT_TETS;
    use crate::layered::layer_heights::LayerHeights;
    use crate::solver::{Dim, SimplexDim};

    const LAYERS: usize = 3;
    /// The thin initial stack's total height, against an ideal 0.1 + 0.12 + 0.144 = 0.364.
    const INITIAL_TOTAL: f64 = 0.02;
    /// Radii of the free middle sphere of the air and of the fixed far field.
    const AIR_MIDDLE: f64 = 2.5;
    const FAR_FIELD: f64 = 4.0;

    fn model() -> LayerHeights {
        LayerHeights::new(0.1, 1.2, LAYERS, 1.0).unwrap()
    }

    /// The unit octahedron's vertices and its 8 faces, each turning counter-clockwise seen from
    /// outside (right-hand normal into the fluid around it).
    fn octahedron() -> ([[f64; 3]; 6], Vec<[usize; 3]>) {
        let vertices = [[1., 0., 0.], [-1., 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.], [0., 0., -1.]];
        let mut faces = Vec::new();
        for x in [0, 1] {
            for y in [2, 3] {
                for z in [4, 5] {
                    let [a, b, c] = [vertices[x], vertices[y], vertices[z]];
                    let n = super::cross(super::sub(b, a), super::sub(c, a));
                    let outwards = super::dot(n, a) > 0.0;
                    faces.push(if outwards { [x, y, z] } else { [x, z, y] });
                }
            }
        }
        (vertices, faces)
    }

    /// The prism between the triangles `bottom` and `top` (top[k] above bottom[k]) as 3 tets,
    /// split by the order of the bottom vertices' indices so that neighbouring prisms agree on the
    /// diagonal of their shared side face.
    fn conforming_split(bottom: [usize; 3], top: [usize; 3]) -> Vec<[usize; 4]> {
        let mut order = [0, 1, 2];
        order.sort_by_key(|&k| bottom[k]);
        let split = WEDGE_SPLIT_TETS.chunks(3).find(|s| s[0][0] == order[0] && s[0][1] == order[1]).unwrap();
        let prism = [bottom[0], bottom[1], bottom[2], top[0], top[1], top[2]];
        split.iter().map(|t| t.map(|k| prism[k])).collect()
    }

    /// A prism stack on every face of the unit octahedron (3 layers and the retention layer,
    /// INITIAL_TOTAL thick), inside two shells of air tets out to a far-field octahedron.
    fn octahedron_in_air() -> Mesh {
        let model = model();
        let (vertices, faces) = octahedron();
        let columns = vertices.len();
        let levels = LAYERS + 2;
        let mut mesh = Mesh::new(3);
        let (mut level, mut column) = (Vec::new(), Vec::new());
        for (l, f) in model.level_fractions().iter().enumerate() {
            for (c, v) in vertices.iter().enumerate() {
                mesh.points.push(v.map(|x| x * (1.0 + f * INITIAL_TOTAL)));
                level.push(l as i32);
                column.push(c as i32);
            }
        }
        for radius in [AIR_MIDDLE, FAR_FIELD] {
            for v in &vertices {
                mesh.points.push(v.map(|x| x * radius));
                level.push(-1);
                column.push(-1);
            }
        }
        let at = |shell: usize, c: usize| shell * columns + c;
        let (mut region, mut layer, mut source, mut marker, mut target) = (vec![], vec![], vec![], vec![], vec![]);
        let mut push = |mesh: &mut Mesh, kind, v: &[usize], r: Region, k: i32, s: i32, m: i32, h: f64| {
            mesh.push_cell(kind, v);
            region.push(r.code());
            layer.push(k);
            source.push(s);
            marker.push(m);
            target.push(h);
        };
        for (s, f) in faces.iter().enumerate() {
            for k in 0..=LAYERS {
                let cell: Vec<usize> = (0..6).map(|i| at(k + i / 3, f[i % 3])).collect();
                let r = if k < LAYERS { Region::WallLayer } else { Region::Retention };
                push(&mut mesh, CellType::Wedge, &cell, r, k as i32, s as i32, 0, model.layer_height(k));
            }
        }
        for f in &faces {
            for shell in [levels - 1, levels] {
                for t in conforming_split(f.map(|c| at(shell, c)), f.map(|c| at(shell + 1, c))) {
                    push(&mut mesh, CellType::Tetra, &t, Region::Air, -1, -1, 0, 0.0);
                }
            }
        }
        for (s, f) in faces.iter().enumerate() {
            push(&mut mesh, CellType::Triangle, &f.map(|c| at(0, c)), Region::Wall, -1, s as i32, 1, 0.0);
            // the far field's normal points inwards, into the fluid
            let far = [at(levels + 1, f[0]), at(levels + 1, f[2]), at(levels + 1, f[1])];
            push(&mut mesh, CellType::Triangle, &far, Region::FarField, -1, -1, 2, 0.0);
        }
        let int = |values: Vec<i32>| Array::Int { components: 1, values };
        mesh.cell_data.insert(names::REGION.into(), int(region));
        mesh.cell_data.insert(names::LAYER.into(), int(layer));
        mesh.cell_data.insert(names::SOURCE.into(), int(source));
        mesh.cell_data.insert(names::MARKER.into(), int(marker));
        mesh.cell_data.insert(names::TARGET_HEIGHT.into(), Array::Float { components: 1, values: target });
        mesh.point_data.insert(names::LEVEL.into(), int(level));
        mesh.point_data.insert(names::COLUMN.into(), int(column));
        mesh.parameters.insert(parameter::FIRST_HEIGHT.into(), model.first_height);
        mesh.parameters.insert(parameter::GROWTH.into(), model.growth);
        mesh.parameters.insert(parameter::LAYERS.into(), LAYERS as f64);
        mesh.parameters.insert(parameter::RETENTION.into(), model.retention);
        mesh.validate().unwrap();
        mesh
    }

    /// Tets of the mesh that are not strictly positive (exact orient3d): the 18 split tets of
    /// every wedge and every air tet.
    fn non_positive_tets(mesh: &Mesh) -> usize {
        let positive = |p: [[f64; 3]; 4]| <Dim<3>>::exact_orientation(&p) > 0.0;
        let mut bad = 0;
        for (kind, v) in mesh.cells() {
            let tets: Vec<[usize; 4]> = match kind {
                CellType::Wedge => WEDGE_SPLIT_TETS.iter().map(|t| t.map(|k| v[k])).collect(),
                CellType::Tetra => vec![[v[0], v[1], v[2], v[3]]],
                _ => continue,
            };
            bad += tets.iter().filter(|t| !positive(t.map(|i| mesh.points[i]))).count();
        }
        bad
    }

    fn run(mesh: &Mesh, options: IterateOptions) -> IterateOutcome {
        let outcome = iterate_layers(mesh, &options, &mut |record| {
            assert_eq!(record.non_positive, 0, "{record:?}");
            assert!(record.relative_decrease >= 0.0, "the energy rose in iteration {}: {record:?}", record.iteration);
        })
        .unwrap();
        assert_eq!(non_positive_tets(&outcome.mesh), 0);
        outcome.mesh.validate().unwrap();
        outcome
    }

    #[test]
    fn prism_layers_grow_in_tetrahedral_air_and_every_tet_stays_positive() {
        let mesh = octahedron_in_air();
        assert_eq!(non_positive_tets(&mesh), 0, "the hand-made mesh itself");
        let ideal = LayerHeights::from_parameters(&mesh).unwrap().ideal_total_height();

        // static targets: one energy, so it decreases over the whole run, not only per step
        let options = IterateOptions { room_cap: None, adapt_heights: false, max_iterations: 60, ..Default::default() };
        let outcome = run(&mesh, options);
        let energies: Vec<f64> = outcome.history.iter().map(|r| r.layer_energy).collect();
        assert!(energies.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-9)), "layer energy rose: {energies:?}");
        assert!(energies[energies.len() - 1] < 0.5 * energies[0], "{energies:?}");
        let last = outcome.history.last().unwrap();
        assert!(last.min_height_ratio > 0.9, "the layers grew to {} of their ideal height", last.min_height_ratio);

        // eq. 2: the targets follow the columns, which grow from 4% of the ideal height (measured
        // along the columns, which run 55° off the face normals at the octahedron's vertices)
        let initial = INITIAL_TOTAL * model_fraction_of_level_n() / ideal;
        let options = IterateOptions { room_cap: None, max_iterations: 60, ..Default::default() };
        let outcome = run(&mesh, options);
        let first = &outcome.history[0];
        let last = outcome.history.last().unwrap();
        assert!(outcome.converged);
        assert!(first.median_height_ratio > initial && last.median_height_ratio > 0.8, "{first:?}\n{last:?}");
        // the wall is fixed, every other layer point moved outwards; air points moved, the far field not
        for (p, q) in mesh.points.iter().zip(&outcome.mesh.points) {
            let (r0, r1) = (p.iter().map(|x| x * x).sum::<f64>().sqrt(), q.iter().map(|x| x * x).sum::<f64>().sqrt());
            if r0 <= 1.0 || r0 >= FAR_FIELD {
                assert_eq!(p, q);
            } else if r0 < AIR_MIDDLE {
                assert!(r1 > r0, "point at radius {r0} moved to {r1}");
            }
        }
        // the targets eq. 2 left are written back
        let heights = outcome.mesh.cell_float(names::TARGET_HEIGHT).unwrap();
        assert!(heights.iter().zip(mesh.cell_float(names::TARGET_HEIGHT).unwrap()).any(|(a, b)| a != b));
    }

    fn model_fraction_of_level_n() -> f64 {
        model().level_fractions()[LAYERS]
    }

    #[test]
    fn a_room_cap_or_a_mesh_without_air_is_refused_in_3d() {
        let mesh = octahedron_in_air();
        let refused = iterate_layers(&mesh, &IterateOptions::default(), &mut |_| {});
        assert!(matches!(refused, Err(e) if e.is_bad_input() && e.message.contains("room")));
        let mut no_air = mesh.clone();
        let region = no_air.cell_data.get_mut(names::REGION).unwrap();
        if let Array::Int { values, .. } = region {
            for v in values.iter_mut().filter(|v| **v == Region::Air.code()) {
                *v = Region::Fill.code();
            }
        }
        let options = IterateOptions { room_cap: None, ..Default::default() };
        assert!(matches!(iterate_layers(&no_air, &options, &mut |_| {}), Err(e) if e.is_bad_input() && e.message.contains("air")));
    }
}
