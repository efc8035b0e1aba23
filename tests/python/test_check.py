"""Self-test of tests/check.py on hand-made meshes: valid cells pass; an inverted quad, a
non-convex quad of positive area, a clockwise triangle, a negative tetra, a twisted wedge with one
negative split tet (while one whole split stays positive), a zero-length line that is not a
virtual segment, an unknown cell type and missing stage arrays fail with the right message.

Usage: python tests/python/test_check.py   (exit 0 when every case behaves)
"""

import os
import subprocess
import sys
import tempfile

import numpy as np
import pyvista as pv

HERE = os.path.dirname(os.path.abspath(__file__))
CHECK = os.path.join(HERE, "..", "check.py")
sys.path.insert(0, os.path.join(HERE, ".."))
import check  # noqa: E402  (the module under test, for its wedge split table)

failures = []


def grid(cells_by_type, points, **cell_arrays):
    m = pv.UnstructuredGrid({t: np.array(c) for t, c in cells_by_type.items()}, np.array(points, float))
    for k, v in cell_arrays.items():
        m.cell_data[k] = np.array(v, dtype=np.int32)
    return m


def run(mesh, *args, expect_ok, needle=""):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "case.vtu")
        mesh.save(path)
        r = subprocess.run([sys.executable, CHECK, path, *args], capture_output=True, text=True)
    ok = r.returncode == 0
    if ok != expect_ok or needle not in r.stdout:
        failures.append(f"{args} expected {'ok' if expect_ok else 'failure'} mentioning '{needle}', got rc={r.returncode}: {r.stdout.strip()} {r.stderr.strip()}")


T, Q, TET, W, HEX = pv.CellType.TRIANGLE, pv.CellType.QUAD, pv.CellType.TETRA, pv.CellType.WEDGE, pv.CellType.HEXAHEDRON
square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
run(grid({Q: [[0, 1, 2, 3]], T: [[0, 1, 2]]}, square), "--dimension", "2", expect_ok=True, needle="none inverted")
run(grid({Q: [[0, 3, 2, 1]]}, square), "--dimension", "2", expect_ok=False, needle="quad with a corner triangle")
dart = [[0, 0, 0], [2, 0, 0], [1, 2, 0], [1, 0.5, 0]]  # non-convex, shoelace area +1.5
assert 0.5 * sum(dart[i][0] * dart[(i + 1) % 4][1] - dart[(i + 1) % 4][0] * dart[i][1] for i in range(4)) > 0
run(grid({Q: [[0, 1, 2, 3]]}, dart), "--dimension", "2", expect_ok=False, needle="quad with a corner triangle")
run(grid({T: [[0, 2, 1]]}, square), "--dimension", "2", expect_ok=False, needle="triangle with signed area")

tet = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
run(grid({TET: [[0, 1, 2, 3]]}, tet), expect_ok=True)
run(grid({TET: [[0, 2, 1, 3]]}, tet), expect_ok=False, needle="tetra with signed volume")

wedge = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]]
run(grid({W: [[0, 1, 2, 3, 4, 5]]}, wedge), expect_ok=True)
# Twist the top triangle by 100 degrees about its centroid: some split tets turn negative while
# the split of one vertex order stays positive (a check with a single split would pass it).
c = np.array([1 / 3, 1 / 3, 1.0])
a = np.radians(100)
rot = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
twisted = np.array(wedge, float)
twisted[3:] = (twisted[3:] - c) @ rot.T + c
vols = check.tet_volumes(twisted, check.WEDGE_TETS).reshape(6, 3)
assert (vols > 0).all(axis=1).any() and (vols <= 0).any(), vols
run(grid({W: [[0, 1, 2, 3, 4, 5]]}, twisted), expect_ok=False, needle="wedge with a split tet")

# A virtual (fan) segment: a zero-length wall line between a wall vertex and its coincident copy.
L = pv.CellType.LINE
fan = grid({L: [[0, 1], [1, 2], [2, 3]], Q: [[0, 1, 4, 5]]}, [[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0], [0, 1, 0]])
fan.point_data["wall_vertex"] = np.array([1, 1, 2, 1, 0, 0], dtype=np.int32)
run(fan, "--dimension", "2", expect_ok=True, needle="none inverted")
fan.point_data["wall_vertex"] = np.array([1, 1, 1, 1, 0, 0], dtype=np.int32)
run(fan, "--dimension", "2", expect_ok=False, needle="line of zero length")

# 3D boundary quads (a face of a layer): planar square ok, a bow-tie is folded.
face = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1]]
run(grid({Q: [[0, 1, 2, 3]], TET: [[0, 1, 3, 4]]}, face), "--dimension", "3", expect_ok=True)
run(grid({Q: [[0, 2, 1, 3]], TET: [[0, 1, 3, 4]]}, face), "--dimension", "3", expect_ok=False, needle="3D quad")

cube = [[i & 1, i >> 1 & 1, i >> 2] for i in (0, 1, 3, 2, 4, 5, 7, 6)]
run(grid({HEX: [list(range(8))]}, cube), "--dimension", "3", expect_ok=True, needle="1 hexahedron")
run(grid({HEX: [[4, 5, 6, 7, 0, 1, 2, 3]]}, cube), "--dimension", "3", expect_ok=False, needle="hexahedron with a Jacobian")
PYR = pv.CellType.PYRAMID
apex = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]]
run(grid({PYR: [[0, 1, 2, 3, 4]]}, apex), "--dimension", "3", expect_ok=True, needle="1 pyramid")
run(grid({PYR: [[0, 3, 2, 1, 4]]}, apex), "--dimension", "3", expect_ok=False, needle="pyramid with a split tet")
# A corner fan's virtual wall triangle: three coincident copies of one vertex, zero area.
T = pv.CellType.TRIANGLE
copies = grid({T: [[0, 1, 2]], TET: [[3, 4, 5, 6]]}, [[0, 0, 0]] * 3 + [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
copies.point_data["wall_vertex"] = np.array([1, 2, 2, 0, 0, 0, 0], dtype=np.int32)
run(copies, "--dimension", "3", expect_ok=True, needle="none inverted")
copies.point_data["wall_vertex"] = np.array([1, 1, 1, 0, 0, 0, 0], dtype=np.int32)
run(copies, "--dimension", "3", expect_ok=False, needle="triangle of zero area")

m = grid({Q: [[0, 1, 2, 3]]}, square, region=[1])
run(m, "--stage", "normals", "--dimension", "2", expect_ok=False, needle="point array 'normal' is missing")
m.point_data["normal"] = np.zeros((4, 3))
m.point_data["wall_vertex"] = np.zeros(4, dtype=np.int32)
m.cell_data["marker"] = np.zeros(1, dtype=np.int32)
run(m, "--stage", "normals", "--dimension", "2", expect_ok=True, needle="stage normals arrays present")
run(m, "--stage", "airmesh", "--dimension", "2", expect_ok=False, needle="no air cells")
run(m, "--stage", "fill", "--dimension", "2", expect_ok=False, needle="no fill cells")

for f in failures:
    print(f)
if failures:
    sys.exit(1)
print("check.py self-test: all cases behave")
