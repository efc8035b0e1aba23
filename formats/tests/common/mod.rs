//! Sample meshes shared by the format tests: every cell type, Int and Float arrays with 1, 2 and 3
//! components, parameters and boundary names.
#![allow(dead_code)]

use blmesh_formats::{names, parameter, Array, CellType, Mesh, Region};

/// A 2D mesh: a 3×2 block of CCW quads over [0,3]×[0,2], one CCW triangle on top, boundary lines
/// (wall along y = 0 with the fluid on the left, far field elsewhere), with all standard arrays.
pub fn mesh_2d() -> Mesh {
    let mut m = Mesh::new(2);
    for j in 0..3 {
        for i in 0..4 {
            // Irrational-looking coordinates test full precision.
            m.points.push([
                i as f64 + 0.1 * (j as f64).sin(),
                j as f64 * 0.7 + 1.0 / 3.0 * (i as f64),
                0.0,
            ]);
        }
    }
    let apex = m.points.len();
    m.points.push([1.5, 2.9, 0.0]);
    let p = |i: usize, j: usize| j * 4 + i;
    let mut region = Vec::new();
    let mut layer = Vec::new();
    let mut source = Vec::new();
    let mut marker = Vec::new();
    for j in 0..2 {
        for i in 0..3 {
            m.push_cell(
                CellType::Quad,
                &[p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)],
            );
            region.push(if j == 0 {
                Region::WallLayer.code()
            } else {
                Region::Retention.code()
            });
            layer.push(j as i32);
            source.push(i as i32);
            marker.push(0);
        }
    }
    m.push_cell(CellType::Triangle, &[p(1, 2), p(2, 2), apex]);
    region.push(Region::Fill.code());
    layer.push(-1);
    source.push(-1);
    marker.push(0);
    for i in 0..3 {
        m.push_cell(CellType::Line, &[p(i, 0), p(i + 1, 0)]);
        region.push(Region::Wall.code());
        layer.push(-1);
        source.push(i as i32);
        marker.push(1);
    }
    // Right side: a named boundary "outlet" (marker 7); the rest far field.
    m.push_cell(CellType::Line, &[p(3, 0), p(3, 1)]);
    m.push_cell(CellType::Line, &[p(3, 1), p(3, 2)]);
    for _ in 0..2 {
        region.push(Region::Boundary.code());
        layer.push(-1);
        source.push(-1);
        marker.push(7);
    }
    m.push_cell(CellType::Line, &[p(2, 2), p(1, 2)]);
    region.push(Region::FarField.code());
    layer.push(-1);
    source.push(-1);
    marker.push(2);
    let n = m.cell_count();
    m.cell_data.insert(
        names::REGION.into(),
        Array::Int {
            components: 1,
            values: region,
        },
    );
    m.cell_data.insert(
        names::LAYER.into(),
        Array::Int {
            components: 1,
            values: layer,
        },
    );
    m.cell_data.insert(
        names::SOURCE.into(),
        Array::Int {
            components: 1,
            values: source,
        },
    );
    m.cell_data.insert(
        names::MARKER.into(),
        Array::Int {
            components: 1,
            values: marker,
        },
    );
    m.cell_data.insert(
        names::TARGET_WIDTH.into(),
        Array::Float {
            components: 2,
            values: (0..2 * n).map(|k| 0.1 + (k as f64).sqrt() / 7.0).collect(),
        },
    );
    m.cell_data.insert(
        names::TARGET_HEIGHT.into(),
        Array::Float {
            components: 1,
            values: (0..n).map(|k| 1e-5 * 1.2f64.powi(k as i32)).collect(),
        },
    );
    m.cell_data.insert(
        "pair".into(),
        Array::Int {
            components: 2,
            values: (0..2 * n as i32).map(|k| k * 3 - 7).collect(),
        },
    );
    m.cell_data.insert(
        "triple".into(),
        Array::Int {
            components: 3,
            values: (0..3 * n as i32).map(|k| -k).collect(),
        },
    );
    let np = m.point_count();
    m.point_data.insert(
        names::NORMAL.into(),
        Array::Float {
            components: 3,
            values: (0..np)
                .flat_map(|k| [0.0, if k < 4 { 1.0 } else { 0.0 }, 0.0])
                .collect(),
        },
    );
    m.point_data.insert(
        names::WALL_VERTEX.into(),
        Array::Int {
            components: 1,
            values: (0..np).map(|k| (k < 4) as i32).collect(),
        },
    );
    m.point_data.insert(
        "uv".into(),
        Array::Float {
            components: 2,
            values: (0..2 * np).map(|k| k as f64 / 3.0).collect(),
        },
    );
    m.parameters.insert(parameter::FIRST_HEIGHT.into(), 1e-5);
    m.parameters.insert(parameter::GROWTH.into(), 1.2);
    m.parameters.insert(parameter::LAYERS.into(), 2.0);
    m.parameters.insert(parameter::RETENTION.into(), 1.0 / 3.0);
    m.parameters
        .insert(parameter::ENERGY.into(), 4.000000000000001);
    m.boundary_names.insert(1, "wall".into());
    m.boundary_names.insert(2, "farfield".into());
    m.boundary_names.insert(7, "outlet".into());
    m.validate().expect("sample 2D mesh is valid");
    m
}

