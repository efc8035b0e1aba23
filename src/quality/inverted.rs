//! Inversion test of a cell with exact predicates (Shewchuk's `orient2d`/`orient3d`, the `robust`
//! crate): a cell is inverted when any of its sub-simplices (`layered::cell_topology`) has signed
//! area or volume ≤ 0. A quad counts as inverted when any of its 4 corner triangles (both diagonal
//! splits) is, so a non-convex quad of positive total area is inverted; a wedge when any of its 18
//! split tets is (docs/DESIGN.md, "Quality measures"); a pyramid when any of its 4 split tets is; a
//! hexahedron unless its Jacobian is provably positive (`hexahedron_jacobian`).

use crate::layered::cell_topology::{PYRAMID_SPLIT_TETS, QUAD_CORNER_TRIANGLES, WEDGE_SPLIT_TETS};
use crate::geometry::vec3::P3;
use super::hexahedron_jacobian::hexahedron_is_inverted;
use crate::formats::{CellType, Mesh};
use robust::{orient2d, orient3d, Coord, Coord3D};

fn xy(p: P3) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

fn xyz(p: P3) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// True unless (a, b, c) is strictly counter-clockwise in the xy-plane (exact).
pub fn triangle_is_inverted(a: P3, b: P3, c: P3) -> bool {
    orient2d(xy(a), xy(b), xy(c)) <= 0.0
}

/// True unless the tet (a, b, c, d) has strictly positive volume, i.e. d lies on the side of the
/// right-hand normal of (a, b, c) (exact). `robust::orient3d` is positive for the opposite side.
pub fn tet_is_inverted(a: P3, b: P3, c: P3, d: P3) -> bool {
    orient3d(xyz(a), xyz(b), xyz(c), xyz(d)) >= 0.0
}

/// True when any corner triangle of the quad is not strictly counter-clockwise.
pub fn quad_is_inverted(corners: [P3; 4]) -> bool {
    QUAD_CORNER_TRIANGLES.iter().any(|t| triangle_is_inverted(corners[t[0]], corners[t[1]], corners[t[2]]))
}

/// True when any of the wedge's 18 split tets is not strictly positive.
pub fn wedge_is_inverted(corners: [P3; 6]) -> bool {
    WEDGE_SPLIT_TETS
        .iter()
        .any(|t| tet_is_inverted(corners[t[0]], corners[t[1]], corners[t[2]], corners[t[3]]))
}

/// Whether cell `i` is inverted, or `None` when its sign means nothing: cells of lower
/// dimension than the mesh (boundary lines, 3D boundary triangles) and planar cells in 3D.
pub fn cell_is_inverted(mesh: &Mesh, i: usize) -> Option<bool> {
    let kind = mesh.cell_types[i];
    if kind.dimension() != mesh.dimension {
        return None;
    }
    let p = |k: usize| mesh.points[mesh.cell(i)[k]];
    Some(match kind {
        CellType::Triangle => triangle_is_inverted(p(0), p(1), p(2)),
        CellType::Quad => quad_is_inverted([p(0), p(1), p(2), p(3)]),
        CellType::Tetra => tet_is_inverted(p(0), p(1), p(2), p(3)),
        CellType::Wedge => wedge_is_inverted([p(0), p(1), p(2), p(3), p(4), p(5)]),
        CellType::Pyramid => PYRAMID_SPLIT_TETS.iter().any(|t| tet_is_inverted(p(t[0]), p(t[1]), p(t[2]), p(t[3]))),
        CellType::Hexahedron => hexahedron_is_inverted(&std::array::from_fn(p)),
        CellType::Line => return None,
    })
}
