//! Topology of the cells as const tables: the sub-simplices whose signs decide inversion and the
//! faces whose corner angles decide skewness.
//!
//! Vertex order is VTK's. A quad (a, b, c, d) is counter-clockwise in 2D. A wedge has its bottom
//! triangle (0, 1, 2) and its top (3, 4, 5), vertex 3 above 0, 4 above 1, 5 above 2; blmesh's
//! convention (SPEC.md §2: a wall triangle's right-hand normal points into the fluid, and the
//! wall triangle is a prism's bottom) makes a valid wedge one whose bottom triangle's right-hand
//! normal points towards its top. That is also the orientation of VTK's own reference wedge
//! (`vtkWedge` parametric coordinates (0,0,0) (1,0,0) (0,1,0) / z = 1, so a positive Jacobian) and
//! of Gmsh's prism, although vtkWedge's header comment words it the other way round.
//!
//! The 4 corner triangles of a quad are both diagonal splits; all 4 positive ⇔ strictly convex
//! (DESIGN.md, "Cells"). The 18 tets of a prism are the 3 tets of each of its 6 valid diagonal
//! splits (Dompierre et al., "How to subdivide pyramids, prisms and hexahedra into tetrahedra",
//! 1999): a split is a total order of the three vertical edges; on each side face the diagonal
//! runs from the earlier edge's bottom to the later edge's top. The cap tets repeat (12 distinct).
//! Pyramids and hexahedra follow formats/SPEC.md §3a; a hexahedron's positivity is not a set of
//! sub-tets but the Bézier coefficients of `quality::hexahedron_jacobian`.

use crate::formats::CellType;

/// Corner triangles of a quad (a, b, c, d): (a,b,c), (a,c,d), (a,b,d), (b,c,d). Each is positive
/// (counter-clockwise) in a strictly convex counter-clockwise quad.
pub const QUAD_CORNER_TRIANGLES: [[usize; 3]; 4] = [[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]];

/// The 18 tets of a wedge: 3 per diagonal split, for the 6 orders of the vertical edges.
/// Each is positively oriented (`inverted::tet_is_inverted` false) in a valid wedge.
pub const WEDGE_SPLIT_TETS: [[usize; 4]; 18] = [
    // vertical edges in the order 0, 1, 2
    [0, 1, 2, 5],
    [0, 1, 5, 4],
    [0, 3, 4, 5],
    // order 0, 2, 1
    [0, 2, 4, 1],
    [0, 2, 5, 4],
    [0, 3, 4, 5],
    // order 1, 0, 2
    [1, 0, 5, 2],
    [1, 0, 3, 5],
    [1, 4, 5, 3],
    // order 1, 2, 0
    [1, 2, 0, 3],
    [1, 2, 3, 5],
    [1, 4, 5, 3],
    // order 2, 0, 1
    [2, 0, 1, 4],
    [2, 0, 4, 3],
    [2, 5, 3, 4],
    // order 2, 1, 0
    [2, 1, 3, 0],
    [2, 1, 4, 3],
    [2, 5, 3, 4],
];

/// Triangular faces of a tet (orientation irrelevant: used for angles only).
pub const TET_FACES: [[usize; 3]; 4] = [[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]];

/// Triangular faces of a wedge: bottom and top.
pub const WEDGE_TRIANGLE_FACES: [[usize; 3]; 2] = [[0, 1, 2], [3, 4, 5]];

/// Quadrilateral side faces of a wedge, each a cycle of its 4 corners.
pub const WEDGE_QUAD_FACES: [[usize; 4]; 3] = [[0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]];

/// The 4 tets of a pyramid (base 0 1 2 3 counter-clockwise seen from the apex 4): the base split
/// along both diagonals, each half joined to the apex. All 4 positive ⇔ the base is strictly
/// convex and the apex strictly on its positive side.
pub const PYRAMID_SPLIT_TETS: [[usize; 4]; 4] = [[0, 1, 2, 4], [0, 2, 3, 4], [0, 1, 3, 4], [1, 2, 3, 4]];

/// Triangular faces of a pyramid, outward by the right-hand rule.
pub const PYRAMID_TRIANGLE_FACES: [[usize; 3]; 4] = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];

/// The base of a pyramid, outward by the right-hand rule.
pub const PYRAMID_QUAD_FACES: [[usize; 4]; 1] = [[0, 3, 2, 1]];

/// Faces of a hexahedron (bottom 0 1 2 3, top 4 5 6 7, 4 above 0), outward by the right-hand rule.
pub const HEXAHEDRON_QUAD_FACES: [[usize; 4]; 6] =
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];

/// Every face of a cell of this type as a cycle of local vertex indices; a 2D cell is its own
/// only face and a line its own only edge.
pub fn faces(kind: CellType) -> Vec<&'static [usize]> {
    const LINE: [usize; 2] = [0, 1];
    const TRIANGLE: [usize; 3] = [0, 1, 2];
    const QUAD: [usize; 4] = [0, 1, 2, 3];
    match kind {
        CellType::Line => vec![&LINE],
        CellType::Triangle => vec![&TRIANGLE],
        CellType::Quad => vec![&QUAD],
        CellType::Tetra => TET_FACES.iter().map(|f| &f[..]).collect(),
        CellType::Wedge => {
            WEDGE_TRIANGLE_FACES.iter().map(|f| &f[..]).chain(WEDGE_QUAD_FACES.iter().map(|f| &f[..])).collect()
        }
        CellType::Pyramid => {
            PYRAMID_TRIANGLE_FACES.iter().map(|f| &f[..]).chain(PYRAMID_QUAD_FACES.iter().map(|f| &f[..])).collect()
        }
        CellType::Hexahedron => HEXAHEDRON_QUAD_FACES.iter().map(|f| &f[..]).collect(),
    }
}