/// A 3D mesh: a positive tetra, a positive wedge (bottom CCW seen from below the top), boundary
/// triangles, arrays of all kinds.
pub fn mesh_3d() -> Mesh {
    let mut m = Mesh::new(3);
    // Wedge: bottom triangle at z = 0, top at z = 0.5; tetra on top of the wedge.
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.5],
        [1.0, 0.0, 0.5],
        [0.0, 1.0, 0.5],
        [0.3, 0.3, 1.25],
    ];
    m.points.extend_from_slice(&pts);
    m.push_cell(CellType::Wedge, &[0, 1, 2, 3, 4, 5]);
    m.push_cell(CellType::Tetra, &[3, 4, 5, 6]);
    // Wall triangle at z = 0 whose right-hand normal (+z) points into the fluid.
    m.push_cell(CellType::Triangle, &[0, 1, 2]);
    // Two far-field triangles (on the tetra's slanted faces).
    m.push_cell(CellType::Triangle, &[3, 6, 4]);
    m.push_cell(CellType::Triangle, &[4, 6, 5]);
    // A named boundary triangle.
    m.push_cell(CellType::Triangle, &[3, 5, 6]);
    let regions = [1, 4, 5, 7, 7, 8];
    let markers = [0, 0, 1, 2, 2, 9];
    m.cell_data.insert(
        names::REGION.into(),
        Array::Int {
            components: 1,
            values: regions.to_vec(),
        },
    );
    m.cell_data.insert(
        names::MARKER.into(),
        Array::Int {
            components: 1,
            values: markers.to_vec(),
        },
    );
    m.cell_data.insert(
        names::LAYER.into(),
        Array::Int {
            components: 1,
            values: vec![0, -1, -1, -1, -1, -1],
        },
    );
    m.cell_data.insert(
        names::SOURCE.into(),
        Array::Int {
            components: 1,
            values: vec![0, -1, 0, -1, -1, -1],
        },
    );
    m.cell_data.insert(
        "velocity".into(),
        Array::Float {
            components: 3,
            values: (0..18).map(|k| k as f64 * 0.1).collect(),
        },
    );
    m.point_data.insert(
        names::NORMAL.into(),
        Array::Float {
            components: 3,
            values: [[0.0, 0.0, 1.0]; 7].concat(),
        },
    );
    m.point_data.insert(
        names::COLUMN.into(),
        Array::Int {
            components: 1,
            values: vec![0, 1, 2, 0, 1, 2, -1],
        },
    );
    m.point_data.insert(
        names::LEVEL.into(),
        Array::Int {
            components: 1,
            values: vec![0, 0, 0, 1, 1, 1, -1],
        },
    );
    m.parameters.insert(parameter::DIMENSION.into(), 3.0);
    m.parameters.insert(parameter::ITERATION.into(), 17.0);
    m.boundary_names.insert(1, "wall".into());
    m.boundary_names.insert(2, "farfield".into());
    m.boundary_names.insert(9, "symmetry_plane".into());
    m.validate().expect("sample 3D mesh is valid");
    m
}

