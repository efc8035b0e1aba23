//! A blmesh mesh as OpenFOAM's face-based polyMesh: cells, faces with owner and neighbour, and
//! patches (SPEC.md §5a).
//!
//! Faces are found by matching: every cell's faces are keyed by their sorted vertices; a face
//! met twice is internal (its owner is the lower cell, the one met first, and it keeps that cell's
//! outward orientation, so its normal points to the neighbour), a face met once is on the
//! boundary. Each boundary cell of the mesh (a line extruded to a quad in 2D, a triangle or quad
//! in 3D) is looked up among the boundary faces and puts it in its marker's patch.

use super::cell_faces::VolumeCell;
use crate::solver_mesh::{BoundaryGroup, SolverMesh};
use crate::{names, FormatError, Mesh, Region};
use std::collections::HashMap;

/// The patch of the front and back faces of an extruded 2D mesh.
pub const FRONT_AND_BACK: &str = "frontAndBack";
/// The patch of boundary faces no boundary cell covers (OpenFOAM's own name for them).
pub const DEFAULT_FACES: &str = "defaultFaces";

/// OpenFOAM patch types (the `type` entry of `boundary`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatchType {
    Wall,
    Patch,
    /// A planar symmetry boundary.
    SymmetryPlane,
    /// A symmetry boundary that is not planar.
    Symmetry,
    /// The front and back of a 2D mesh: a direction OpenFOAM does not solve.
    Empty,
}

impl PatchType {
    pub fn name(self) -> &'static str {
        match self {
            PatchType::Wall => "wall",
            PatchType::Patch => "patch",
            PatchType::SymmetryPlane => "symmetryPlane",
            PatchType::Symmetry => "symmetry",
            PatchType::Empty => "empty",
        }
    }
}

/// One patch: a contiguous range of boundary faces.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    pub name: String,
    pub kind: PatchType,
    pub start_face: usize,
    pub face_count: usize,
}

/// The mesh as OpenFOAM sees it. Faces `0..neighbour.len()` are internal, in upper-triangular
/// order; the rest belong to the patches in order.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyMesh {
    pub points: Vec<[f64; 3]>,
    /// Each face's points, ordered so that the right-hand normal points away from its owner.
    pub faces: Vec<Vec<usize>>,
    pub owner: Vec<usize>,
    /// The neighbour of each internal face (> its owner).
    pub neighbour: Vec<usize>,
    pub patches: Vec<Patch>,
    /// The mesh cell each polyMesh cell comes from.
    pub cells: Vec<usize>,
    /// The direction (0 x, 1 y, 2 z) a 2D mesh was extruded in, which OpenFOAM does not solve;
    /// `None` for a 3D mesh.
    pub empty_direction: Option<usize>,
}

/// A face being matched: its points (the first cell's orientation), its cells, its patch.
struct FaceCandidate {
    points: Vec<usize>,
    owner: usize,
    neighbour: Option<usize>,
    patch: Option<usize>,
}

/// The faces met so far, by key.
#[derive(Default)]
struct FaceMatching {
    candidates: Vec<FaceCandidate>,
    by_key: HashMap<[usize; 4], usize>,
}

impl FaceMatching {
    /// A face of `cell`: new, or the other side of one met before (whose owner is the lower cell).
    fn add(&mut self, face: Vec<usize>, cell: usize) -> Result<(), String> {
        let Some(key) = face_key(&face) else { return Err("a face has a repeated point".into()) };
        match self.by_key.get(&key) {
            None => {
                self.by_key.insert(key, self.candidates.len());
                self.candidates.push(FaceCandidate { points: face, owner: cell, neighbour: None, patch: None });
            }
            Some(&index) => {
                let candidate = &mut self.candidates[index];
                if candidate.neighbour.is_some() || candidate.owner == cell {
                    return Err(format!("face {face:?} is shared by three cells (the mesh is not conforming)"));
                }
                candidate.neighbour = Some(cell);
            }
        }
        Ok(())
    }

    /// Puts the boundary face with these points into `patch`; returns its index.
    fn assign(&mut self, points: &[usize], patch: usize) -> Result<usize, &'static str> {
        let index = face_key(points).and_then(|key| self.by_key.get(&key).copied());
        let index = index.ok_or("is not a face of any volume cell")?;
        let candidate = &mut self.candidates[index];
        if candidate.neighbour.is_some() {
            return Err("lies between two cells: a polyMesh has no internal boundaries");
        }
        if candidate.patch.is_some() {
            return Err("covers a boundary face a second time");
        }
        candidate.patch = Some(patch);
        Ok(index)
    }
}

