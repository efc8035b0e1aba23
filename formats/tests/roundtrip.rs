//! Round trips of the intermediate format (.vtu and .vtk): every cell type and array kind,
//! parameters, boundary names, dimension; determinism; malformed input; and files read and
//! re-written by pyvista (tests/python/test_formats.py, run with the repo's .venv).

mod common;

use blmesh_formats::{read, write, Array, CellType, Format, Mesh};
use std::fmt::Write as _;

const FORMATS: [Format; 2] = [Format::Vtu, Format::Vtk];

fn roundtrip(mesh: &Mesh, format: Format) -> Mesh {
    let bytes = write(mesh, format).expect("write");
    read(&bytes, format).unwrap_or_else(|e| panic!("read back .{}: {e}", format.name()))
}

#[test]
fn every_cell_type_and_array_survives_exactly() {
    for mesh in [
        common::mesh_2d(),
        common::mesh_3d(),
        common::mesh_3d_all_cells(),
    ] {
        for format in FORMATS {
            let back = roundtrip(&mesh, format);
            assert_eq!(
                back,
                mesh,
                ".{} round trip of a {}D mesh",
                format.name(),
                mesh.dimension
            );
        }
    }
    // The samples really cover what they claim.
    let (m2, m3) = (common::mesh_2d(), common::mesh_3d());
    let types: std::collections::BTreeSet<_> = m2
        .cell_types
        .iter()
        .chain(&m3.cell_types)
        .chain(&common::mesh_3d_all_cells().cell_types)
        .copied()
        .collect();
    assert_eq!(
        types.len(),
        7,
        "line, triangle, quad, tetra, hexahedron, wedge, pyramid"
    );
    let kinds: std::collections::BTreeSet<_> = m2
        .cell_data
        .values()
        .chain(m2.point_data.values())
        .chain(m3.cell_data.values())
        .map(|a| (matches!(a, Array::Int { .. }), a.components()))
        .collect();
    assert_eq!(
        kinds.len(),
        6,
        "Int and Float with 1, 2 and 3 components: {kinds:?}"
    );
}

#[test]
fn dimension_parameters_and_names_survive_alone() {
    for dimension in [2, 3] {
        let mut m = Mesh::new(dimension);
        m.points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        m.push_cell(CellType::Line, &[0, 1]);
        m.parameters.insert("first_height".into(), 2.5e-7);
        m.parameters.insert("growth".into(), std::f64::consts::PI);
        m.boundary_names.insert(-4, "negative_marker".into());
        m.boundary_names.insert(12, "inlet".into());
        for format in FORMATS {
            assert_eq!(roundtrip(&m, format), m);
        }
    }
    // No cells, no arrays at all.
    let mut empty = Mesh::new(3);
    empty.points = vec![[1.0, 2.0, 3.0]];
    for format in FORMATS {
        assert_eq!(roundtrip(&empty, format), empty);
    }
}

#[test]
fn writing_is_deterministic() {
    for mesh in [
        common::mesh_2d(),
        common::mesh_3d(),
        common::mesh_3d_all_cells(),
    ] {
        for format in FORMATS {
            let a = write(&mesh, format).unwrap();
            let b = write(&mesh.clone(), format).unwrap();
            assert_eq!(a, b, ".{} output differs between two writes", format.name());
            let again = write(&read(&a, format).unwrap(), format).unwrap();
            assert_eq!(
                a,
                again,
                ".{} output differs after a read/write cycle",
                format.name()
            );
        }
    }
}

#[test]
fn writer_refuses_what_cannot_be_encoded() {
    let mut m = common::mesh_2d();
    m.boundary_names.insert(9, "has space".into());
    assert!(write(&m, Format::Vtu)
        .unwrap_err()
        .0
        .contains("boundary name"));
    let mut m = common::mesh_2d();
    m.parameters.insert("growth".into(), f64::NAN);
    assert!(write(&m, Format::Vtk).unwrap_err().0.contains("growth"));
    let mut m = common::mesh_2d();
    m.cell_data.insert(
        "short".into(),
        Array::Int {
            components: 1,
            values: vec![1, 2],
        },
    );
    assert!(write(&m, Format::Vtu).is_err());
    let mut m = common::mesh_2d();
    m.boundary_names.insert(9, "wall".into()); // "wall" is marker 1 already
    assert!(write(&m, Format::Vtu)
        .unwrap_err()
        .0
        .contains("two markers"));
}

