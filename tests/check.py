#!/usr/bin/env python3
"""Validates a blmesh stage file with pyvista, independently of the Rust code.

Usage: python tests/check.py FILE [--stage STAGE] [--dimension 2|3] [--gmsh MSH]

Loads FILE (.vtu or .vtk), checks that it holds only the cell types of the format (line, triangle,
quad, tetra, hexahedron, wedge, pyramid), that no cell is degenerate or inverted, that VTK's own
scaled Jacobian is positive on every volume cell, and that the arrays the stage promises are there
(formats/SPEC.md, "Stages"). With --gmsh, also opens MSH (a .msh of the same stage) with the gmsh
module and checks Gmsh's minimum scaled Jacobian ("minSJ") > 0 on every volume element. Inverted means:
  - 2D triangle: signed area in xy <= 0 (cells are counter-clockwise);
  - 2D quad: any of its 4 corner triangles (both diagonal splits) has signed area <= 0;
  - tetra: signed volume <= 0;
  - wedge: any of the 18 tets of its 6 splits into 3 tets has signed volume <= 0 (bottom 0 1 2
    turns counter-clockwise seen from the top 3 4 5);
  - pyramid: any of its 4 tets (both base diagonals) has signed volume <= 0;
  - hexahedron: its trilinear Jacobian determinant is <= 0 at a point of a 5 x 5 x 5 grid over the
    reference cube (a necessary condition; bl-initial certifies positivity by Bezier coefficients);
  - boundary cells (lines in 2D, triangles/quads in 3D) and 3D quads: zero length or area, or a
    3D quad whose corner triangles disagree with its mean normal. A zero-length line between two
    distinct points one of which is a virtual wall copy (`wall_vertex` 2) is a virtual segment, not
    degenerate; so is a 3D triangle or quad of zero area with two distinct coincident corners and
    a virtual copy among them (a ridge strip or corner fan cell, SPEC.md section 3b).
Prints one line per problem and exits 1 on any; exits 0 with a one-line summary otherwise.
The dimension comes from --dimension, else the file's `blmesh_dimension` field data, else 3 if the
mesh has volume cells or leaves z = 0.
"""

import argparse
import itertools
import sys

import numpy as np

# Stage -> what its output promises (keep in step with formats/SPEC.md, "Stages").
# Each stage promises what the one before it does, plus its own entries.
#   point/cell: arrays that must be present; cell_2d: required in 2D only;
#   regions: region codes that must occur; no_regions: region codes that must not occur.
STAGES = {
    "normals": {"point": ["normal", "wall_vertex"], "cell": ["region", "marker"]},
    "initial": {"after": "normals", "point": ["column", "level"], "cell": ["layer", "source"], "regions": [1, 2]},
    "target": {"after": "initial", "cell": ["target_height"], "cell_2d": ["target_width"], "cell_3d": ["target_scale"]},
    "airmesh": {"after": "target", "regions": [3]},
    "iterate": {"after": "airmesh"},
    "retain": {"after": "target", "no_regions": [2, 3]},
    "fill": {"after": "retain", "regions": [4], "no_regions": [2, 3]},
}
REGION_NAMES = {1: "wall layer", 2: "retention", 3: "air", 4: "fill", 5: "wall", 6: "front", 7: "far field", 8: "boundary"}
CELL_NAMES = {3: "line", 5: "triangle", 9: "quad", 10: "tetra", 12: "hexahedron", 13: "wedge", 14: "pyramid"}
VOLUME_TYPES = [10, 12, 13, 14]
MAX_LINES_PER_KIND = 10


def promises(stage):
    """The accumulated promises of `stage` and the stages before it."""
    merged = {"point": [], "cell": [], "cell_2d": [], "cell_3d": [], "regions": [], "no_regions": []}
    chain = []
    while stage:
        chain.append(STAGES[stage])
        stage = STAGES[stage].get("after")
    for entry in reversed(chain):
        for key in merged:
            merged[key] += [v for v in entry.get(key, []) if v not in merged[key]]
    # A later stage may remove what an earlier one required (retain drops retention and air).
    merged["regions"] = [r for r in merged["regions"] if r not in merged["no_regions"]]
    return merged