/// The sorted points of a face, padded: equal for the two sides of one face. Faces have 3 or 4
/// points; a repeated point makes the face degenerate (`None`).
fn face_key(points: &[usize]) -> Option<[usize; 4]> {
    if points.len() > 4 {
        return None;
    }
    let mut key = [usize::MAX; 4];
    key[..points.len()].copy_from_slice(points);
    key.sort_unstable();
    key.windows(2).all(|w| w[0] != w[1] || w[0] == usize::MAX).then_some(key)
}

impl PolyMesh {
    /// The polyMesh of `mesh`: its volume cells (2D: extruded one cell thick) and a patch per
    /// boundary marker. Refuses a mesh that still has air or retention cells, faces shared by
    /// more than two cells, degenerate faces, and boundary cells that are no boundary face.
    pub fn from_mesh(mesh: &Mesh) -> Result<PolyMesh, FormatError> {
        refuse_unfinished(mesh)?;
        let exported = SolverMesh::new(mesh)?;
        let extruded = mesh.dimension == 2;
        let front_points = exported.points.len();
        let walls: Vec<bool> = exported.groups.iter().map(|g| is_wall(mesh, g)).collect();

        let points: Vec<[f64; 3]> = if extruded {
            // The front at z = 0, the back at z = thickness.
            let thickness = extrusion_thickness(mesh, &exported, &walls)?;
            let at = |z: f64| move |&p: &usize| [mesh.points[p][0], mesh.points[p][1], z];
            exported.points.iter().map(at(0.0)).chain(exported.points.iter().map(at(thickness))).collect()
        } else {
            exported.points.iter().map(|&p| mesh.points[p]).collect()
        };
        let local = |c: usize| -> Vec<usize> { mesh.cell(c).iter().map(|&v| exported.new_index[v]).collect() };

        let mut matching = FaceMatching::default();
        for (cell, &c) in exported.volume.iter().enumerate() {
            let kind = mesh.cell_types[c];
            let volume_cell = if extruded {
                VolumeCell::extruded(kind, &local(c), front_points)
            } else {
                Some(VolumeCell::solid(kind, local(c)))
            };
            let faces = volume_cell.as_ref().and_then(VolumeCell::faces);
            let Some(faces) = faces else {
                crate::bail!("cell {c}: OpenFOAM cannot take a {} as a volume cell", kind.name());
            };
            for face in faces {
                matching.add(face, cell).map_err(|e| FormatError::new(format!("cell {c} ({}): {e}", kind.name())))?;
            }
        }

        // Patches of the boundary markers, in the order of their boundary cells.
        let mut patch_faces: Vec<(String, PatchType, Vec<usize>)> = Vec::new();
        for (g, group) in exported.groups.iter().enumerate() {
            check_patch_name(&group.name)?;
            let mut faces = Vec::with_capacity(group.cells.len());
            for &c in &group.cells {
                let v = local(c);
                let face = if extruded { vec![v[0], v[1], v[1] + front_points, v[0] + front_points] } else { v };
                let index = matching.assign(&face, g);
                faces.push(index.map_err(|e| FormatError::new(format!("boundary cell {c} ('{}') {e}", group.name)))?);
            }
            let kind = if walls[g] {
                PatchType::Wall
            } else if group.name.to_ascii_lowercase().contains("symmetry") {
                symmetry_type(&points, faces.iter().map(|&f| matching.candidates[f].points.as_slice()))
            } else {
                PatchType::Patch
            };
            patch_faces.push((group.name.clone(), kind, faces));
        }
        // Boundary faces without a boundary cell: an extruded mesh's front and back, the rest.
        let mut front_and_back = Vec::new();
        let mut default_faces = Vec::new();
        let candidates = matching.candidates;
        for (index, candidate) in candidates.iter().enumerate() {
            if candidate.neighbour.is_some() || candidate.patch.is_some() {
                continue;
            }
            let at_front = candidate.points.iter().all(|&p| p < front_points);
            let at_back = candidate.points.iter().all(|&p| p >= front_points);
            if extruded && (at_front || at_back) {
                front_and_back.push(index);
            } else {
                default_faces.push(index);
            }
        }
        for (name, kind, faces) in [
            (DEFAULT_FACES, PatchType::Patch, default_faces),
            (FRONT_AND_BACK, PatchType::Empty, front_and_back),
        ] {
            if patch_faces.iter().any(|(n, _, _)| n == name) {
                crate::bail!("boundary name '{name}' is reserved for the polyMesh patch of the same name");
            }
            if !faces.is_empty() {
                patch_faces.push((name.to_string(), kind, faces));
            }
        }

        // Internal faces in upper-triangular order, then each patch's faces.
        let mut internal: Vec<usize> = (0..candidates.len()).filter(|&f| candidates[f].neighbour.is_some()).collect();
        internal.sort_by_key(|&f| (candidates[f].owner, candidates[f].neighbour));
        let neighbour: Vec<usize> = internal.iter().filter_map(|&f| candidates[f].neighbour).collect();
        let mut order = internal;
        let mut patches = Vec::with_capacity(patch_faces.len());
        for (name, kind, faces) in patch_faces {
            patches.push(Patch { name, kind, start_face: order.len(), face_count: faces.len() });
            order.extend(faces);
        }
        let owner = order.iter().map(|&f| candidates[f].owner).collect();
        let mut slots: Vec<Option<Vec<usize>>> = candidates.into_iter().map(|c| Some(c.points)).collect();
        let faces = order.iter().map(|&f| slots[f].take().unwrap_or_default()).collect();
        Ok(PolyMesh {
            points,
            faces,
            owner,
            neighbour,
            patches,
            cells: exported.volume,
            empty_direction: extruded.then_some(2),
        })
    }

    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    pub fn internal_face_count(&self) -> usize {
        self.neighbour.len()
    }
}