/// A hand-written ascii .vtu (points flattened, cells as (type, vertices)).
fn ascii_vtu(points: &[f64], cells: &[(u8, &[i64])], field: &str) -> Vec<u8> {
    let mut conn = String::new();
    let mut offsets = String::new();
    let mut types = String::new();
    let mut end = 0;
    for (t, v) in cells {
        for x in *v {
            write!(conn, "{x} ").unwrap();
        }
        end += v.len();
        write!(offsets, "{end} ").unwrap();
        write!(types, "{t} ").unwrap();
    }
    let pts: Vec<String> = points.iter().map(|p| format!("{p}")).collect();
    format!(
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
  <UnstructuredGrid>{field}
    <Piece NumberOfPoints="{}" NumberOfCells="{}">
      <Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">{}</DataArray></Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">{conn}</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">{offsets}</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">{types}</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
"#,
        points.len() / 3,
        cells.len(),
        pts.join(" ")
    )
    .into_bytes()
}

const TRIANGLE: [f64; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

#[test]
fn foreign_files_without_blmesh_field_data_read_with_inferred_dimension() {
    let m = read(&ascii_vtu(&TRIANGLE, &[(5, &[0, 1, 2])], ""), Format::Vtu).unwrap();
    assert_eq!((m.dimension, m.cell_count(), m.point_count()), (2, 1, 3));
    let lifted = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5];
    let m = read(&ascii_vtu(&lifted, &[(5, &[0, 1, 2])], ""), Format::Vtu).unwrap();
    assert_eq!(m.dimension, 3);
}

