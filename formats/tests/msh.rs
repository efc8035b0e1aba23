//! Gmsh MSH 4.1 output: structure checked here, and Gmsh itself (tests/python/test_msh.py, the
//! repo's .venv) reads the files and reports element counts, physical groups and Jacobians.

mod common;

use blmesh_formats::{names, write, Array, CellType, Format, Mesh, Region};
use std::collections::BTreeMap;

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

/// The 2D sample plus one air triangle, which must not be written.
fn mesh_2d_with_air() -> Mesh {
    let mut m = common::mesh_2d();
    let n = m.point_count();
    m.points.push([5.0, 5.0, 0.0]);
    m.points.push([6.0, 5.0, 0.0]);
    m.points.push([5.0, 6.0, 0.0]);
    m.push_cell(CellType::Triangle, &[n, n + 1, n + 2]);
    for (name, a) in m.cell_data.iter_mut() {
        match a {
            Array::Int { components, values } => {
                let v = if name == names::REGION {
                    Region::Air.code()
                } else {
                    0
                };
                values.extend(std::iter::repeat_n(v, *components));
            }
            Array::Float { components, values } => {
                values.extend(std::iter::repeat_n(0.0, *components))
            }
        }
    }
    for a in m.point_data.values_mut() {
        match a {
            Array::Int { components, values } => {
                values.extend(std::iter::repeat_n(0, 3 * *components))
            }
            Array::Float { components, values } => {
                values.extend(std::iter::repeat_n(0.0, 3 * *components))
            }
        }
    }
    m.validate().unwrap();
    m
}

/// A 3D prism layer: a unit square split into 2×2×2 triangles at z = 0 (the wall, normals +z),
/// extruded in 2 layers of wedges, tets on top, front triangles between them (not exported), and
/// boundary quads on the side y = 0.
fn prism_block() -> Mesh {
    let mut m = Mesh::new(3);
    let n = 3; // points per side
    for k in 0..3 {
        for j in 0..n {
            for i in 0..n {
                m.points
                    .push([i as f64 * 0.5, j as f64 * 0.5, k as f64 * 0.1]);
            }
        }
    }
    let p = |i: usize, j: usize, k: usize| k * n * n + j * n + i;
    let mut wall = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            wall.push([p(i, j, 0), p(i + 1, j, 0), p(i + 1, j + 1, 0)]);
            wall.push([p(i, j, 0), p(i + 1, j + 1, 0), p(i, j + 1, 0)]);
        }
    }
    let mut region = Vec::new();
    let mut marker = Vec::new();
    let lift = |v: usize, k: usize| v + k * n * n;
    for k in 0..2 {
        for t in &wall {
            let b = t.map(|v| lift(v, k));
            let top = t.map(|v| lift(v, k + 1));
            m.push_cell(CellType::Wedge, &[b[0], b[1], b[2], top[0], top[1], top[2]]);
            region.push(Region::WallLayer.code());
            marker.push(0);
        }
    }
    // Tets on the top layer: each top triangle plus one apex above the block.
    let apex = m.points.len();
    m.points.push([0.5, 0.5, 0.6]);
    for t in &wall {
        let top = t.map(|v| lift(v, 2));
        m.push_cell(CellType::Tetra, &[top[0], top[1], top[2], apex]);
        region.push(Region::Fill.code());
        marker.push(0);
        m.push_cell(CellType::Triangle, &[top[0], top[2], top[1]]);
        region.push(Region::Front.code());
        marker.push(0); // a front is not a solver boundary
    }
    for t in &wall {
        m.push_cell(CellType::Triangle, t);
        region.push(Region::Wall.code());
        marker.push(1);
    }
    // The layers' side faces on y = 0: boundary quads of a named boundary without layers.
    for k in 0..2 {
        for i in 0..n - 1 {
            m.push_cell(
                CellType::Quad,
                &[
                    p(i, 0, k),
                    p(i + 1, 0, k),
                    p(i + 1, 0, k + 1),
                    p(i, 0, k + 1),
                ],
            );
            region.push(Region::Boundary.code());
            marker.push(3);
        }
    }
    m.cell_data.insert(
        names::REGION.into(),
        Array::Int {
            components: 1,
            values: region,
        },
    );
    m.cell_data.insert(
        names::MARKER.into(),
        Array::Int {
            components: 1,
            values: marker,
        },
    );
    m.boundary_names.insert(1, "wall".into());
    m.boundary_names.insert(3, "symmetry".into());
    m.validate().unwrap();
    m
}