/// Air and retention cells are scaffolding of the middle stages, not part of a mesh to solve on.
fn refuse_unfinished(mesh: &Mesh) -> Result<(), FormatError> {
    let Some(regions) = mesh.cell_int(names::REGION) else { return Ok(()) };
    let count = |region: Region| regions.iter().filter(|&&r| r == region.code()).count();
    let (air, retention) = (count(Region::Air), count(Region::Retention));
    if air + retention > 0 {
        crate::bail!(
            "the mesh still has {air} air and {retention} retention cells: OpenFOAM takes a finished mesh (bl-retain's or bl-fill's output)"
        );
    }
    Ok(())
}

/// A boundary with layers: marker 1, or boundary cells of region wall.
fn is_wall(mesh: &Mesh, group: &BoundaryGroup) -> bool {
    let regions = mesh.cell_int(names::REGION);
    group.marker == 1 || regions.is_some_and(|r| group.cells.iter().any(|&c| r[c] == Region::Wall.code()))
}

/// The extrusion of a 2D mesh: the mean length of its wall lines, or of its cells' edges when it
/// has no wall, so that it scales with the mesh.
fn extrusion_thickness(mesh: &Mesh, exported: &SolverMesh, walls: &[bool]) -> Result<f64, FormatError> {
    let length = |a: usize, b: usize| {
        let (p, q) = (mesh.points[a], mesh.points[b]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    };
    let edges_of = |c: usize| {
        let v = mesh.cell(c);
        (0..v.len()).map(move |k| length(v[k], v[(k + 1) % v.len()]))
    };
    let wall_lines = exported.groups.iter().zip(walls).filter(|(_, &wall)| wall).flat_map(|(g, _)| &g.cells);
    let mut lengths: Vec<f64> = wall_lines.map(|&c| length(mesh.cell(c)[0], mesh.cell(c)[1])).collect();
    if lengths.is_empty() {
        lengths = exported.volume.iter().flat_map(|&c| edges_of(c)).collect();
    }
    let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
    if !(mean.is_finite() && mean > 0.0) {
        crate::bail!("cannot size the extrusion of the 2D mesh: its edges have no length");
    }
    Ok(mean)
}

/// `symmetryPlane` when the faces are coplanar by OpenFOAM's own test (every unit normal within
/// |n − n̄|² ≤ 1e-15 of their mean, `symmetryPlanePolyPatch::calcGeometry`), else `symmetry`.
fn symmetry_type<'a>(points: &[[f64; 3]], faces: impl Iterator<Item = &'a [usize]>) -> PatchType {
    let normals: Vec<[f64; 3]> = faces
        .map(|face| {
            // Twice the area vector: Σ p_i × p_{i+1}.
            let mut n = [0.0; 3];
            for (k, &a) in face.iter().enumerate() {
                let (p, q) = (points[a], points[face[(k + 1) % face.len()]]);
                n[0] += p[1] * q[2] - p[2] * q[1];
                n[1] += p[2] * q[0] - p[0] * q[2];
                n[2] += p[0] * q[1] - p[1] * q[0];
            }
            let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            n.map(|c| c / length)
        })
        .collect();
    let count = normals.len() as f64;
    let mean = [0, 1, 2].map(|k| normals.iter().map(|n| n[k]).sum::<f64>() / count);
    let planar = normals.iter().all(|n| (0..3).map(|k| (n[k] - mean[k]).powi(2)).sum::<f64>() <= 1e-15);
    if planar {
        PatchType::SymmetryPlane
    } else {
        PatchType::Symmetry
    }
}

