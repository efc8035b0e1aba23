"""pyvista's view of blmesh's .vtu/.vtk files, and files pyvista writes for blmesh to read back.

Usage: python tests/python/test_formats.py DIR

DIR holds samples written by blmesh (`<tag>.vtu`, `<tag>.vtk`) and `<tag>.json` describing what
they contain (written by formats/tests/roundtrip.rs, which runs this script). The script checks
that pyvista sees the same counts, cell types, arrays (with components and integer/float kind) and
FieldData, and that VTK's own cell quality (scaled Jacobian) is positive on every volume cell
(tetra, hexahedron, wedge, pyramid: blmesh's vertex orders are VTK's). Then it writes
DIR/pv/<tag>_<variant>.<ext> with pyvista/VTK in every encoding VTK offers for blmesh to read
back: XML inline binary (zlib), XML ascii, XML appended raw (ParaView's default), XML appended
base64, XML appended raw uncompressed with UInt64 headers, XML big-endian, legacy binary, legacy
ascii, and a variant with extra Int64 / UInt8 / Float32 arrays and string arrays (which blmesh
skips). Prints one line per problem; exits 1 on any.
"""

import json
import os
import sys

import numpy as np
import pyvista as pv
import vtk

problems = []

# VTK's tetra, hexahedron, wedge and pyramid.
VOLUME_TYPES = [10, 12, 13, 14]


def check(condition, message):
    if not condition:
        problems.append(message)


def check_sample(path, expect):
    mesh = pv.read(path)
    name = os.path.basename(path)
    check(mesh.n_points == expect["points"], f"{name}: {mesh.n_points} points, expected {expect['points']}")
    check(mesh.n_cells == expect["cells"], f"{name}: {mesh.n_cells} cells, expected {expect['cells']}")
    types, counts = np.unique(np.asarray(mesh.celltypes), return_counts=True)
    seen = {str(int(t)): int(c) for t, c in zip(types, counts)}
    check(seen == expect["cell_types"], f"{name}: cell types {seen}, expected {expect['cell_types']}")
    for where, data in (("cell", mesh.cell_data), ("point", mesh.point_data)):
        for array, (components, kind) in expect[where].items():
            if array not in data:
                problems.append(f"{name}: {where} array '{array}' missing")
                continue
            values = np.asarray(data[array])
            got = 1 if values.ndim == 1 else values.shape[1]
            check(got == components, f"{name}: {where} array '{array}' has {got} components, expected {components}")
            want = np.int32 if kind == "int" else np.float64
            check(values.dtype == want, f"{name}: {where} array '{array}' is {values.dtype}, expected {want.__name__}")
    for key, value in expect["field"].items():
        if key not in mesh.field_data:
            problems.append(f"{name}: field data '{key}' missing")
            continue
        got = np.asarray(mesh.field_data[key]).ravel()
        check(got.size == 1 and got[0] == value, f"{name}: field data '{key}' = {got.tolist()}, expected {value}")
    points = np.asarray(mesh.points)
    check(points.dtype == np.float64, f"{name}: points are {points.dtype}, expected float64")
    volume = np.isin(np.asarray(mesh.celltypes), VOLUME_TYPES)
    if volume.any():
        jacobian = np.asarray(mesh.cell_quality("scaled_jacobian").cell_data["scaled_jacobian"])[volume]
        check(jacobian.min() > 0, f"{name}: VTK's scaled Jacobian {jacobian.min()} <= 0 on cells {np.flatnonzero(volume)[jacobian <= 0].tolist()}")
    return mesh


def xml_writer(mesh, path, mode, encode_raw=True, compress=True, header64=False, big_endian=False):
    writer = vtk.vtkXMLUnstructuredGridWriter()
    writer.SetFileName(path)
    writer.SetInputData(mesh)
    if mode == "appended":
        writer.SetDataModeToAppended()
        writer.SetEncodeAppendedData(not encode_raw)
    else:
        writer.SetDataModeToBinary()
    if not compress:
        writer.SetCompressorTypeToNone()
    if header64:
        writer.SetHeaderTypeToUInt64()
    if big_endian:
        writer.SetByteOrderToBigEndian()
    if writer.Write() != 1:
        problems.append(f"VTK could not write {path}")


def resave(mesh, tag, out):
    mesh.save(os.path.join(out, f"{tag}_bin.vtu"))
    mesh.save(os.path.join(out, f"{tag}_ascii.vtu"), binary=False)
    mesh.save(os.path.join(out, f"{tag}_nozlib.vtu"), compression=None)
    xml_writer(mesh, os.path.join(out, f"{tag}_appraw.vtu"), "appended", encode_raw=True)
    xml_writer(mesh, os.path.join(out, f"{tag}_app64.vtu"), "appended", encode_raw=False)
    xml_writer(mesh, os.path.join(out, f"{tag}_appplain.vtu"), "appended", compress=False, header64=True)
    xml_writer(mesh, os.path.join(out, f"{tag}_bigendian.vtu"), "binary", header64=True, big_endian=True)
    mesh.save(os.path.join(out, f"{tag}_bin.vtk"))
    mesh.save(os.path.join(out, f"{tag}_ascii.vtk"), binary=False)
    # Other numeric types blmesh must accept: Int64, UInt8 and Float32 arrays.
    typed = mesh.copy()
    typed.cell_data["as_int64"] = np.arange(mesh.n_cells, dtype=np.int64) - 3
    typed.cell_data["as_uint8"] = (np.arange(mesh.n_cells) % 250).astype(np.uint8)
    typed.point_data["as_float32"] = np.linspace(0, 1, mesh.n_points).astype(np.float32)
    # String arrays, which blmesh skips: a FieldData note and a label per cell.
    typed.field_data["note"] = ["hello world", "x"]
    typed.cell_data["label"] = np.array([f"cell {i}" for i in range(mesh.n_cells)])
    typed.save(os.path.join(out, f"{tag}_typed.vtu"))
    typed.save(os.path.join(out, f"{tag}_typed.vtk"))
    typed.save(os.path.join(out, f"{tag}_typedascii.vtk"), binary=False)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    directory = sys.argv[1]
    out = os.path.join(directory, "pv")
    os.makedirs(out, exist_ok=True)
    tags = sorted(f[:-5] for f in os.listdir(directory) if f.endswith(".json"))
    if not tags:
        print(f"no <tag>.json in {directory}")
        return 1
    for tag in tags:
        with open(os.path.join(directory, f"{tag}.json")) as f:
            expect = json.load(f)
        check_sample(os.path.join(directory, f"{tag}.vtk"), expect)
        mesh = check_sample(os.path.join(directory, f"{tag}.vtu"), expect)
        resave(mesh, tag, out)
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"pyvista {pv.__version__} (VTK {vtk.vtkVersion.GetVTKVersion()}): {len(tags)} samples read and re-saved")
    return 0


if __name__ == "__main__":
    sys.exit(main())
