//! Gmsh MSH 2.2 output: the same mesh as MSH 4.1 (whose tests, formats/tests/msh.rs, check it
//! against the mesh) in the legacy encoding. Gmsh itself reads both and must see the same
//! physical groups with the same elements, node for node.

mod common;

use blmesh_formats::{write, Format, Mesh};

/// Gmsh's view of each file: per physical group (dimension, tag, name) its elements as (Gmsh
/// type, node coordinates in element order), sorted; exits 1 unless consecutive pairs of files
/// agree.
const GMSH_VIEW: &str = r#"
import gmsh, sys
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
views = []
for path in sys.argv[1:]:
    gmsh.clear()
    gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    xyz = {int(t): tuple(coords[3 * k:3 * k + 3]) for k, t in enumerate(tags)}
    groups = {}
    for dim, tag in gmsh.model.getPhysicalGroups():
        cells = []
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            types, _, nodes = gmsh.model.mesh.getElements(dim, entity)
            for kind, ns in zip(types, nodes):
                n = gmsh.model.mesh.getElementProperties(kind)[3]
                cells += [[int(kind)] + [xyz[int(v)] for v in ns[k:k + n]] for k in range(0, len(ns), n)]
        groups[(dim, tag, gmsh.model.getPhysicalName(dim, tag))] = sorted(cells)
    views.append(groups)
bad = [sys.argv[1 + k] for k in range(0, len(views), 2) if views[k] != views[k + 1] or not views[k]]
print("differ:", bad) if bad else print("same")
sys.exit(1 if bad else 0)
"#;

fn samples() -> [(&'static str, Mesh); 2] {
    [("mesh2d", common::mesh_2d()), ("mesh3d", common::mesh_3d())]
}

#[test]
fn gmsh_sees_the_same_groups_and_elements_as_in_version_4() {
    let dir = common::temp_dir("msh2");
    let mut files = Vec::new();
    for (tag, mesh) in samples() {
        for (version, format) in [("4", Format::Msh), ("2", Format::Msh2)] {
            let path = dir.join(format!("{tag}-v{version}.msh"));
            std::fs::write(&path, write(&mesh, format).unwrap()).unwrap();
            files.push(path);
        }
    }
    let out = std::process::Command::new(common::venv_python())
        .args(["-c", GMSH_VIEW])
        .args(&files)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "Gmsh reads MSH 2.2 differently:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn structure_of_the_version_2_file() {
    for (tag, mesh) in samples() {
        let text = String::from_utf8(write(&mesh, Format::Msh2).unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(&lines[..3], ["$MeshFormat", "2.2 0 8", "$EndMeshFormat"], "{tag}");
        let section = |name: &str| {
            let start = lines.iter().position(|l| *l == format!("${name}")).unwrap();
            let end = lines.iter().position(|l| *l == format!("$End{name}")).unwrap();
            let count: usize = lines[start + 1].parse().unwrap();
            assert_eq!(end - start - 2, count, "{tag}: ${name} count");
            lines[start + 2..end].to_vec()
        };
        let nodes = section("Nodes");
        for (k, node) in nodes.iter().enumerate() {
            assert!(node.starts_with(&format!("{} ", k + 1)), "{tag}: node {node}");
        }
        let names = section("PhysicalNames");
        for (k, element) in section("Elements").iter().enumerate() {
            let fields: Vec<usize> = element.split(' ').map(|f| f.parse().unwrap()).collect();
            assert_eq!(fields[0], k + 1, "{tag}: element numbering");
            assert_eq!(fields[2], 2, "{tag}: two tags (physical, elementary)");
            let physical = fields[3].to_string();
            assert!(names.iter().any(|n| n.split(' ').nth(1) == Some(&physical)), "{tag}: physical tag {physical} unnamed");
            assert!(fields[5..].iter().all(|&v| (1..=nodes.len()).contains(&v)), "{tag}: {element}");
        }
    }
}
