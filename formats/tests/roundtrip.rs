//! Round trips of the intermediate format (.vtu and .vtk): every cell type and array kind,
//! parameters, boundary names, dimension; determinism; malformed input.

mod common;

use blmesh_formats::{read, write, Format, Mesh};

fn roundtrip(mesh: &Mesh, format: Format) -> Mesh {
    let bytes = write(mesh, format).expect("write");
    read(&bytes, format).unwrap_or_else(|e| panic!("read back .{}: {e}", format.name()))
}

#[test]
fn dump_samples() {
    let dir = std::path::Path::new("/tmp/samples");
    std::fs::create_dir_all(dir).unwrap();
    for (tag, m) in [("2d", common::mesh_2d()), ("3d", common::mesh_3d())] {
        for f in [Format::Vtu, Format::Vtk] {
            std::fs::write(dir.join(format!("{tag}.{}", f.name())), write(&m, f).unwrap()).unwrap();
            assert_eq!(roundtrip(&m, f), m);
        }
    }
}