/// What Gmsh must see: counts by element type, physical groups, volume element count.
fn expectation(m: &Mesh) -> String {
    let regions = m.cell_int(names::REGION).unwrap();
    let markers = m.cell_int(names::MARKER).unwrap();
    let mut elements: BTreeMap<u32, usize> = BTreeMap::new();
    let mut groups: BTreeMap<(usize, i32), usize> = BTreeMap::new();
    let mut volume = 0;
    for (i, kind) in m.cell_types.iter().enumerate() {
        if kind.dimension() == m.dimension && regions[i] != Region::Air.code() {
            *elements.entry(gmsh_type(*kind)).or_default() += 1;
            *groups.entry((m.dimension, 1)).or_default() += 1;
            volume += 1;
        } else if kind.dimension() + 1 == m.dimension && markers[i] != 0 {
            *elements.entry(gmsh_type(*kind)).or_default() += 1;
            *groups.entry((m.dimension - 1, markers[i])).or_default() += 1;
        }
    }
    let elements: Vec<String> = elements
        .iter()
        .map(|(t, n)| format!("\"{t}\": {n}"))
        .collect();
    let groups: Vec<String> = groups
        .iter()
        .map(|((d, tag), n)| {
            let name = if *d == m.dimension {
                "fluid".to_string()
            } else {
                m.boundary_names[tag].clone()
            };
            format!("\"{d} {tag}\": [\"{name}\", {n}]")
        })
        .collect();
    format!(
        "{{\"dimension\": {}, \"elements\": {{{}}}, \"groups\": {{{}}}, \"volume\": {volume}}}\n",
        m.dimension,
        elements.join(", "),
        groups.join(", ")
    )
}

fn run_gmsh_check(dir: &std::path::Path) -> std::process::Output {
    let script = common::repo_root().join("tests/python/test_msh.py");
    std::process::Command::new(common::venv_python())
        .arg(script)
        .arg(dir)
        .output()
        .expect("run python")
}

