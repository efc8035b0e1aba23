//! Gmsh MSH 4.1 ASCII writer ("Gmsh reference manual", section "MSH file format") with physical
//! groups: one per boundary marker (lines in 2D, triangles/quads in 3D, named from
//! `boundary_names`) and "fluid" for the volume cells (every triangle/quad in 2D, every tetra,
//! hexahedron, wedge and pyramid in 3D, except air). Each group is one elementary entity of the same
//! tag order; all nodes sit in the fluid entity. Physical tags are the markers (which must be
//! positive); the fluid is tag 1 of the top dimension.
//!
//! Node orderings (the manual's section "Node ordering" against VTK's reference cells,
//! `vtkHexahedron`, `vtkWedge`, `vtkPyramid`): Gmsh's line, triangle, quad, tetrahedron, hexahedron
//! (bottom 0 1 2 3, top 4 5 6 7 above them) and pyramid (base 0 1 2 3, apex 4) are VTK's, and our
//! wedge (bottom 0 1 2 whose right-hand normal points to the top 3 4 5) is Gmsh's prism, so cells
//! are written in blmesh's order unchanged: 2D cells counter-clockwise in xy and positive 3D cells
//! have positive Gmsh Jacobians (formats/tests/msh.rs checks this with gmsh itself).

use crate::solver_mesh::SolverMesh;
use crate::{CellType, FormatError, Mesh};
use std::fmt::Write as _;

/// Gmsh element type numbers.
fn gmsh_type(kind: CellType) -> u32 {
    match kind {
        CellType::Line => 1,
        CellType::Triangle => 2,
        CellType::Quad => 3,
        CellType::Tetra => 4,
        CellType::Hexahedron => 5,
        CellType::Wedge => 6,
        CellType::Pyramid => 7,
    }
}

pub fn write(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let sm = SolverMesh::new(mesh)?;
    let dim = mesh.dimension;
    let mut s = String::new();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    s.push_str(&physical_names(&sm, dim)?);

    // Entities: boundary entity k+1 carries group k; the fluid entity is tag 1 of dimension `dim`.
    let bbox = |cells: &mut dyn Iterator<Item = usize>| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for c in cells {
            for &v in mesh.cell(c) {
                for k in 0..3 {
                    lo[k] = lo[k].min(mesh.points[v][k]);
                    hi[k] = hi[k].max(mesh.points[v][k]);
                }
            }
        }
        format!(
            "{:e} {:e} {:e} {:e} {:e} {:e}",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        )
    };
    s.push_str("$Entities\n");
    let (curves, surfaces, volumes) = if dim == 2 {
        (sm.groups.len(), 1, 0)
    } else {
        (0, sm.groups.len(), 1)
    };
    writeln!(s, "0 {curves} {surfaces} {volumes}").unwrap();
    for (k, g) in sm.groups.iter().enumerate() {
        writeln!(
            s,
            "{} {} 1 {} 0",
            k + 1,
            bbox(&mut g.cells.iter().copied()),
            g.marker
        )
        .unwrap();
    }
    writeln!(s, "1 {} 1 1 0", bbox(&mut sm.volume.iter().copied())).unwrap();
    s.push_str("$EndEntities\n");

    // Nodes: one block in the fluid entity; tags are exported indices + 1.
    let n = sm.points.len();
    s.push_str("$Nodes\n");
    writeln!(s, "1 {n} 1 {n}").unwrap();
    writeln!(s, "{dim} 1 0 {n}").unwrap();
    for k in 1..=n {
        writeln!(s, "{k}").unwrap();
    }
    for &p in &sm.points {
        let [x, y, z] = mesh.points[p];
        writeln!(s, "{x:e} {y:e} {z:e}").unwrap();
    }
    s.push_str("$EndNodes\n");

    // Elements: one block per (entity, element type), boundary groups first.
    let mut blocks: Vec<(usize, usize, CellType, Vec<usize>)> = Vec::new();
    let mut add_blocks = |entity_dim: usize, entity: usize, cells: &[usize]| {
        for kind in [
            CellType::Line,
            CellType::Triangle,
            CellType::Quad,
            CellType::Tetra,
            CellType::Hexahedron,
            CellType::Wedge,
            CellType::Pyramid,
        ] {
            let of_kind: Vec<usize> = cells
                .iter()
                .copied()
                .filter(|&c| mesh.cell_types[c] == kind)
                .collect();
            if !of_kind.is_empty() {
                blocks.push((entity_dim, entity, kind, of_kind));
            }
        }
    };
    for (k, g) in sm.groups.iter().enumerate() {
        add_blocks(dim - 1, k + 1, &g.cells);
    }
    add_blocks(dim, 1, &sm.volume);
    let total: usize = blocks.iter().map(|b| b.3.len()).sum();
    s.push_str("$Elements\n");
    writeln!(s, "{} {total} 1 {total}", blocks.len()).unwrap();
    let mut tag = 0;
    for (entity_dim, entity, kind, cells) in &blocks {
        writeln!(
            s,
            "{entity_dim} {entity} {} {}",
            gmsh_type(*kind),
            cells.len()
        )
        .unwrap();
        for &c in cells {
            tag += 1;
            write!(s, "{tag}").unwrap();
            for &v in mesh.cell(c) {
                write!(s, " {}", sm.new_index[v] + 1).unwrap();
            }
            s.push('\n');
        }
    }
    s.push_str("$EndElements\n");
    Ok(s.into_bytes())
}

