//! OpenFOAM's quality measures as its `checkMesh` (v1912) computes them, on the polyMesh blmesh
//! writes (`formats::foam::PolyMesh`: a 2D mesh extruded one cell thick), so that the figures are
//! checkMesh's own.
//!
//! Sources (OpenFOAM, src/OpenFOAM/meshes/): `primitiveMeshFaceCentresAndAreas.C` (face centre
//! and area vector: a triangle directly, any other face split into triangles about the average
//! of its points), `primitiveMeshCellCentresAndVols.C` (cell centre: pyramids from the average of
//! the cell's face centres to each face), `primitiveMeshTools.C` (`faceOrthogonality`,
//! `faceSkewness`, `boundaryFaceSkewness`, `cellClosedness` for the aspect ratio) and
//! `polyMeshCheck.C` (which faces count, the reported average). Thresholds are checkMesh's:
//! non-orthogonality above 70° is "severe" (a warning), above 90° an error; skewness above 4 and
//! aspect ratio above 1000 are failed checks. Layers resolving y+ ≈ 1 have aspect ratios far
//! above 1000 by design, so the report counts the high-aspect cells outside the wall layers apart.

use crate::geometry::vec3::{add, cross, dot, norm, scale, sub, P3};
use super::report::{AspectRatio, FaceSkewness, NonOrthogonality, OpenFoamReport};
use crate::formats::foam::PolyMesh;
use crate::formats::{names, Mesh, Region};

/// Non-orthogonality (degrees) above which checkMesh calls a face severely non-orthogonal.
pub const SEVERE_NON_ORTHOGONALITY_DEG: f64 = 70.0;
/// Skewness above which checkMesh fails its skewness check.
pub const SKEWNESS_THRESHOLD: f64 = 4.0;
/// Aspect ratio above which checkMesh fails its aspect-ratio check.
pub const ASPECT_RATIO_THRESHOLD: f64 = 1000.0;

/// OpenFOAM's `ROOTVSMALL` and `VSMALL` (double precision), which its formulas add to divisors.
const ROOT_VSMALL: f64 = 1e-150;
const VSMALL: f64 = 1e-300;

/// Face centres and area vectors (`primitiveMesh::makeFaceCentresAndAreas`).
pub fn face_centres_and_areas(mesh: &PolyMesh) -> (Vec<P3>, Vec<P3>) {
    mesh.faces
        .iter()
        .map(|face| {
            let p = |k: usize| mesh.points[face[k]];
            if face.len() == 3 {
                let centre = scale(add(add(p(0), p(1)), p(2)), 1.0 / 3.0);
                return (centre, scale(cross(sub(p(1), p(0)), sub(p(2), p(0))), 0.5));
            }
            let n = face.len();
            let average = scale((0..n).fold([0.0; 3], |s, k| add(s, p(k))), 1.0 / n as f64);
            let (mut sum_n, mut sum_a, mut sum_ac) = ([0.0; 3], 0.0, [0.0; 3]);
            for k in 0..n {
                let (this, next) = (p(k), p((k + 1) % n));
                let c = add(add(this, next), average);
                let normal = cross(sub(next, this), sub(average, this));
                let a = norm(normal);
                sum_n = add(sum_n, normal);
                sum_a += a;
                sum_ac = add(sum_ac, scale(c, a));
            }
            if sum_a < ROOT_VSMALL {
                (average, [0.0; 3])
            } else {
                (scale(sum_ac, 1.0 / (3.0 * sum_a)), scale(sum_n, 0.5))
            }
        })
        .unzip()
}

/// Cell centres and volumes (`primitiveMesh::makeCellCentresAndVols`).
pub fn cell_centres_and_volumes(mesh: &PolyMesh, face_centres: &[P3], face_areas: &[P3]) -> (Vec<P3>, Vec<f64>) {
    let cells = mesh.cell_count();
    let mut estimate = vec![[0.0; 3]; cells];
    let mut face_count = vec![0usize; cells];
    let sides = || {
        let owned = mesh.owner.iter().enumerate().map(|(f, &c)| (f, c, 1.0));
        owned.chain(mesh.neighbour.iter().enumerate().map(|(f, &c)| (f, c, -1.0)))
    };
    for (f, c, _) in sides() {
        estimate[c] = add(estimate[c], face_centres[f]);
        face_count[c] += 1;
    }
    for (e, &n) in estimate.iter_mut().zip(&face_count) {
        *e = scale(*e, 1.0 / n.max(1) as f64);
    }
    let mut centres = vec![[0.0; 3]; cells];
    let mut volumes = vec![0.0; cells];
    for (f, c, outward) in sides() {
        // 3 × the pyramid's volume, and its centroid.
        let pyramid = (outward * dot(face_areas[f], sub(face_centres[f], estimate[c]))).max(VSMALL);
        let centroid = add(scale(face_centres[f], 0.75), scale(estimate[c], 0.25));
        centres[c] = add(centres[c], scale(centroid, pyramid));
        volumes[c] += pyramid;
    }
    for (centre, volume) in centres.iter_mut().zip(&mut volumes) {
        *centre = scale(*centre, 1.0 / *volume);
        *volume /= 3.0;
    }
    (centres, volumes)
}