#[test]
fn gmsh_reads_counts_groups_and_positive_jacobians() {
    let dir = common::temp_dir("msh");
    for (tag, mesh) in [
        ("mesh2d", mesh_2d_with_air()),
        ("mesh3d", common::mesh_3d()),
        ("cells3d", common::mesh_3d_all_cells()),
        ("prisms", prism_block()),
    ] {
        std::fs::write(
            dir.join(format!("{tag}.msh")),
            write(&mesh, Format::Msh).unwrap(),
        )
        .unwrap();
        std::fs::write(dir.join(format!("{tag}.msh.json")), expectation(&mesh)).unwrap();
    }
    let out = run_gmsh_check(&dir);
    assert!(
        out.status.success(),
        "test_msh.py failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gmsh_check_catches_an_inverted_cell() {
    // Negative control: a clockwise triangle must be reported by the Gmsh check.
    let mut m = Mesh::new(2);
    m.points = vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    m.push_cell(CellType::Triangle, &[0, 1, 2]);
    m.cell_data.insert(
        names::REGION.into(),
        Array::Int {
            components: 1,
            values: vec![Region::Fill.code()],
        },
    );
    m.cell_data.insert(
        names::MARKER.into(),
        Array::Int {
            components: 1,
            values: vec![0],
        },
    );
    let dir = common::temp_dir("msh-inverted");
    // One cell over `points`, with the triangle's arrays, as DIR/<tag>.msh and its expectation.
    let save = |tag: &str, kind: CellType, points: &[[f64; 3]]| {
        let mut one = Mesh::new(if kind == CellType::Triangle { 2 } else { 3 });
        one.points = points.to_vec();
        one.push_cell(kind, &(0..points.len()).collect::<Vec<_>>());
        one.cell_data = m.cell_data.clone();
        std::fs::write(dir.join(format!("{tag}.msh")), write(&one, Format::Msh).unwrap()).unwrap();
        std::fs::write(dir.join(format!("{tag}.msh.json")), expectation(&one)).unwrap();
    };
    save("cw", CellType::Triangle, &m.points);
    // And a wedge and a hexahedron whose bottoms turn clockwise seen from their tops, a pyramid
    // with its apex below its base.
    let (o, l) = (0.0, 1.0);
    save("wedge", CellType::Wedge, &[[o, o, o], [o, l, o], [l, o, o], [o, o, l], [o, l, l], [l, o, l]]);
    save(
        "hexahedron",
        CellType::Hexahedron,
        &[[o, o, o], [o, l, o], [l, l, o], [l, o, o], [o, o, l], [o, l, l], [l, l, l], [l, o, l]],
    );
    save("pyramid", CellType::Pyramid, &[[o, o, o], [l, o, o], [l, l, o], [o, l, o], [0.5, 0.5, -l]]);
    let out = run_gmsh_check(&dir);
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        report.contains("cw.msh: element type 2: Jacobian"),
        "{report}"
    );
    for expected in [
        "wedge.msh: element type 6: Jacobian",
        "hexahedron.msh: element type 5: Jacobian",
        "hexahedron.msh: element type 5: minSJ",
        "pyramid.msh: element type 7: Jacobian",
        "pyramid.msh: element type 7: minSJ",
    ] {
        assert!(report.contains(expected), "{expected}: {report}");
    }
    assert!(
        !out.status.success(),
        "an inverted triangle passed the Gmsh check: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("Jacobian"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn structure_of_the_2d_file() {
    let m = mesh_2d_with_air();
    let text = String::from_utf8(write(&m, Format::Msh).unwrap()).unwrap();
    let section = |name: &str| -> Vec<&str> {
        let start = text
            .find(&format!("${name}\n"))
            .unwrap_or_else(|| panic!("no ${name}"))
            + name.len()
            + 2;
        let end = text.find(&format!("$End{name}\n")).unwrap();
        text[start..end].lines().collect()
    };
    assert_eq!(section("MeshFormat"), ["4.1 0 8"]);
    assert_eq!(
        section("PhysicalNames"),
        [
            "4",
            "1 1 \"wall\"",
            "1 2 \"farfield\"",
            "1 7 \"outlet\"",
            "2 1 \"fluid\""
        ]
    );
    // 3 boundary curves + 1 surface; the air triangle's 3 points are not written.
    assert_eq!(section("Entities")[0], "0 3 1 0");
    assert_eq!(
        section("Nodes")[0],
        format!("1 {} 1 {}", m.point_count() - 3, m.point_count() - 3)
    );
    let elements = section("Elements");
    assert_eq!(
        elements[0], "5 13 1 13",
        "3 line blocks + triangle and quad blocks, 13 elements (air excluded)"
    );
    assert!(
        write(&m, Format::Msh).unwrap() == write(&m, Format::Msh).unwrap(),
        "deterministic"
    );
}

#[test]
fn refuses_meshes_without_volume_cells_or_with_bad_markers() {
    let mut m = Mesh::new(2);
    m.points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    m.push_cell(CellType::Line, &[0, 1]);
    assert!(write(&m, Format::Msh)
        .unwrap_err()
        .0
        .contains("no volume cells"));
    let mut m = common::mesh_2d();
    let markers = match m.cell_data.get_mut(names::MARKER).unwrap() {
        Array::Int { values, .. } => values,
        _ => unreachable!(),
    };
    *markers.last_mut().unwrap() = -3;
    assert!(write(&m, Format::Msh)
        .unwrap_err()
        .0
        .contains("must be positive"));
}

#[test]
fn without_a_marker_array_groups_come_from_regions() {
    let mut m = common::mesh_2d();
    m.cell_data.remove(names::MARKER);
    let text = String::from_utf8(write(&m, Format::Msh).unwrap()).unwrap();
    assert!(
        text.contains("$PhysicalNames\n3\n1 1 \"wall\"\n1 2 \"farfield\"\n2 1 \"fluid\"\n$EndPhysicalNames"),
        "{}",
        &text[..200]
    );
    let su2 = String::from_utf8(write(&m, Format::Su2).unwrap()).unwrap();
    assert!(su2.contains("NMARK= 2\nMARKER_TAG= wall\nMARKER_ELEMS= 3\n"));
    assert!(su2.contains("MARKER_TAG= farfield\nMARKER_ELEMS= 1\n"));
}