/// `$PhysicalNames`: the boundary groups and the fluid (both versions); refuses a marker that
/// cannot be a physical tag.
fn physical_names(sm: &SolverMesh, dim: usize) -> Result<String, FormatError> {
    for g in &sm.groups {
        if g.marker <= 0 {
            crate::bail!(
                "boundary marker {} ('{}') cannot be a Gmsh physical tag (must be positive)",
                g.marker,
                g.name
            );
        }
    }
    let mut s = String::from("$PhysicalNames\n");
    writeln!(s, "{}", sm.groups.len() + 1).unwrap();
    for g in &sm.groups {
        writeln!(s, "{} {} \"{}\"", dim - 1, g.marker, g.name).unwrap();
    }
    writeln!(s, "{dim} 1 \"fluid\"").unwrap();
    s.push_str("$EndPhysicalNames\n");
    Ok(s)
}

/// Gmsh MSH 2.2 ASCII, the legacy version many FEM codes still read exclusively: the physical
/// groups, element types and node orderings of [`write`]. Each element carries two tags, its
/// physical group (the marker; 1 for the fluid) and its elementary entity (numbered as in
/// [`write`]); boundary groups come first, then the volume cells, each in mesh order.
pub fn write_version_2(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let sm = SolverMesh::new(mesh)?;
    let dim = mesh.dimension;
    let mut s = String::new();
    s.push_str("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
    s.push_str(&physical_names(&sm, dim)?);

    writeln!(s, "$Nodes\n{}", sm.points.len()).unwrap();
    for (k, &p) in sm.points.iter().enumerate() {
        let [x, y, z] = mesh.points[p];
        writeln!(s, "{} {x:e} {y:e} {z:e}", k + 1).unwrap();
    }
    s.push_str("$EndNodes\n");

    // (physical tag, elementary entity, cells)
    let boundary = sm.groups.iter().enumerate().map(|(k, g)| (g.marker, k + 1, &g.cells));
    let groups: Vec<(i32, usize, &Vec<usize>)> = boundary.chain(std::iter::once((1, 1, &sm.volume))).collect();
    let total: usize = groups.iter().map(|g| g.2.len()).sum();
    writeln!(s, "$Elements\n{total}").unwrap();
    let mut tag = 0;
    for (physical, entity, cells) in groups {
        for &c in cells {
            tag += 1;
            write!(s, "{tag} {} 2 {physical} {entity}", gmsh_type(mesh.cell_types[c])).unwrap();
            for &v in mesh.cell(c) {
                write!(s, " {}", sm.new_index[v] + 1).unwrap();
            }
            s.push('\n');
        }
    }
    s.push_str("$EndElements\n");
    Ok(s.into_bytes())
}
