//! bl-retain on a 3D layered mesh (the paper, §4 and §5.1, in 3D; formats/SPEC.md §3b "bl-retain
//! output"): drops the air tets, the retention layer (layer N, region 2), the outer front and any
//! fill, merges every wall vertex's level-0 copies into one wall point, drops the virtual wall
//! cells that the merge leaves without area (strip quads, fade-out and fan triangles) and writes
//! the cavity boundary — the top faces of the layer N − 1 cells at level N — as front cells
//! (region 6): triangles over real facets, fade-outs and fans, and the hexahedra's top **quads**
//! over the ridge strips, kept whole so that the fill can put one pyramid on each.
//!
//! A front face is the face of a layer cell (`layered::cell_topology::faces`, outward) whose
//! corners all lie at level N, so its right-hand normal points away from the layers. The layer
//! cells themselves keep their type and corners (only their level-0 corners are renumbered onto
//! the merged wall points; the pyramids and tets cut at a fade-out's end column contribute their
//! tets' top triangles); carried boundaries (far field, other boundaries) are unchanged.
//! Column splitting (`column_splitting`) is 2D only.

use crate::error::StageError;
use crate::formats::{names, CellType, Mesh, Region};
use crate::layered::cell_topology::faces;
use crate::layered::mesh_cells::{self, CellTags};
use std::collections::HashMap;
use std::fmt;

/// The input is not a 3D layered mesh: `why` says what is missing.
fn not_layered(why: impl fmt::Display) -> StageError {
    StageError::bad_input(format!("not a 3D layered mesh ({why}): run bl-initial/bl-iterate first"))
}

/// What bl-retain did to a 3D mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Retained3d {
    /// N: the regular layers kept (levels 0..=N).
    pub layers: usize,
    /// Level-0 copies merged into their wall point.
    pub merged_copies: usize,
    /// Virtual wall cells dropped (strip quads, fade-out and fan triangles).
    pub virtual_wall_cells: usize,
    /// Front triangles and quads written at level N.
    pub front_triangles: usize,
    pub front_quads: usize,
}

/// The 3D retain (module documentation). Points only the dropped cells used are removed and the
/// rest renumbered compactly, in their order.
pub fn retain_3d(mesh: &Mesh) -> Result<(Mesh, Retained3d), StageError> {
    let regions = mesh_cells::cell_regions(mesh).map_err(not_layered)?;
    mesh.cell_int(names::LAYER).ok_or_else(|| not_layered("no 'layer' cell array"))?;
    mesh.cell_int(names::SOURCE).ok_or_else(|| not_layered("no 'source' cell array"))?;
    let level = mesh.point_int(names::LEVEL).ok_or_else(|| not_layered("no 'level' point array"))?.to_vec();
    if let Some(i) = regions.iter().position(Option::is_none) {
        return Err(not_layered(format!("cell {i} has an unknown region")));
    }

    let mut out = mesh.clone();
    mesh_cells::retain_cells(&mut out, |i| {
        matches!(regions[i], Some(Region::WallLayer | Region::Wall | Region::FarField | Region::Boundary))
    });
    let regions: Vec<Region> = mesh_cells::cell_regions(&out).map_err(not_layered)?.into_iter().flatten().collect();
    let mut report = Retained3d::default();

    // The top level N: the highest level a regular layer cell reaches.
    let mut top = None::<i32>;
    for i in (0..out.cell_count()).filter(|&i| regions[i] == Region::WallLayer) {
        if !matches!(out.cell_types[i], CellType::Wedge | CellType::Hexahedron | CellType::Tetra | CellType::Pyramid) {
            return Err(not_layered(format!("layer cell {i} is a {}", out.cell_types[i].name())));
        }
        for &v in out.cell(i) {
            if level[v] < 0 {
                return Err(not_layered(format!("layer cell {i} has a corner (point {v}) outside every column")));
            }
            top = Some(top.map_or(level[v], |t| t.max(level[v])));
        }
    }
    let top = top.ok_or_else(|| not_layered("no wall-layer cells below the retention layer"))?;
    if let Some(&n) = mesh.parameters.get(crate::formats::parameter::LAYERS) {
        if n != f64::from(top) {
            return Err(not_layered(format!("the layer cells reach level {top}, but parameter 'layers' is {n}")));
        }
    }
    report.layers = top as usize;

    report.merged_copies = merge_wall_copies(&mut out, &regions, &level)?;
    // The wall cells the merge left without area, and layer cells it would have broken.
    let mut keep = vec![true; out.cell_count()];
    for i in 0..out.cell_count() {
        let c = out.cell(i);
        let distinct = (0..c.len()).filter(|&a| (0..a).all(|b| c[a] != c[b])).count();
        match (regions[i], out.cell_types[i]) {
            (Region::Wall, CellType::Triangle) if distinct == 3 => {}
            (Region::Wall, CellType::Quad) if distinct == 2 => keep[i] = false,
            (Region::Wall, CellType::Triangle) => keep[i] = false,
            (Region::Wall, kind) => {
                return Err(StageError::bad_input(format!(
                    "wall cell {i} ({}) has {distinct} distinct corners: neither a facet nor a strip quad (SPEC §3b)",
                    kind.name()
                )))
            }
            (_, kind) if distinct != c.len() => {
                return Err(StageError::bad_input(format!(
                    "{} {i} ({}) has a repeated corner after merging the wall copies",
                    regions[i].name(),
                    kind.name()
                )))
            }
            _ => {}
        }
    }
    report.virtual_wall_cells = keep.iter().filter(|&&k| !k).count();
    let wall_layer: Vec<bool> = regions.iter().map(|&r| r == Region::WallLayer).collect();
    mesh_cells::retain_cells(&mut out, |i| keep[i]);
    let wall_layer: Vec<bool> = wall_layer.iter().zip(&keep).filter(|(_, &k)| k).map(|(&w, _)| w).collect();

    // The front at level N: every outward face of a layer cell whose corners are all at level N.
    let source = out.cell_int(names::SOURCE).map(<[i32]>::to_vec).unwrap_or_default();
    let mut front: Vec<(Vec<usize>, i32)> = Vec::new();
    for i in (0..out.cell_count()).filter(|&i| wall_layer[i]) {
        let c = out.cell(i);
        for face in faces(out.cell_types[i]) {
            if face.iter().all(|&k| level[c[k]] == top) {
                front.push((face.iter().map(|&k| c[k]).collect(), source[i]));
            }
        }
    }
    check_closed_surface(&front.iter().map(|f| &f.0[..]).collect::<Vec<_>>(), "the top of the layers")?;
    for (face, s) in front {
        let kind = if face.len() == 4 { CellType::Quad } else { CellType::Triangle };
        if kind == CellType::Quad {
            report.front_quads += 1;
        } else {
            report.front_triangles += 1;
        }
        mesh_cells::push_tagged_cell(&mut out, kind, &face, CellTags { region: Region::Front, layer: -1, source: s, marker: 0 });
    }
    mesh_cells::drop_unused_points(&mut out);
    Ok((out, report))
}