def tet_volumes(p, cells):
    a, b, c, d = (p[cells[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6.0


def wedge_tets():
    """The 18 tets (vertex index quadruples) of the 6 splits of a wedge into 3 tets, each
    ordered to be positive on the reference wedge."""
    tets = []
    for p, q, r in itertools.permutations(range(3)):
        # Staircase split for the vertex order (p, q, r): bottom a_i = i, top b_i = i + 3.
        tets += [(p, q, r, r + 3), (p, q, q + 3, r + 3), (p, p + 3, q + 3, r + 3)]
    ref = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]], float)
    oriented = []
    for t in tets:
        t = list(t)
        if tet_volumes(ref, np.array([t]))[0] < 0:
            t[2], t[3] = t[3], t[2]
        assert tet_volumes(ref, np.array([t]))[0] > 0
        oriented.append(t)
    return np.array(oriented)


WEDGE_TETS = wedge_tets()
QUAD_CORNERS = np.array([[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]])


def signed_areas_xy(p, tris):
    a, b, c = (p[tris[:, i]] for i in range(3))
    u, v = b - a, c - a
    return 0.5 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


VERTEX_COUNT = {3: 2, 5: 3, 9: 4, 10: 4, 12: 8, 13: 6, 14: 5}
PYRAMID_TETS = np.array([[0, 1, 2, 4], [0, 2, 3, 4], [0, 1, 3, 4], [1, 2, 3, 4]])


def hexahedron_jacobians(p, conn, samples=5):
    """Smallest determinant of the trilinear map's Jacobian over a grid of the unit cube, per cell."""
    x = p[conn]  # cells x 8 x 3, VTK order: bottom 0 1 2 3, top 4 5 6 7
    ref = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    worst = np.full(len(conn), np.inf)
    t = np.linspace(0.0, 1.0, samples)
    for u in t:
        for v in t:
            for w in t:
                q = np.array([u, v, w])
                grads = np.zeros((8, 3))
                for k, r in enumerate(ref):
                    f = np.where(r == 1, q, 1 - q)
                    s = np.where(r == 1, 1.0, -1.0)
                    grads[k] = [s[0] * f[1] * f[2], f[0] * s[1] * f[2], f[0] * f[1] * s[2]]
                jac = np.einsum("nki,kj->nij", x, grads)  # d x_i / d u_j
                worst = np.minimum(worst, np.linalg.det(jac))
    return worst


def virtual_cells(points, conn, wall_vertex):
    """Cells with two distinct corners at one position and a virtual wall copy among them."""
    if wall_vertex is None:
        return np.zeros(len(conn), bool)
    k = conn.shape[1]
    coincident = np.zeros(len(conn), bool)
    for a in range(k):
        for b in range(a):
            same = np.all(points[conn[:, a]] == points[conn[:, b]], axis=1) & (conn[:, a] != conn[:, b])
            coincident |= same
    return coincident & np.any(wall_vertex[conn] == 2, axis=1)