fn assert_one_line_error(bytes: &[u8], format: Format, needle: &str) {
    match read(bytes, format) {
        Ok(_) => panic!(
            "accepted bad .{} input (expected an error containing '{needle}')",
            format.name()
        ),
        Err(e) => {
            assert!(!e.0.contains('\n'), "multi-line error: {e}");
            assert!(
                e.0.contains(needle),
                "error '{e}' does not mention '{needle}'"
            );
        }
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    for format in FORMATS {
        assert_one_line_error(b"", format, "empty");
        assert_one_line_error(b"   \n", format, "empty");
        let garbage: Vec<u8> = (0..4096u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
            .collect();
        assert_one_line_error(&garbage, format, "");
        // Truncated anywhere: every cut of a real file fails cleanly or (at the very end) reads.
        for mesh in [
            common::mesh_2d(),
            common::mesh_3d(),
            common::mesh_3d_all_cells(),
        ] {
            let bytes = write(&mesh, format).unwrap();
            let step = (bytes.len() / 97).max(1);
            for cut in (0..bytes.len() - 1).step_by(step) {
                let Ok(m) = read(&bytes[..cut], format) else {
                    continue;
                };
                if bytes[cut..].iter().all(u8::is_ascii_whitespace) {
                    continue; // only trailing newlines were cut
                }
                // The legacy encoding has no end marker (SPEC.md, "Encoding"): a cut exactly at
                // the end of a section reads as a smaller mesh. Anything else must fail.
                let at_section_end = bytes[cut - 1] == b'\n'
                    && bytes[cut..]
                        .iter()
                        .take_while(|b| **b != b'\n')
                        .all(|b| b.is_ascii_graphic() || *b == b' ');
                assert!(
                    format == Format::Vtk && at_section_end && m != mesh,
                    ".{} truncated to {cut} of {} bytes was accepted ({} cells)",
                    format.name(),
                    bytes.len(),
                    m.cell_count()
                );
            }
        }
    }
    // A cell index out of range, a NaN coordinate, an unsupported cell type.
    assert_one_line_error(
        &ascii_vtu(&TRIANGLE, &[(5, &[0, 1, 3])], ""),
        Format::Vtu,
        "point 3",
    );
    let mut nan = TRIANGLE;
    nan[4] = f64::NAN;
    assert_one_line_error(
        &ascii_vtu(&nan, &[(5, &[0, 1, 2])], ""),
        Format::Vtu,
        "non-finite",
    );
    let hex_points: Vec<f64> = (0..8)
        .flat_map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64])
        .collect();
    // A voxel (VTK type 11) is a hexahedron in another vertex order: refused, not reordered.
    assert_one_line_error(
        &ascii_vtu(&hex_points, &[(11, &[0, 1, 2, 3, 4, 5, 6, 7])], ""),
        Format::Vtu,
        "VTK type 11 (voxel)",
    );
    let hexahedron = read(
        &ascii_vtu(&hex_points, &[(12, &[0, 1, 3, 2, 4, 5, 7, 6])], ""),
        Format::Vtu,
    )
    .unwrap();
    assert_eq!(
        (hexahedron.dimension, hexahedron.cell_types.as_slice()),
        (3, [CellType::Hexahedron].as_slice())
    );
    assert_one_line_error(
        &ascii_vtu(&hex_points, &[(12, &[0, 1, 3, 2, 4, 5, 7])], ""),
        Format::Vtu,
        "(hexahedron) has 7 vertices",
    );
    assert_one_line_error(
        &ascii_vtu(&hex_points, &[(14, &[0, 1, 3, 2])], ""),
        Format::Vtu,
        "(pyramid) has 4 vertices",
    );
    assert_one_line_error(
        &ascii_vtu(&TRIANGLE, &[(5, &[0, 1])], ""),
        Format::Vtu,
        "2 vertices",
    );
    assert_one_line_error(
        &ascii_vtu(&TRIANGLE, &[(5, &[0, -1, 2])], ""),
        Format::Vtu,
        "negative",
    );
    let newer = r#"<FieldData><DataArray type="Int32" Name="blmesh_format_version" NumberOfTuples="1" format="ascii">99</DataArray></FieldData>"#;
    assert_one_line_error(
        &ascii_vtu(&TRIANGLE, &[(5, &[0, 1, 2])], newer),
        Format::Vtu,
        "version 99",
    );
    let bad_dim = r#"<FieldData><DataArray type="Int32" Name="blmesh_dimension" NumberOfTuples="1" format="ascii">4</DataArray></FieldData>"#;
    assert_one_line_error(
        &ascii_vtu(&TRIANGLE, &[(5, &[0, 1, 2])], bad_dim),
        Format::Vtu,
        "expected 2 or 3",
    );
    let poly = b"<VTKFile type=\"PolyData\"><PolyData><Piece/></PolyData></VTKFile>";
    assert_one_line_error(poly, Format::Vtu, "PolyData");

    // Legacy: NaN, index out of range, a wrong keyword, a hexahedron.
    let legacy = |points: &str, cells: &str, types: &str| {
        format!("# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n{points}\nCELLS 1 4\n{cells}\nCELL_TYPES 1\n{types}\n").into_bytes()
    };
    let ok = legacy("0 0 0 1 0 0 0 1 0", "3 0 1 2", "5");
    assert_eq!(read(&ok, Format::Vtk).unwrap().cell_count(), 1);
    assert_one_line_error(
        &legacy("0 0 0 1 nan 0 0 1 0", "3 0 1 2", "5"),
        Format::Vtk,
        "non-finite",
    );
    assert_one_line_error(
        &legacy("0 0 0 1 0 0 0 1 0", "3 0 1 7", "5"),
        Format::Vtk,
        "point 7",
    );
    assert_one_line_error(
        &legacy("0 0 0 1 0 0 0 1 0", "3 0 1 2", "7"),
        Format::Vtk,
        "VTK type 7 (polygon)",
    );
    assert_one_line_error(
        &legacy("0 0 0 1 0 0 0 1", "3 0 1 2", "5"),
        Format::Vtk,
        "not a number",
    );
    assert_one_line_error(
        b"# vtk DataFile Version 4.2\nt\nASCII\nDATASET STRUCTURED_POINTS\n",
        Format::Vtk,
        "STRUCTURED_POINTS",
    );
}