/// cos of the angle between the owner-to-neighbour vector and the face's area vector
/// (`primitiveMeshTools::faceOrthogonality`).
fn face_orthogonality(owner: P3, neighbour: P3, area: P3) -> f64 {
    let d = sub(neighbour, owner);
    dot(d, area) / (norm(d) * norm(area) + ROOT_VSMALL)
}

/// The skewness of a face between `owner` and `neighbour` centres: the distance from the face
/// centre to where the line between the centres crosses the face's plane, over a length of the
/// face in that direction (at least `floor` × the centre distance). `primitiveMeshTools::
/// faceSkewness` (floor 0.2) and, with `neighbour` the owner mirrored in the face,
/// `boundaryFaceSkewness` (floor 0.4 of the half distance).
fn skewness(points: &[P3], face: &[usize], centre: P3, area: P3, owner: P3, d: P3, floor: f64) -> f64 {
    let owner_to_face = sub(centre, owner);
    let along = dot(area, owner_to_face) / (dot(area, d) + ROOT_VSMALL);
    let sv = sub(owner_to_face, scale(d, along));
    let sv_hat = scale(sv, 1.0 / (norm(sv) + ROOT_VSMALL));
    let extent = face.iter().map(|&p| dot(sv_hat, sub(points[p], centre)).abs());
    let fd = extent.fold(floor * norm(d) + ROOT_VSMALL, f64::max);
    norm(sv) / fd
}

/// OpenFOAM's figures of `mesh`, or `None` when it has no polyMesh (air or retention cells left,
/// a face shared by three cells, a boundary cell that is no boundary face: see `PolyMesh`).
pub fn openfoam_report(mesh: &Mesh) -> Option<OpenFoamReport> {
    let poly = PolyMesh::from_mesh(mesh).ok()?;
    let (face_centres, face_areas) = face_centres_and_areas(&poly);
    let (cell_centres, volumes) = cell_centres_and_volumes(&poly, &face_centres, &face_areas);
    let internal = poly.internal_face_count();

    // Non-orthogonality: internal faces only (uncoupled boundary faces have none).
    let severe_cos = SEVERE_NON_ORTHOGONALITY_DEG.to_radians().cos();
    let (mut min_cos, mut sum_cos, mut severe_faces, mut error_faces) = (f64::INFINITY, 0.0, 0, 0);
    for f in 0..internal {
        let cos = face_orthogonality(cell_centres[poly.owner[f]], cell_centres[poly.neighbour[f]], face_areas[f]);
        if cos < severe_cos {
            // OpenFOAM's SMALL: at 90° or beyond.
            if cos > 1e-15 {
                severe_faces += 1;
            } else {
                error_faces += 1;
            }
        }
        min_cos = min_cos.min(cos);
        sum_cos += cos;
    }
    let faces = poly.faces.len();
    let degrees = |cos: f64| cos.clamp(-1.0, 1.0).acos().to_degrees();
    let non_orthogonality = NonOrthogonality {
        max_deg: if internal > 0 { degrees(min_cos) } else { 0.0 },
        average_deg: if internal > 0 { degrees(sum_cos / internal as f64) } else { 0.0 },
        severe_faces,
        error_faces,
    };

    let skew: Vec<f64> = (0..faces)
        .map(|f| {
            let owner = cell_centres[poly.owner[f]];
            let (centre, area) = (face_centres[f], face_areas[f]);
            if f < internal {
                let d = sub(cell_centres[poly.neighbour[f]], owner);
                skewness(&poly.points, &poly.faces[f], centre, area, owner, d, 0.2)
            } else {
                let magnitude = norm(area);
                let normal = if magnitude < ROOT_VSMALL { [0.0; 3] } else { scale(area, 1.0 / magnitude) };
                let d = scale(normal, dot(normal, sub(centre, owner)));
                skewness(&poly.points, &poly.faces[f], centre, area, owner, d, 0.4)
            }
        })
        .collect();
    let skewness = FaceSkewness {
        max: skew.iter().copied().fold(0.0, f64::max),
        high_faces: skew.iter().filter(|&&s| s > SKEWNESS_THRESHOLD).count(),
    };

    let ratios = aspect_ratios(&poly, &face_areas, &volumes);
    let high: Vec<usize> = (0..ratios.len()).filter(|&c| ratios[c] > ASPECT_RATIO_THRESHOLD).collect();
    let regions = mesh.cell_int(names::REGION);
    let aspect_ratio = AspectRatio {
        max: ratios.iter().copied().fold(0.0, f64::max),
        high_cells: high.len(),
        high_cells_outside_layers: regions
            .map(|r| high.iter().filter(|&&c| r[poly.cells[c]] != Region::WallLayer.code()).count()),
    };
    Some(OpenFoamReport {
        cells: poly.cell_count(),
        faces,
        internal_faces: internal,
        non_orthogonality,
        skewness,
        aspect_ratio,
    })
}