/// Renumbers every level-0 copy of a wall vertex (the corners of the wall cells, coincident
/// exactly: SPEC §3b) onto one point — the copy with `wall_vertex` 1, else the lowest index.
/// Returns how many points were merged away.
fn merge_wall_copies(mesh: &mut Mesh, regions: &[Region], level: &[i32]) -> Result<usize, StageError> {
    let wall_vertex = mesh.point_int(names::WALL_VERTEX).map(<[i32]>::to_vec);
    let is_real = |i: usize| wall_vertex.as_ref().is_none_or(|w| w[i] == 1);
    let key = |p: [f64; 3]| p.map(|x| (x + 0.0).to_bits());
    let mut candidate = vec![false; mesh.point_count()];
    for i in (0..mesh.cell_count()).filter(|&i| regions[i] == Region::Wall) {
        for &v in mesh.cell(i) {
            if level[v] != 0 {
                return Err(not_layered(format!("wall cell {i} has a corner (point {v}) at level {}, not 0", level[v])));
            }
            candidate[v] = true;
        }
    }
    let mut by_position: HashMap<[u64; 3], usize> = HashMap::new();
    for i in (0..mesh.point_count()).filter(|&i| candidate[i]) {
        let rep = by_position.entry(key(mesh.points[i])).or_insert(i);
        if *rep != i && is_real(i) && !is_real(*rep) {
            *rep = i;
        }
    }
    let mut target: Vec<usize> = (0..mesh.point_count()).collect();
    for i in (0..mesh.point_count()).filter(|&i| candidate[i]) {
        target[i] = by_position[&key(mesh.points[i])];
    }
    for v in mesh.connectivity.iter_mut() {
        *v = target[*v];
    }
    Ok(target.iter().enumerate().filter(|&(i, &t)| i != t).count())
}

/// Every edge of the oriented faces (cycles of point indices) is used once in each direction:
/// the faces form closed surfaces, consistently oriented.
pub fn check_closed_surface(faces: &[&[usize]], what: &str) -> Result<(), StageError> {
    let mut directed: HashMap<(usize, usize), i32> = HashMap::new();
    for face in faces {
        for k in 0..face.len() {
            *directed.entry((face[k], face[(k + 1) % face.len()])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        let back = directed.get(&(b, a)).copied().unwrap_or(0);
        if n != 1 || back != 1 {
            return Err(StageError::bad_input(format!(
                "{what} is not a closed oriented surface: the edge from point {a} to {b} is used {n} times, back {back} times"
            )));
        }
    }
    Ok(())
}