/// A fresh, empty temp directory for one test (the test removes it when it passes).
pub fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("blmesh-formats-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The repository root (formats/ is one level below).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// The Python with pyvista and gmsh: $BLMESH_PYTHON (set by scripts/test) or the repo's .venv; a
/// panic tells how to create it.
pub fn venv_python() -> std::path::PathBuf {
    let python = std::env::var_os("BLMESH_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo_root().join(".venv/bin/python"));
    if !python.exists() {
        panic!(
            "{} is missing: run scripts/setup-python.sh",
            python.display()
        );
    }
    python
}

/// A 3D mesh of every volume cell type, all positive: two hexahedra with warped tops side by side,
/// a pyramid on each top, a tet on one of a pyramid's faces, a wedge beside the hexahedra; wall
/// quads and a triangle below, far-field triangles, a named boundary quad.
pub fn mesh_3d_all_cells() -> Mesh {
    let mut m = Mesh::new(3);
    // Hexahedron corners p(i, j, k), i in 0..3, j and k in 0..2, the top (k = 1) warped.
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..3 {
                let (i, j, k) = (i as f64, j as f64, k as f64);
                m.points.push([i + 0.1 * j * k, j * (1.0 + 0.1 * i), 0.5 * k + 0.05 * i * j]);
            }
        }
    }
    let p = |i: usize, j: usize, k: usize| 6 * k + 3 * j + i;
    let extra = |m: &mut Mesh, x: [f64; 3]| {
        m.points.push(x);
        m.points.len() - 1
    };
    let apex0 = extra(&mut m, [0.5, 0.55, 1.2]);
    let apex1 = extra(&mut m, [1.6, 0.5, 1.1]);
    let outside = extra(&mut m, [0.5, -0.4, 0.8]);
    let wedge_bottom = extra(&mut m, [-1.0, 0.5, 0.0]);
    let wedge_top = extra(&mut m, [-1.0, 0.5, 0.5]);
    let hex = |i: usize| {
        [p(i, 0, 0), p(i + 1, 0, 0), p(i + 1, 1, 0), p(i, 1, 0), p(i, 0, 1), p(i + 1, 0, 1), p(i + 1, 1, 1), p(i, 1, 1)]
    };
    let mut region = Vec::new();
    let mut marker = Vec::new();
    let mut push = |m: &mut Mesh, kind: CellType, cell: &[usize], r: Region, k: i32| {
        m.push_cell(kind, cell);
        region.push(r.code());
        marker.push(k);
    };
    push(&mut m, CellType::Hexahedron, &hex(0), Region::WallLayer, 0);
    push(&mut m, CellType::Hexahedron, &hex(1), Region::WallLayer, 0);
    for (i, apex) in [(0, apex0), (1, apex1)] {
        let top = hex(i);
        push(&mut m, CellType::Pyramid, &[top[4], top[5], top[6], top[7], apex], Region::Fill, 0);
    }
    // Beyond the first pyramid's face (p001, p101, apex0), whose right-hand normal points out.
    push(&mut m, CellType::Tetra, &[p(0, 0, 1), p(1, 0, 1), apex0, outside], Region::Fill, 0);
    let wedge = [p(0, 0, 0), p(0, 1, 0), wedge_bottom, p(0, 0, 1), p(0, 1, 1), wedge_top];
    push(&mut m, CellType::Wedge, &wedge, Region::WallLayer, 0);
    for i in 0..2 {
        push(&mut m, CellType::Quad, &[p(i, 0, 0), p(i + 1, 0, 0), p(i + 1, 1, 0), p(i, 1, 0)], Region::Wall, 1);
    }
    push(&mut m, CellType::Triangle, &[p(0, 0, 0), p(0, 1, 0), wedge_bottom], Region::Wall, 1);
    push(&mut m, CellType::Triangle, &[p(0, 0, 1), outside, p(1, 0, 1)], Region::FarField, 2);
    push(&mut m, CellType::Triangle, &[p(1, 0, 1), outside, apex0], Region::FarField, 2);
    push(&mut m, CellType::Quad, &[p(2, 0, 0), p(2, 1, 0), p(2, 1, 1), p(2, 0, 1)], Region::Boundary, 5);
    let n = m.cell_count();
    m.cell_data.insert(names::REGION.into(), Array::Int { components: 1, values: region });
    m.cell_data.insert(names::MARKER.into(), Array::Int { components: 1, values: marker });
    m.cell_data.insert(
        "target_scale".into(),
        Array::Float { components: 2, values: (0..2 * n).map(|k| 1.0 + k as f64 / 7.0).collect() },
    );
    m.parameters.insert(parameter::DIMENSION.into(), 3.0);
    m.boundary_names.insert(1, "wall".into());
    m.boundary_names.insert(2, "farfield".into());
    m.boundary_names.insert(5, "side".into());
    m.validate().expect("sample mesh of every 3D cell type is valid");
    m
}