/// JSON describing a sample for the python test: counts, cell types, arrays, field data.
fn expectation(mesh: &Mesh) -> String {
    let mut types = std::collections::BTreeMap::new();
    for t in &mesh.cell_types {
        *types.entry(t.vtk_id()).or_insert(0) += 1;
    }
    let types: Vec<String> = types.iter().map(|(t, n)| format!("\"{t}\": {n}")).collect();
    let arrays = |data: &std::collections::BTreeMap<String, Array>| -> String {
        let a: Vec<String> = data
            .iter()
            .map(|(k, a)| {
                format!(
                    "\"{k}\": [{}, \"{}\"]",
                    a.components(),
                    if matches!(a, Array::Int { .. }) {
                        "int"
                    } else {
                        "float"
                    }
                )
            })
            .collect();
        a.join(", ")
    };
    let mut field = vec![
        format!("\"blmesh_format_version\": 1"),
        format!("\"blmesh_dimension\": {}", mesh.dimension),
    ];
    field.extend(
        mesh.parameters
            .iter()
            .map(|(k, v)| format!("\"blmesh_parameter:{k}\": {v:e}")),
    );
    field.extend(
        mesh.boundary_names
            .iter()
            .map(|(m, n)| format!("\"blmesh_boundary:{n}\": {m}")),
    );
    format!(
        "{{\"points\": {}, \"cells\": {}, \"cell_types\": {{{}}}, \"cell\": {{{}}}, \"point\": {{{}}}, \"field\": {{{}}}}}\n",
        mesh.point_count(),
        mesh.cell_count(),
        types.join(", "),
        arrays(&mesh.cell_data),
        arrays(&mesh.point_data),
        field.join(", ")
    )
}

/// Equal but for float values, which may differ by `rel` (VTK's legacy ascii writer keeps 11 digits).
fn assert_close(a: &Mesh, b: &Mesh, rel: f64, what: &str) {
    let close = |x: f64, y: f64| (x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0);
    assert_eq!(
        (a.dimension, &a.cell_types, &a.offsets, &a.connectivity),
        (b.dimension, &b.cell_types, &b.offsets, &b.connectivity),
        "{what}: topology"
    );
    assert_eq!(a.boundary_names, b.boundary_names, "{what}: boundary names");
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!(
            p.iter().zip(q).all(|(x, y)| close(*x, *y)),
            "{what}: point {p:?} vs {q:?}"
        );
    }
    assert_eq!(
        a.parameters.keys().collect::<Vec<_>>(),
        b.parameters.keys().collect::<Vec<_>>(),
        "{what}: parameter keys"
    );
    for (k, v) in &a.parameters {
        assert!(
            close(*v, b.parameters[k]),
            "{what}: parameter {k}: {v} vs {}",
            b.parameters[k]
        );
    }
    for (x, y) in [(&a.cell_data, &b.cell_data), (&a.point_data, &b.point_data)] {
        assert_eq!(
            x.keys().collect::<Vec<_>>(),
            y.keys().collect::<Vec<_>>(),
            "{what}: array names"
        );
        for (k, u) in x {
            match (u, &y[k]) {
                (Array::Int { .. }, Array::Int { .. }) => assert_eq!(u, &y[k], "{what}: array {k}"),
                (
                    Array::Float {
                        components: c,
                        values: v,
                    },
                    Array::Float {
                        components: d,
                        values: w,
                    },
                ) => {
                    assert_eq!(c, d, "{what}: components of {k}");
                    assert!(
                        v.iter().zip(w).all(|(p, q)| close(*p, *q)),
                        "{what}: values of {k}"
                    );
                }
                _ => panic!("{what}: array {k} changed kind"),
            }
        }
    }
}