/// Patch names are OpenFOAM words that its parser reads back as one: a letter or `_`, then
/// letters, digits and `_ - . : +`.
fn check_patch_name(name: &str) -> Result<(), FormatError> {
    let mut bytes = name.bytes();
    let first_ok = bytes.next().is_some_and(|b| b.is_ascii_alphabetic() || b == b'_');
    if first_ok && bytes.all(|b| b.is_ascii_alphanumeric() || b"_-.:+".contains(&b)) {
        Ok(())
    } else {
        Err(FormatError::new(format!(
            "boundary name '{name}' is not an OpenFOAM patch name (a letter or _, then letters, digits, _ - . : +)"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Array, CellType};

    fn with_arrays(mut m: Mesh, region: Vec<Region>, marker: Vec<i32>) -> Mesh {
        let region = region.iter().map(|r| r.code()).collect();
        m.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: region });
        m.cell_data.insert(names::MARKER.into(), Array::Int { components: 1, values: marker });
        m.validate().unwrap();
        m
    }

    /// Two unit quads side by side (x in [0, 2]), a wall below, a symmetry line on the left,
    /// far field elsewhere: two hexahedra once extruded. The right cell comes first, so the
    /// cell order is not the geometric order.
    fn two_quads() -> Mesh {
        let mut m = Mesh::new(2);
        for [x, y] in [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 1.0]] {
            m.points.push([x, y, 0.0]);
        }
        m.push_cell(CellType::Quad, &[1, 2, 5, 4]);
        m.push_cell(CellType::Quad, &[0, 1, 4, 3]);
        for line in [[0, 1], [1, 2]] {
            m.push_cell(CellType::Line, &line);
        }
        m.push_cell(CellType::Line, &[3, 0]);
        for line in [[2, 5], [5, 4], [4, 3]] {
            m.push_cell(CellType::Line, &line);
        }
        m.boundary_names.insert(3, "symmetry_left".into());
        use Region::*;
        let region = vec![WallLayer, WallLayer, Wall, Wall, Boundary, FarField, FarField, FarField];
        with_arrays(m, region, vec![0, 0, 1, 1, 3, 2, 2, 2])
    }

    /// A wedge (bottom z = 0, top z = 1) with a tet on its top: wall below, far field elsewhere.
    fn tet_on_wedge() -> Mesh {
        let mut m = Mesh::new(3);
        let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        m.points.extend_from_slice(&points);
        m.points.push([0.3, 0.3, 2.0]);
        m.push_cell(CellType::Tetra, &[3, 4, 5, 6]);
        m.push_cell(CellType::Wedge, &[0, 1, 2, 3, 4, 5]);
        m.push_cell(CellType::Triangle, &[0, 1, 2]);
        for quad in [[0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]] {
            m.push_cell(CellType::Quad, &quad);
        }
        for triangle in [[3, 6, 4], [4, 6, 5], [5, 6, 3]] {
            m.push_cell(CellType::Triangle, &triangle);
        }
        use Region::*;
        let region = vec![Fill, WallLayer, Wall, FarField, FarField, FarField, FarField, FarField, FarField];
        with_arrays(m, region, vec![0, 0, 1, 2, 2, 2, 2, 2, 2])
    }

    fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn mean(points: &[[f64; 3]], of: &[usize]) -> [f64; 3] {
        let n = of.len() as f64;
        [0, 1, 2].map(|k| of.iter().map(|&p| points[p][k]).sum::<f64>() / n)
    }
    /// Twice the area vector: Σ p_i × p_{i+1}.
    fn area(points: &[[f64; 3]], face: &[usize]) -> [f64; 3] {
        let mut n = [0.0; 3];
        for (k, &a) in face.iter().enumerate() {
            let (p, q) = (points[a], points[face[(k + 1) % face.len()]]);
            n = [n[0] + p[1] * q[2] - p[2] * q[1], n[1] + p[2] * q[0] - p[0] * q[2], n[2] + p[0] * q[1] - p[1] * q[0]];
        }
        n
    }

    /// Every rule OpenFOAM sets on the face lists.
    fn check_rules(poly: &PolyMesh) {
        let internal = poly.internal_face_count();
        assert_eq!(poly.owner.len(), poly.faces.len());
        // owner < neighbour, internal faces sorted by owner then neighbour
        for f in 0..internal {
            assert!(poly.owner[f] < poly.neighbour[f], "face {f}: owner {} neighbour {}", poly.owner[f], poly.neighbour[f]);
        }
        let pairs: Vec<(usize, usize)> = (0..internal).map(|f| (poly.owner[f], poly.neighbour[f])).collect();
        assert!(pairs.windows(2).all(|w| w[0] < w[1]), "not upper-triangular: {pairs:?}");
        // patches contiguous, in order, covering every boundary face
        let mut next = internal;
        for p in &poly.patches {
            assert_eq!(p.start_face, next, "patch {}", p.name);
            assert!(p.face_count > 0);
            next += p.face_count;
        }
        assert_eq!(next, poly.faces.len());
        // normals from owner to neighbour, out of the domain on patches; every cell closed
        let cell_points = |c: usize| -> Vec<usize> {
            let mut all: Vec<usize> = (0..poly.faces.len())
                .filter(|&f| poly.owner[f] == c || (f < internal && poly.neighbour[f] == c))
                .flat_map(|f| poly.faces[f].clone())
                .collect();
            all.sort_unstable();
            all.dedup();
            all
        };
        let centres: Vec<[f64; 3]> = (0..poly.cell_count()).map(|c| mean(&poly.points, &cell_points(c))).collect();
        let mut closure = vec![[0.0; 3]; poly.cell_count()];
        for (f, face) in poly.faces.iter().enumerate() {
            let n = area(&poly.points, face);
            let centre = mean(&poly.points, face);
            assert!(dot(n, sub(centre, centres[poly.owner[f]])) > 0.0, "face {f} points into its owner");
            if f < internal {
                assert!(dot(n, sub(centres[poly.neighbour[f]], centre)) > 0.0, "face {f} does not point to its neighbour");
            }
            let owner = &mut closure[poly.owner[f]];
            *owner = [owner[0] + n[0], owner[1] + n[1], owner[2] + n[2]];
            if f < internal {
                let neighbour = &mut closure[poly.neighbour[f]];
                *neighbour = [neighbour[0] - n[0], neighbour[1] - n[1], neighbour[2] - n[2]];
            }
        }
        for (c, sum) in closure.iter().enumerate() {
            assert!(dot(*sum, *sum) < 1e-24, "cell {c} is not closed: {sum:?}");
        }
    }

    fn patch<'a>(poly: &'a PolyMesh, name: &str) -> &'a Patch {
        poly.patches.iter().find(|p| p.name == name).unwrap_or_else(|| panic!("no patch {name}: {:?}", poly.patches))
    }

    #[test]
    fn two_quads_become_two_hexahedra_with_one_internal_face() {
        let poly = PolyMesh::from_mesh(&two_quads()).unwrap();
        check_rules(&poly);
        assert_eq!((poly.cell_count(), poly.faces.len(), poly.internal_face_count()), (2, 11, 1));
        assert_eq!(poly.points.len(), 12);
        assert_eq!(poly.cells, vec![0, 1]);
        assert_eq!(poly.empty_direction, Some(2));
        // The wall's mean line length (1) is the thickness.
        assert!(poly.points[6..].iter().all(|p| p[2] == 1.0));
        let kinds: Vec<(&str, PatchType, usize)> = poly.patches.iter().map(|p| (p.name.as_str(), p.kind, p.face_count)).collect();
        assert_eq!(
            kinds,
            [
                ("wall", PatchType::Wall, 2),
                ("farfield", PatchType::Patch, 3),
                ("symmetry_left", PatchType::SymmetryPlane, 1),
                (FRONT_AND_BACK, PatchType::Empty, 4)
            ]
        );
        // The symmetry face is the extruded line (3, 0): x = 0, its normal −x.
        let face = &poly.faces[patch(&poly, "symmetry_left").start_face];
        assert!(face.iter().all(|&p| poly.points[p][0] == 0.0));
    }

    #[test]
    fn a_tet_on_a_wedge_share_their_triangle() {
        let poly = PolyMesh::from_mesh(&tet_on_wedge()).unwrap();
        check_rules(&poly);
        assert_eq!((poly.cell_count(), poly.faces.len(), poly.internal_face_count()), (2, 8, 1));
        assert_eq!(poly.empty_direction, None);
        assert_eq!(poly.faces[0].len(), 3);
        assert_eq!((patch(&poly, "wall").kind, patch(&poly, "wall").face_count), (PatchType::Wall, 1));
        assert_eq!(patch(&poly, "farfield").face_count, 6);
        assert_eq!(poly.patches.len(), 2);
    }

    #[test]
    fn boundary_faces_without_boundary_cells_go_to_default_faces() {
        let mut m = tet_on_wedge();
        // Drop the tet's far-field triangles by giving them marker 0 and region front.
        let regions = m.cell_data.get_mut(names::REGION).unwrap();
        let Array::Int { values, .. } = regions else { panic!() };
        values[6..9].fill(Region::Front.code());
        let Array::Int { values, .. } = m.cell_data.get_mut(names::MARKER).unwrap() else { panic!() };
        values[6..9].fill(0);
        let poly = PolyMesh::from_mesh(&m).unwrap();
        check_rules(&poly);
        assert_eq!((patch(&poly, DEFAULT_FACES).kind, patch(&poly, DEFAULT_FACES).face_count), (PatchType::Patch, 3));
    }

    #[test]
    fn unfinished_and_broken_meshes_are_refused() {
        let mut m = two_quads();
        let Array::Int { values, .. } = m.cell_data.get_mut(names::REGION).unwrap() else { panic!() };
        values[0] = Region::Retention.code();
        let e = PolyMesh::from_mesh(&m).unwrap_err();
        assert!(e.0.contains("1 retention"), "{e}");

        // A boundary line across the inside: between two cells.
        let mut m = two_quads();
        m.connectivity[m.offsets[7]..m.offsets[8]].copy_from_slice(&[1, 4]);
        let e = PolyMesh::from_mesh(&m).unwrap_err();
        assert!(e.0.contains("between two cells"), "{e}");

        let mut m = two_quads();
        m.boundary_names.insert(3, "3rd".into());
        assert!(PolyMesh::from_mesh(&m).unwrap_err().0.contains("not an OpenFOAM patch name"));
        m.boundary_names.insert(3, FRONT_AND_BACK.into());
        assert!(PolyMesh::from_mesh(&m).unwrap_err().0.contains("reserved"));
    }

    #[test]
    fn a_bent_symmetry_boundary_is_a_symmetry_patch() {
        let mut m = two_quads();
        m.points[3] = [-0.5, 1.0, 0.0];
        let poly = PolyMesh::from_mesh(&m).unwrap();
        assert_eq!(patch(&poly, "symmetry_left").kind, PatchType::SymmetryPlane, "one face is planar");
        // Two faces at different angles.
        let mut m = two_quads();
        let n = m.point_count();
        m.points.push([-0.2, 0.5, 0.0]);
        // Split the left line (3, 0) into (3, n) and (n, 0); the left quad becomes a pentagon's
        // worth of cells: a triangle (0, 1, n) and the quad (1, 4, 3, n).
        let quad = m.offsets[1];
        m.connectivity[quad..quad + 4].copy_from_slice(&[1, 4, 3, n]);
        let left = m.offsets[4];
        m.connectivity[left..left + 2].copy_from_slice(&[3, n]);
        m.push_cell(CellType::Triangle, &[0, 1, n]);
        m.push_cell(CellType::Line, &[n, 0]);
        for (name, value) in [(names::REGION, Region::WallLayer.code()), (names::MARKER, 0)] {
            let Array::Int { values, .. } = m.cell_data.get_mut(name).unwrap() else { panic!() };
            values.push(value);
            values.push(if name == names::MARKER { 3 } else { Region::Boundary.code() });
        }
        let poly = PolyMesh::from_mesh(&m).unwrap();
        check_rules(&poly);
        assert_eq!(patch(&poly, "symmetry_left").kind, PatchType::Symmetry);
        assert_eq!(patch(&poly, "symmetry_left").face_count, 2);
    }
}
