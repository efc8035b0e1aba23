//! SU2 native mesh writer ("SU2 mesh file format", su2code.github.io): NDIME, NELEM with VTK type
//! ids, NPOIN, and NMARK with one MARKER_TAG / MARKER_ELEMS per boundary group; 0-based indices.
//! Volume cells are every cell of the mesh's dimension except air; boundary groups are named from
//! `boundary_names` (see `solver_mesh`). SU2 uses VTK's type ids (tetra 10, hexahedron 12, wedge
//! 13, pyramid 14) and node orderings, which are ours.

use crate::solver_mesh::SolverMesh;
use crate::{FormatError, Mesh};
use std::fmt::Write as _;

pub fn write(mesh: &Mesh) -> Result<Vec<u8>, FormatError> {
    let sm = SolverMesh::new(mesh)?;
    let dim = mesh.dimension;
    let mut s = String::new();
    writeln!(s, "NDIME= {dim}").unwrap();
    writeln!(s, "NELEM= {}", sm.volume.len()).unwrap();
    for (k, &c) in sm.volume.iter().enumerate() {
        write!(s, "{}", mesh.cell_types[c].vtk_id()).unwrap();
        for &v in mesh.cell(c) {
            write!(s, " {}", sm.new_index[v]).unwrap();
        }
        writeln!(s, " {k}").unwrap();
    }
    writeln!(s, "NPOIN= {}", sm.points.len()).unwrap();
    for (k, &p) in sm.points.iter().enumerate() {
        let [x, y, z] = mesh.points[p];
        if dim == 2 {
            writeln!(s, "{x:e} {y:e} {k}").unwrap();
        } else {
            writeln!(s, "{x:e} {y:e} {z:e} {k}").unwrap();
        }
    }
    writeln!(s, "NMARK= {}", sm.groups.len()).unwrap();
    for g in &sm.groups {
        writeln!(s, "MARKER_TAG= {}", g.name).unwrap();
        writeln!(s, "MARKER_ELEMS= {}", g.cells.len()).unwrap();
        for &c in &g.cells {
            write!(s, "{}", mesh.cell_types[c].vtk_id()).unwrap();
            for &v in mesh.cell(c) {
                write!(s, " {}", sm.new_index[v]).unwrap();
            }
            s.push('\n');
        }
    }
    Ok(s.into_bytes())
}