def geometry_problems(points, types, offsets, connectivity, dimension, wall_vertex=None):
    """(cell index, message) for every degenerate or inverted cell."""
    out = []
    for vtk_type, name in CELL_NAMES.items():
        idx = np.flatnonzero(types == vtk_type)
        if idx.size == 0:
            continue
        k = VERTEX_COUNT[vtk_type]
        if np.any(offsets[idx + 1] - offsets[idx] != k):
            out += [(i, f"{name} without {k} vertices") for i in idx[offsets[idx + 1] - offsets[idx] != k]]
            continue
        conn = connectivity[offsets[idx][:, None] + np.arange(k)]
        if vtk_type == 3:
            length = np.linalg.norm(points[conn[:, 1]] - points[conn[:, 0]], axis=1)
            # A virtual (fan) segment joins coincident copies of a wall vertex (SPEC.md section 3):
            # zero length is its nature when its ends are distinct points and one is a copy.
            virtual = conn[:, 0] != conn[:, 1]
            virtual &= (wall_vertex[conn[:, 0]] == 2) | (wall_vertex[conn[:, 1]] == 2) if wall_vertex is not None else False
            out += [(i, "line of zero length") for i in idx[(length <= 0) & ~virtual]]
        elif vtk_type == 5 and dimension == 2:
            area = signed_areas_xy(points, conn)
            out += [(i, f"triangle with signed area {a:.3g} (inverted or degenerate)") for i, a in zip(idx, area) if a <= 0]
        elif vtk_type == 5:
            a, b, c = (points[conn[:, k]] for k in range(3))
            area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
            out += [(i, "triangle of zero area") for i in idx[(area <= 0) & ~virtual_cells(points, conn, wall_vertex)]]
        elif vtk_type == 9 and dimension == 2:
            worst = np.min([signed_areas_xy(points, conn[:, corner]) for corner in QUAD_CORNERS], axis=0)
            out += [(i, f"quad with a corner triangle of signed area {a:.3g} (inverted or non-convex)") for i, a in zip(idx, worst) if a <= 0]
        elif vtk_type == 9:
            q = points[conn]
            normal = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])  # mean normal of the quad
            worst = np.min(
                [np.einsum("ij,ij->i", np.cross(q[:, c[1]] - q[:, c[0]], q[:, c[2]] - q[:, c[0]]), normal) for c in QUAD_CORNERS],
                axis=0,
            )
            out += [(i, "3D quad that is degenerate or folded") for i in idx[(worst <= 0) & ~virtual_cells(points, conn, wall_vertex)]]
        elif vtk_type == 10:
            vol = tet_volumes(points, conn)
            out += [(i, f"tetra with signed volume {v:.3g} (inverted or degenerate)") for i, v in zip(idx, vol) if v <= 0]
        elif vtk_type == 13:
            worst = np.min([tet_volumes(points, conn[:, t]) for t in WEDGE_TETS], axis=0)
            out += [(i, f"wedge with a split tet of signed volume {v:.3g} (inverted or degenerate)") for i, v in zip(idx, worst) if v <= 0]
        elif vtk_type == 14:
            worst = np.min([tet_volumes(points, conn[:, t]) for t in PYRAMID_TETS], axis=0)
            out += [(i, f"pyramid with a split tet of signed volume {v:.3g} (inverted or degenerate)") for i, v in zip(idx, worst) if v <= 0]
        elif vtk_type == 12:
            worst = hexahedron_jacobians(points, conn)
            out += [(i, f"hexahedron with a Jacobian determinant {v:.3g} (inverted or degenerate)") for i, v in zip(idx, worst) if v <= 0]
    return out