#[test]
fn pyvista_reads_ours_and_we_read_pyvistas() {
    let python = common::venv_python();
    let dir = common::temp_dir("pyvista");
    let samples = [
        ("mesh2d", common::mesh_2d()),
        ("mesh3d", common::mesh_3d()),
        ("cells3d", common::mesh_3d_all_cells()),
        ("blocks", block_multiple_mesh()),
    ];
    for (tag, mesh) in &samples {
        for format in FORMATS {
            std::fs::write(
                dir.join(format!("{tag}.{}", format.name())),
                write(mesh, format).unwrap(),
            )
            .unwrap();
        }
        std::fs::write(dir.join(format!("{tag}.json")), expectation(mesh)).unwrap();
    }
    let script = common::repo_root().join("tests/python/test_formats.py");
    let out = std::process::Command::new(&python)
        .arg(&script)
        .arg(&dir)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{} failed:\n{}{}",
        script.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let variants = [
        "bin.vtu",
        "ascii.vtu",
        "nozlib.vtu",
        "appraw.vtu",
        "app64.vtu",
        "appplain.vtu",
        "bigendian.vtu",
        "bin.vtk",
        "ascii.vtk",
    ];
    for (tag, mesh) in &samples {
        for variant in variants {
            let path = dir.join("pv").join(format!("{tag}_{variant}"));
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let back = read(&bytes, Format::from_path(&path).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            if variant == "ascii.vtk" {
                // VTK's legacy ascii writer prints 11 significant digits: close, not exact.
                assert_close(&back, mesh, 1e-10, variant);
            } else {
                assert_eq!(
                    &back, mesh,
                    "{tag}_{variant} written by pyvista differs from the original"
                );
            }
        }
        for variant in ["typed.vtu", "typed.vtk", "typedascii.vtk"] {
            let path = dir.join("pv").join(format!("{tag}_{variant}"));
            let mut back = read(
                &std::fs::read(&path).unwrap(),
                Format::from_path(&path).unwrap(),
            )
            .unwrap();
            let n = mesh.cell_count() as i32;
            assert_eq!(
                back.cell_data.remove("as_int64"),
                Some(Array::Int {
                    components: 1,
                    values: (0..n).map(|i| i - 3).collect()
                })
            );
            assert_eq!(
                back.cell_data.remove("as_uint8"),
                Some(Array::Int {
                    components: 1,
                    values: (0..n).map(|i| i % 250).collect()
                })
            );
            match back.point_data.remove("as_float32") {
                Some(Array::Float {
                    components: 1,
                    values,
                }) => assert_eq!(values.len(), mesh.point_count()),
                other => panic!("as_float32 read as {other:?}"),
            }
            if variant.contains("ascii") {
                assert_close(&back, mesh, 1e-10, variant);
            } else {
                assert_eq!(&back, mesh, "{tag}_{variant}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pyvista_reports_inverted_hexahedra_and_pyramids() {
    // Negative control of the scaled-Jacobian check: cells 0 and 3 are positive, cell 1 is a
    // hexahedron whose bottom turns clockwise seen from its top, cell 2 a pyramid whose apex lies
    // below its base.
    let mut m = Mesh::new(3);
    m.points = (0..8)
        .map(|k| [(k % 4 == 1 || k % 4 == 2) as i32 as f64, (k % 4 >= 2) as i32 as f64, (k / 4) as f64])
        .collect();
    m.points.push([0.5, 0.5, 2.0]);
    m.points.push([0.5, 0.5, -1.0]);
    m.push_cell(CellType::Hexahedron, &[0, 1, 2, 3, 4, 5, 6, 7]);
    m.push_cell(CellType::Hexahedron, &[0, 3, 2, 1, 4, 7, 6, 5]);
    m.push_cell(CellType::Pyramid, &[0, 1, 2, 3, 9]);
    m.push_cell(CellType::Pyramid, &[4, 5, 6, 7, 8]);
    let dir = common::temp_dir("pyvista-inverted");
    for format in FORMATS {
        std::fs::write(dir.join(format!("inverted.{}", format.name())), write(&m, format).unwrap()).unwrap();
    }
    std::fs::write(dir.join("inverted.json"), expectation(&m)).unwrap();
    let out = std::process::Command::new(common::venv_python())
        .arg(common::repo_root().join("tests/python/test_formats.py"))
        .arg(&dir)
        .output()
        .expect("run python");
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "inverted cells passed: {report}");
    assert!(report.contains("inverted.vtu: VTK's scaled Jacobian") && report.contains("on cells [1, 2]"), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_py_accepts_our_samples_and_its_self_test_passes() {
    let python = common::venv_python();
    let root = common::repo_root();
    let dir = common::temp_dir("checkpy");
    for (tag, mesh) in [("mesh2d", common::mesh_2d()), ("mesh3d", common::mesh_3d())] {
        for format in FORMATS {
            let path = dir.join(format!("{tag}.{}", format.name()));
            std::fs::write(&path, write(&mesh, format).unwrap()).unwrap();
            let out = std::process::Command::new(&python)
                .arg(root.join("tests/check.py"))
                .arg(&path)
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success() && text.contains("none inverted"),
                "check.py on {}: {text}",
                path.display()
            );
            assert!(text.contains(&format!("{}D", mesh.dimension)), "{text}");
        }
    }
    let out = std::process::Command::new(&python)
        .arg(root.join("tests/python/test_check.py"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "test_check.py: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Sizes and times of a 1M-cell mesh in both encodings (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn measure_a_million_cells() {
    let n = 1000;
    let mut m = Mesh::new(2);
    for j in 0..=n {
        for i in 0..=n {
            m.points.push([
                i as f64 / n as f64 + 1e-3 * (j as f64).sin(),
                j as f64 / n as f64,
                0.0,
            ]);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let p = j * (n + 1) + i;
            m.push_cell(CellType::Quad, &[p, p + 1, p + n + 2, p + n + 1]);
        }
    }
    let cells = m.cell_count() as i32;
    m.cell_data.insert(
        "region".into(),
        Array::Int {
            components: 1,
            values: vec![1; cells as usize],
        },
    );
    m.cell_data.insert(
        "layer".into(),
        Array::Int {
            components: 1,
            values: (0..cells).map(|c| c / 1000).collect(),
        },
    );
    m.cell_data.insert(
        "source".into(),
        Array::Int {
            components: 1,
            values: (0..cells).map(|c| c % 1000).collect(),
        },
    );
    m.cell_data.insert(
        "target_height".into(),
        Array::Float {
            components: 1,
            values: (0..cells).map(|c| 1e-5 * 1.01f64.powi(c / 1000)).collect(),
        },
    );
    let np = m.point_count();
    m.point_data.insert(
        "normal".into(),
        Array::Float {
            components: 3,
            values: (0..np)
                .flat_map(|k| [0.0, (k % 7) as f64 / 7.0, 0.0])
                .collect(),
        },
    );
    for format in FORMATS {
        let t = std::time::Instant::now();
        let bytes = write(&m, format).unwrap();
        let tw = t.elapsed();
        let t = std::time::Instant::now();
        let back = read(&bytes, format).unwrap();
        let tr = t.elapsed();
        assert_eq!(back, m);
        let path = std::env::temp_dir().join(format!("blmesh-measure.{}", format.name()));
        std::fs::write(&path, &bytes).unwrap();
        eprintln!(
            ".{}: {} cells, {:.1} MB, write {:.2} s, read {:.2} s ({})",
            format.name(),
            m.cell_count(),
            bytes.len() as f64 / 1e6,
            tw.as_secs_f64(),
            tr.as_secs_f64(),
            path.display()
        );
    }
}

/// 8192 Int32 values = exactly one 32 KiB zlib block: the block-count edge case.
fn block_multiple_mesh() -> Mesh {
    let mut m = Mesh::new(2);
    m.points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    for _ in 0..8192 {
        m.push_cell(CellType::Line, &[0, 1]);
    }
    m.cell_data.insert(
        "region".into(),
        Array::Int {
            components: 1,
            values: (0..8192).collect(),
        },
    );
    m
}

#[test]
fn arrays_of_exactly_one_zlib_block_round_trip() {
    let m = block_multiple_mesh();
    assert_eq!(roundtrip(&m, Format::Vtu), m);
}

#[test]
fn reads_what_vtkio_writes_including_its_extra_empty_block() {
    use vtkio::model::*;
    let m = block_multiple_mesh();
    let vertices: Vec<u32> = (0..8192).flat_map(|_| [2, 0, 1]).collect();
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: "t".into(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
            cells: Cells {
                cell_verts: VertexNumbers::Legacy {
                    num_cells: 8192,
                    vertices,
                },
                types: vec![vtkio::model::CellType::Line; 8192],
            },
            data: Attributes {
                point: vec![],
                cell: vec![Attribute::DataArray(DataArray {
                    name: "region".into(),
                    elem: ElementType::Generic(1),
                    data: IOBuffer::I32((0..8192).collect()),
                })],
            },
        }),
    };
    for (compressor, level) in [
        (vtkio::xml::Compressor::ZLib, 6),
        (vtkio::xml::Compressor::None, 0),
    ] {
        let mut bytes = Vec::new();
        vtk.clone()
            .try_into_xml_format(compressor, level)
            .unwrap()
            .write(&mut bytes)
            .unwrap();
        assert_eq!(
            read(&bytes, Format::Vtu).unwrap(),
            m,
            "vtkio output with {compressor:?}"
        );
    }
}

/// A small deterministic generator (xorshift) for the mutation test.
fn xorshift(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

#[test]
fn corrupted_bytes_never_panic() {
    let mut state = 0x9E3779B97F4A7C15u64;
    let mut accepted = 0;
    let mut refused = 0;
    for mesh in [
        common::mesh_2d(),
        common::mesh_3d(),
        common::mesh_3d_all_cells(),
    ] {
        for format in FORMATS {
            let original = write(&mesh, format).unwrap();
            for round in 0..400 {
                let mut bytes = original.clone();
                // 1 to 4 changed bytes; every 8th round also a duplicated or deleted run.
                for _ in 0..1 + round % 4 {
                    let at = xorshift(&mut state) as usize % bytes.len();
                    bytes[at] = xorshift(&mut state) as u8;
                }
                if round % 8 == 0 {
                    let at = xorshift(&mut state) as usize % bytes.len();
                    let len = (xorshift(&mut state) as usize % 64).min(bytes.len() - at);
                    if round % 16 == 0 {
                        bytes.drain(at..at + len);
                    } else {
                        let run: Vec<u8> = bytes[at..at + len].to_vec();
                        bytes.splice(at..at, run);
                    }
                }
                match read(&bytes, format) {
                    Ok(m) => {
                        m.validate().expect("a mesh that reads is valid");
                        accepted += 1;
                    }
                    Err(e) => {
                        assert!(!e.0.contains('\n'), "multi-line error: {e}");
                        refused += 1;
                    }
                }
            }
        }
    }
    // Most corruptions hit binary payloads (zlib checks them in .vtu) or structure.
    assert!(refused > accepted, "{refused} refused, {accepted} accepted");
}

#[test]
fn legacy_polydata_lines_and_polygons_read_as_cells() {
    let text = "# vtk DataFile Version 3.0\nwalls\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\n\
                LINES 1 3\n2 0 1\nPOLYGONS 2 9\n3 0 1 2\n4 0 1 2 3\nCELL_DATA 3\nSCALARS marker int 1\nLOOKUP_TABLE default\n1 0 0\n";
    let m = read(text.as_bytes(), Format::Vtk).unwrap();
    assert_eq!(
        m.cell_types,
        [CellType::Line, CellType::Triangle, CellType::Quad]
    );
    assert_eq!(m.cell(2), [0, 1, 2, 3]);
    assert_eq!(m.cell_int("marker"), Some(&[1, 0, 0][..]));
    let pentagon = text.replace(
        "POLYGONS 2 9\n3 0 1 2\n4 0 1 2 3",
        "POLYGONS 2 10\n3 0 1 2\n5 0 1 2 3 0",
    );
    assert!(read(pentagon.as_bytes(), Format::Vtk)
        .unwrap_err()
        .0
        .contains("5 vertices"));
}

#[test]
fn large_arrays_compressed_in_parallel_round_trip_deterministically() {
    // 120k points: the coordinates span ~88 zlib blocks, enough for the threaded compressor.
    let mut m = Mesh::new(3);
    let mut state = 7u64;
    m.points = (0..120_000)
        .map(|_| [0, 1, 2].map(|_| (xorshift(&mut state) % 1_000_000) as f64 / 7.0))
        .collect();
    for i in 0..40_000 {
        m.push_cell(CellType::Triangle, &[3 * i, 3 * i + 1, 3 * i + 2]);
    }
    m.cell_data.insert(
        "id".into(),
        Array::Int {
            components: 1,
            values: (0..40_000).collect(),
        },
    );
    let a = write(&m, Format::Vtu).unwrap();
    assert_eq!(a, write(&m, Format::Vtu).unwrap());
    assert_eq!(read(&a, Format::Vtu).unwrap(), m);
}

/// The same for ~1M tetrahedra (56³ cubes × 6 tets), with region, layer and a normal per point.
#[test]
#[ignore]
fn measure_a_million_tets() {
    let n = 56;
    let mut m = Mesh::new(3);
    let p = |i: usize, j: usize, k: usize| (k * (n + 1) + j) * (n + 1) + i;
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                m.points
                    .push([i as f64, j as f64 + 0.01 * (i as f64).sin(), k as f64]);
            }
        }
    }
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = [
                    p(i, j, k),
                    p(i + 1, j, k),
                    p(i + 1, j + 1, k),
                    p(i, j + 1, k),
                ];
                let d = [
                    p(i, j, k + 1),
                    p(i + 1, j, k + 1),
                    p(i + 1, j + 1, k + 1),
                    p(i, j + 1, k + 1),
                ];
                // Kuhn split of the cube along the diagonal c[0]–d[2].
                for t in [
                    [c[0], c[1], c[2], d[2]],
                    [c[0], c[2], c[3], d[2]],
                    [c[0], c[3], d[3], d[2]],
                    [c[0], d[3], d[0], d[2]],
                    [c[0], d[0], d[1], d[2]],
                    [c[0], d[1], c[1], d[2]],
                ] {
                    m.push_cell(CellType::Tetra, &t);
                }
            }
        }
    }
    let cells = m.cell_count();
    m.cell_data.insert(
        "region".into(),
        Array::Int {
            components: 1,
            values: vec![4; cells],
        },
    );
    m.cell_data.insert(
        "layer".into(),
        Array::Int {
            components: 1,
            values: vec![-1; cells],
        },
    );
    let np = m.point_count();
    m.point_data.insert(
        "normal".into(),
        Array::Float {
            components: 3,
            values: vec![0.0; 3 * np],
        },
    );
    for format in FORMATS {
        let t = std::time::Instant::now();
        let bytes = write(&m, format).unwrap();
        let tw = t.elapsed();
        let t = std::time::Instant::now();
        let back = read(&bytes, format).unwrap();
        let tr = t.elapsed();
        assert_eq!(back, m);
        eprintln!(
            ".{}: {cells} tets, {:.1} MB, write {:.2} s, read {:.2} s",
            format.name(),
            bytes.len() as f64 / 1e6,
            tw.as_secs_f64(),
            tr.as_secs_f64()
        );
    }
}
