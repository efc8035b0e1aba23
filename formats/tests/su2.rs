//! SU2 native output: parsed back here and compared with the mesh it came from.

mod common;

use blmesh_formats::{names, write, Format, Mesh, Region};

/// An element: VTK type id and node indices.
type Element = (u8, Vec<usize>);

/// A parsed SU2 file: dimension, elements (type, nodes), points, markers (tag, elements).
struct Su2 {
    dimension: usize,
    elements: Vec<Element>,
    points: Vec<Vec<f64>>,
    markers: Vec<(String, Vec<Element>)>,
}

fn parse(text: &str) -> Su2 {
    let mut lines = text.lines();
    let mut value = |key: &str| -> String {
        let l = lines.next().unwrap_or_else(|| panic!("missing {key}"));
        l.strip_prefix(key)
            .unwrap_or_else(|| panic!("expected {key}, found '{l}'"))
            .trim()
            .to_string()
    };
    let dimension: usize = value("NDIME=").parse().unwrap();
    let nelem: usize = value("NELEM=").parse().unwrap();
    let mut lines_vec: Vec<&str> = text.lines().skip(2).collect();
    let mut elements = Vec::new();
    for (k, l) in lines_vec.drain(..nelem).enumerate() {
        let v: Vec<usize> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
        assert_eq!(*v.last().unwrap(), k, "element index");
        elements.push((v[0] as u8, v[1..v.len() - 1].to_vec()));
    }
    let mut it = lines_vec.into_iter();
    let npoin: usize = it
        .next()
        .unwrap()
        .strip_prefix("NPOIN=")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let mut points = Vec::new();
    for k in 0..npoin {
        let v: Vec<f64> = it
            .next()
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(v.len(), dimension + 1);
        assert_eq!(v[dimension] as usize, k, "point index");
        points.push(v[..dimension].to_vec());
    }
    let nmark: usize = it
        .next()
        .unwrap()
        .strip_prefix("NMARK=")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let mut markers = Vec::new();
    for _ in 0..nmark {
        let tag = it
            .next()
            .unwrap()
            .strip_prefix("MARKER_TAG=")
            .unwrap()
            .trim()
            .to_string();
        let n: usize = it
            .next()
            .unwrap()
            .strip_prefix("MARKER_ELEMS=")
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        let elems = (0..n)
            .map(|_| {
                let v: Vec<usize> = it
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                (v[0] as u8, v[1..].to_vec())
            })
            .collect();
        markers.push((tag, elems));
    }
    assert!(it.next().is_none(), "trailing content");
    Su2 {
        dimension,
        elements,
        points,
        markers,
    }
}

/// Every exported element must be the original cell through the exported points' coordinates.
fn check_against(mesh: &Mesh, su2: &Su2) {
    assert_eq!(su2.dimension, mesh.dimension);
    let regions = mesh.cell_int(names::REGION).unwrap();
    let markers = mesh.cell_int(names::MARKER).unwrap();
    let coords = |nodes: &[usize]| -> Vec<Vec<f64>> {
        nodes.iter().map(|&n| su2.points[n].clone()).collect()
    };
    let original = |cell: usize| -> Vec<Vec<f64>> {
        mesh.cell(cell)
            .iter()
            .map(|&v| mesh.points[v][..mesh.dimension].to_vec())
            .collect()
    };
    let volume: Vec<usize> = (0..mesh.cell_count())
        .filter(|&c| {
            mesh.cell_types[c].dimension() == mesh.dimension && regions[c] != Region::Air.code()
        })
        .collect();
    assert_eq!(su2.elements.len(), volume.len());
    for (e, &c) in su2.elements.iter().zip(&volume) {
        assert_eq!(e.0, mesh.cell_types[c].vtk_id());
        assert_eq!(coords(&e.1), original(c), "element of cell {c}");
    }
    let names: Vec<&String> = mesh.boundary_names.values().collect();
    assert_eq!(su2.markers.len(), mesh.boundary_names.len());
    for (tag, elems) in &su2.markers {
        let marker = *mesh
            .boundary_names
            .iter()
            .find(|(_, n)| *n == tag)
            .unwrap_or_else(|| panic!("unknown tag {tag} ({names:?})"))
            .0;
        let cells: Vec<usize> = (0..mesh.cell_count())
            .filter(|&c| {
                markers[c] == marker && mesh.cell_types[c].dimension() + 1 == mesh.dimension
            })
            .collect();
        assert_eq!(elems.len(), cells.len(), "marker {tag}");
        for (e, &c) in elems.iter().zip(&cells) {
            assert_eq!(coords(&e.1), original(c), "marker {tag} cell {c}");
        }
    }
    // Points are compact: each one is used.
    let mut used = vec![false; su2.points.len()];
    for (_, nodes) in su2
        .elements
        .iter()
        .chain(su2.markers.iter().flat_map(|m| &m.1))
    {
        for &n in nodes {
            used[n] = true;
        }
    }
    assert!(used.iter().all(|&u| u), "unused points in the .su2 file");
}

#[test]
fn su2_holds_the_volume_cells_and_one_marker_per_boundary_name() {
    for mesh in [
        common::mesh_2d(),
        common::mesh_3d(),
        common::mesh_3d_all_cells(),
    ] {
        let bytes = write(&mesh, Format::Su2).unwrap();
        assert_eq!(bytes, write(&mesh, Format::Su2).unwrap(), "deterministic");
        let su2 = parse(std::str::from_utf8(&bytes).unwrap());
        check_against(&mesh, &su2);
    }
    let text = String::from_utf8(write(&common::mesh_2d(), Format::Su2).unwrap()).unwrap();
    assert!(
        text.starts_with("NDIME= 2\nNELEM= 7\n9 "),
        "{}",
        &text[..40]
    );
    assert!(text.contains("NMARK= 3\nMARKER_TAG= wall\nMARKER_ELEMS= 3\n3 "));
}

#[test]
fn su2_refuses_a_mesh_without_volume_cells() {
    let mut m = Mesh::new(3);
    m.points = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    m.push_cell(blmesh_formats::CellType::Triangle, &[0, 1, 2]);
    assert!(write(&m, Format::Su2)
        .unwrap_err()
        .0
        .contains("no volume cells"));
}