def gmsh_problems(path):
    """Gmsh's minimum scaled Jacobian of every volume element of a .msh file must be positive."""
    import gmsh

    out = []
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(path)
        elements = 0
        for etype in gmsh.model.mesh.getElementTypes(3):
            etags, _ = gmsh.model.mesh.getElementsByType(etype)
            quality = np.asarray(gmsh.model.mesh.getElementQualities(etags, "minSJ"))
            elements += len(etags)
            if quality.size and quality.min() <= 0:
                out.append(f"{path}: gmsh element type {etype}: {np.count_nonzero(quality <= 0)} elements with minSJ <= 0 (worst {quality.min():.3g})")
        if elements == 0:
            out.append(f"{path}: gmsh finds no volume elements")
    finally:
        gmsh.finalize()
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("file")
    parser.add_argument("--stage", choices=list(STAGES))
    parser.add_argument("--dimension", type=int, choices=[2, 3])
    parser.add_argument("--gmsh", metavar="MSH")
    args = parser.parse_args()

    import pyvista as pv

    problems = []
    try:
        mesh = pv.read(args.file)
    except Exception as e:  # noqa: BLE001 - any reader failure is a problem with the file
        print(f"{args.file}: cannot read: {str(e).splitlines()[0] if str(e) else type(e).__name__}")
        return 1
    if not isinstance(mesh, pv.UnstructuredGrid):
        print(f"{args.file}: holds a {type(mesh).__name__}, expected an unstructured grid")
        return 1
    points = np.asarray(mesh.points, dtype=float)
    types = np.asarray(mesh.celltypes, dtype=int)
    offsets = np.asarray(mesh.cell_offsets if hasattr(type(mesh), "cell_offsets") else mesh.offset)
    connectivity = np.asarray(mesh.cell_connectivity)

    if args.dimension:
        dimension = args.dimension
    elif "blmesh_dimension" in mesh.field_data:
        dimension = int(np.asarray(mesh.field_data["blmesh_dimension"]).ravel()[0])
    else:
        volume = np.isin(types, VOLUME_TYPES).any()
        dimension = 3 if volume or (points.size and np.any(points[:, 2] != 0)) else 2

    if not np.all(np.isfinite(points)):
        problems.append(f"{np.count_nonzero(~np.isfinite(points).all(axis=1))} points have non-finite coordinates")
    if dimension == 2 and points.size and np.any(points[:, 2] != 0):
        problems.append("a 2D mesh with points off z = 0")
    unknown = sorted(set(types.tolist()) - set(CELL_NAMES))
    for t in unknown:
        problems.append(f"{np.count_nonzero(types == t)} cells of VTK type {t}, not one of {sorted(CELL_NAMES)}")
    if dimension == 2 and np.isin(types, VOLUME_TYPES).any():
        problems.append("a 2D mesh with volume cells")
    volume = np.isin(types, VOLUME_TYPES)
    if dimension == 3 and volume.any():
        jacobian = np.asarray(mesh.cell_quality("scaled_jacobian").cell_data["scaled_jacobian"])[volume]
        bad = np.flatnonzero(volume)[~(jacobian > 0)]
        for i in bad[:MAX_LINES_PER_KIND]:
            problems.append(f"cell {i}: VTK scaled Jacobian {jacobian[np.flatnonzero(volume) == i][0]:.3g} <= 0 ({CELL_NAMES.get(types[i], types[i])})")
        if len(bad) > MAX_LINES_PER_KIND:
            problems.append(f"... and {len(bad) - MAX_LINES_PER_KIND} more cells with VTK scaled Jacobian <= 0")
    if args.gmsh:
        problems += gmsh_problems(args.gmsh)

    wall_vertex = np.asarray(mesh.point_data["wall_vertex"]) if "wall_vertex" in mesh.point_data else None
    known = np.isin(types, list(CELL_NAMES))
    by_kind = {}
    for i, message in geometry_problems(points, np.where(known, types, -1), offsets, connectivity, dimension, wall_vertex):
        by_kind.setdefault(message.split(" with ")[0].split(" of ")[0].split(" that ")[0], []).append((i, message))
    for kind, found in by_kind.items():
        for i, message in found[:MAX_LINES_PER_KIND]:
            problems.append(f"cell {i}: {message}")
        if len(found) > MAX_LINES_PER_KIND:
            problems.append(f"... and {len(found) - MAX_LINES_PER_KIND} more bad {kind}s ({len(found)} in all)")

    region = np.asarray(mesh.cell_data["region"]) if "region" in mesh.cell_data else None
    if args.stage:
        need = promises(args.stage)
        for name in need["point"]:
            if name not in mesh.point_data:
                problems.append(f"stage {args.stage}: point array '{name}' is missing")
        for name in need["cell"] + (need["cell_2d"] if dimension == 2 else need["cell_3d"]):
            if name not in mesh.cell_data:
                problems.append(f"stage {args.stage}: cell array '{name}' is missing")
        if region is not None:
            for code in need["regions"]:
                if not np.any(region == code):
                    problems.append(f"stage {args.stage}: no {REGION_NAMES[code]} cells (region {code})")
            for code in need["no_regions"]:
                n = np.count_nonzero(region == code)
                if n:
                    problems.append(f"stage {args.stage}: {n} {REGION_NAMES[code]} cells (region {code}) remain")

    for p in problems:
        print(f"{args.file}: {p}")
    if problems:
        return 1
    counts = ", ".join(f"{np.count_nonzero(types == t)} {CELL_NAMES[t]}" for t in CELL_NAMES if np.any(types == t))
    stage = f", stage {args.stage} arrays present" if args.stage else ""
    print(f"{args.file}: ok: {dimension}D, {mesh.n_points} points, {mesh.n_cells} cells ({counts or 'none'}), none inverted{stage}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