/// Per cell: the largest over the solved directions of Σ|A_i| over the smallest (the directions
/// a 2D mesh was not extruded in), and in 3D also the ratio of its surface to a cube's of equal
/// volume (`primitiveMeshTools::cellClosedness`).
fn aspect_ratios(mesh: &PolyMesh, face_areas: &[P3], volumes: &[f64]) -> Vec<f64> {
    let cells = mesh.cell_count();
    let mut sum_magnitudes = vec![[0.0; 3]; cells];
    let faces = mesh.owner.iter().enumerate().chain(mesh.neighbour.iter().enumerate());
    for (f, &c) in faces {
        sum_magnitudes[c] = add(sum_magnitudes[c], face_areas[f].map(f64::abs));
    }
    let solved: Vec<usize> = (0..3).filter(|&k| Some(k) != mesh.empty_direction).collect();
    sum_magnitudes
        .iter()
        .enumerate()
        .map(|(c, s)| {
            let largest = solved.iter().map(|&k| s[k]).fold(f64::NEG_INFINITY, f64::max);
            let smallest = solved.iter().map(|&k| s[k]).fold(f64::INFINITY, f64::min);
            let ratio = largest / (smallest + ROOT_VSMALL);
            if solved.len() == 3 {
                ratio.max((s[0] + s[1] + s[2]) / 6.0 / volumes[c].max(ROOT_VSMALL).powf(2.0 / 3.0))
            } else {
                ratio
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::{Array, CellType};

    /// A 2D grid of `nx` × `ny` quads of size `dx` × `dy`, the top row's top nodes shifted by
    /// `shear` in x, with a wall along y = 0 and far field around.
    fn grid(nx: usize, ny: usize, dx: f64, dy: f64, shear: f64) -> Mesh {
        let mut m = Mesh::new(2);
        for j in 0..=ny {
            for i in 0..=nx {
                let top = if j == ny { shear } else { 0.0 };
                m.points.push([i as f64 * dx + top, j as f64 * dy, 0.0]);
            }
        }
        let p = |i: usize, j: usize| j * (nx + 1) + i;
        let (mut region, mut marker) = (Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                m.push_cell(CellType::Quad, &[p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
                region.push(Region::WallLayer.code());
                marker.push(0);
            }
        }
        let mut line = |a: usize, b: usize, r: Region, k: i32| {
            m.push_cell(CellType::Line, &[a, b]);
            region.push(r.code());
            marker.push(k);
        };
        for i in 0..nx {
            line(p(i, 0), p(i + 1, 0), Region::Wall, 1);
            line(p(i + 1, ny), p(i, ny), Region::FarField, 2);
        }
        for j in 0..ny {
            line(p(nx, j), p(nx, j + 1), Region::FarField, 2);
            line(p(0, j + 1), p(0, j), Region::FarField, 2);
        }
        m.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: region });
        m.cell_data.insert(names::MARKER.into(), Array::Int { components: 1, values: marker });
        m.validate().unwrap();
        m
    }

    #[test]
    fn a_rectangular_grid_is_orthogonal_and_unskewed_with_its_cells_aspect_ratio() {
        let r = openfoam_report(&grid(4, 3, 2.0, 0.001, 0.0)).unwrap();
        assert_eq!((r.cells, r.internal_faces), (12, 3 * 3 + 4 * 2));
        assert!(r.non_orthogonality.max_deg < 1e-9, "{:?}", r.non_orthogonality);
        assert!(r.skewness.max < 1e-9, "{:?}", r.skewness);
        // Σ|A_x| / Σ|A_y| = (2 · dy) / (2 · dx) inverted: 2000 for a 2 × 0.001 cell.
        assert!((r.aspect_ratio.max - 2000.0).abs() < 1e-6, "{:?}", r.aspect_ratio);
        assert_eq!(r.aspect_ratio.high_cells, 12);
        assert_eq!(r.aspect_ratio.high_cells_outside_layers, Some(0));
    }

    #[test]
    fn a_sheared_row_has_the_angle_between_its_centres_and_the_face_normal() {
        // Two rows of unit squares, the top row sheared by 1 (45° sides): the face between a
        // bottom cell and a top cell is horizontal, and the centres differ by (0.5, 1) except
        // for the skew the shear brings.
        let r = openfoam_report(&grid(1, 2, 1.0, 1.0, 1.0)).unwrap();
        // Centres: bottom (0.5, 0.5); top parallelogram (1, 1.5): d = (0.5, 1), normal (0, 1).
        let expected = (0.5f64).atan2(1.0).to_degrees();
        assert!((r.non_orthogonality.max_deg - expected).abs() < 1e-9, "{:?}", r.non_orthogonality);
        assert!(r.skewness.max > 0.0);
    }
}
