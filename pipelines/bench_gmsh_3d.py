#!/usr/bin/env python3
"""Gmsh's 3D boundary-layer mesh of the wall blmesh meshes, written as a blmesh .vtu for bl-quality.

    bench_gmsh_3d.py NORMALS.vtu OUT.vtu --layers N --first-height A --growth G [--method extrude|plugin] [--json FILE]

The 3D counterpart of pipelines/bench_gmsh.py. The input is bl-normals' output, so both meshers start
from the same wall triangles and the same far field:
  * wall: the real wall facets (region 5 triangles whose corners are three distinct positions,
    SPEC.md §3b), their corner copies merged into one point per position; strip and fan cells
    (blmesh's own ridge and corner layout) are left out; the far field: the region-7 triangles
    (region-8 boundaries join it: no layers on them);
  * both become discrete Gmsh surfaces holding exactly these triangles (no parametrisation, so
    Gmsh does not remesh them).
Method `extrude` (the default): `gmsh.model.geo.extrudeBoundaryLayer` of the wall along Gmsh's mesh
normals, one element per layer with the cumulative heights A Σ_{j≤k} G^j (k < N), recombined into
prisms, then a tet volume between the extrusion's top surface and the far field (`mesh.generate(3)`).
Method `plugin`: the tets between wall and far field first, then `Plugin(BoundaryLayer)` on the wall
(Thickness = the ideal total height, Size = A), as Gmsh's benchmarks/bl/bl3d_1.py does; the JSON
records the nodes it added and the wall nodes it moved ("plugin_nodes_added", "plugin_wall_nodes_moved").

The result is converted to the blmesh data model (formats/SPEC.md) so that bl-quality scores both
meshes with the same code: wall triangles get region 5, marker 1 and their facet index as `source`;
far-field triangles region 7; layer cells are found by walking out from each wall facet through the
prisms stacked on it (the prism across the top face of the previous one, at most N), giving `layer` k
and the facet as `source`; every other 3D cell is fill (region 4). A prism is only rotated (never
reflected) so that its face on the wall side comes first, so an inverted Gmsh prism stays inverted.
When the tet fill fails, whatever Gmsh made (the prisms) is still converted and scored, with
"fill_ok": false. The layer parameters travel as FieldData, as in blmesh's own files.

--json writes {"status": "ok" | "failed", "error", "fill_ok", "seconds": {"geometry", "mesh", "convert",
"cpu_geometry_mesh"}, "nodes", "prisms", "tets", "pyramids", "layer_cells", "gmsh_negative_jacobians",
"wall_facets", ...}. A Gmsh failure is a result: status "failed" (nothing to score) and exit code 0.
"""

import argparse
import json
import sys
import time

import numpy as np
import pyvista as pv

REGION_WALL_LAYER, REGION_FILL, REGION_WALL, REGION_FARFIELD, REGION_OTHER = 1, 4, 5, 7, 8
VTK_TRIANGLE, VTK_QUAD, VTK_TETRA, VTK_HEXAHEDRON, VTK_WEDGE, VTK_PYRAMID = 5, 9, 10, 12, 13, 14
# Gmsh element type → (VTK type, node count); Gmsh's and VTK's vertex orders agree for these.
GMSH_3D = {4: (VTK_TETRA, 4), 5: (VTK_HEXAHEDRON, 8), 6: (VTK_WEDGE, 6), 7: (VTK_PYRAMID, 5)}


def read_surface(path):
    """(points, wall triangles, far-field triangles) of bl-normals' output, copies merged by position."""
    mesh = pv.read(path)
    if int(np.asarray(mesh.field_data.get("blmesh_dimension", [3]))[0]) != 3:
        raise ValueError(f"{path}: not a 3D mesh")
    region = np.asarray(mesh.cell_data["region"])
    raw = np.asarray(mesh.points, dtype=np.float64)
    first_at, canonical = {}, np.empty(len(raw), dtype=np.int64)
    for i, p in enumerate(map(tuple, raw)):
        canonical[i] = first_at.setdefault(p, i)
    wall, far = [], []
    for c in range(mesh.n_cells):
        if mesh.celltypes[c] != VTK_TRIANGLE:
            continue  # strip quads: blmesh's ridge layout, zero area
        tri = [int(canonical[v]) for v in mesh.get_cell(c).point_ids]
        if region[c] == REGION_WALL:
            if len(set(tri)) == 3:  # a real facet (fade-out and fan triangles have coincident corners)
                wall.append(tri)
        elif region[c] in (REGION_FARFIELD, REGION_OTHER):
            far.append(tri)
    if not wall:
        raise ValueError(f"{path}: no wall facet")
    if not far:
        raise ValueError(f"{path}: no far-field triangle")
    used = sorted({v for t in wall + far for v in t})
    renumber = {v: k for k, v in enumerate(used)}
    return raw[used], [[renumber[v] for v in t] for t in wall], [[renumber[v] for v in t] for t in far]


def build(gmsh, points, wall, far, layers, first_height, growth, method):
    """The discrete wall and far field, the boundary layer and the volume; returns the wall's tag."""
    wall_nodes = sorted({v for t in wall for v in t})
    far_nodes = sorted({v for t in far for v in t} - set(wall_nodes))
    ws = gmsh.model.addDiscreteEntity(2)
    fs = gmsh.model.addDiscreteEntity(2)
    for surface, nodes in ((ws, wall_nodes), (fs, far_nodes)):
        gmsh.model.mesh.addNodes(2, surface, [v + 1 for v in nodes], points[nodes].ravel().tolist())
    gmsh.model.mesh.addElementsByType(ws, 2, [], [v + 1 for t in wall for v in t])
    gmsh.model.mesh.addElementsByType(fs, 2, [], [v + 1 for t in far for v in t])
    total = sum(first_height * growth**k for k in range(layers))
    geo = gmsh.model.geo
    if method == "extrude":
        gmsh.option.setNumber("Geometry.ExtrudeReturnLateralEntities", 0)
        heights, h = [], 0.0
        for k in range(layers):
            h += first_height * growth**k
            heights.append(h)
        out = geo.extrudeBoundaryLayer([(2, ws)], [1] * layers, heights, True)
        top = [t for d, t in out if d == 2]
        geo.addVolume([geo.addSurfaceLoop(top + [fs])])
        geo.synchronize()
    else:  # plugin: tets first, then Plugin(BoundaryLayer) on the wall
        geo.addVolume([geo.addSurfaceLoop([ws, fs])])
        geo.synchronize()
    return ws, fs, total


def rotate_wedge(cell, face):
    """The prism `cell` with the triangle `face` (a set of 3 nodes) as its bottom, or None.

    Only rotations: (0 1 2 | 3 4 5) → (1 2 0 | 4 5 3); a bottom at the top face (3 4 5) becomes
    (3 5 4 | 0 2 1), which keeps the orientation (the bottom seen from the new top is still
    counter-clockwise)."""
    if set(cell[:3]) == face:
        return list(cell)
    if set(cell[3:]) == face:
        return [cell[3], cell[5], cell[4], cell[0], cell[2], cell[1]]
    return None


def convert(gmsh, ws, fs, layers, first_height, growth):
    """Gmsh's mesh as a pyvista grid with SPEC.md's region/layer/source/marker arrays, and counts."""
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(node_tags)}
    points = np.asarray(coords, dtype=np.float64).reshape(-1, 3)

    cells, types = [], []
    for etype, _, enodes in zip(*gmsh.model.mesh.getElements(3)):
        if int(etype) not in GMSH_3D:
            raise ValueError(f"unexpected Gmsh 3D element type {etype}")
        vtk, nv = GMSH_3D[int(etype)]
        for c in np.asarray(enodes).reshape(-1, nv):
            cells.append([index[int(t)] for t in c])
            types.append(vtk)
    face_cells = {}
    for ci, (c, t) in enumerate(zip(cells, types)):
        if t == VTK_WEDGE:
            for f in (c[:3], c[3:]):
                face_cells.setdefault(frozenset(f), []).append(ci)

    def boundary(dim_tags):
        tris = []
        for d, tag in dim_tags:
            for etype, _, enodes in zip(*gmsh.model.mesh.getElements(d, tag)):
                if int(etype) == 2:
                    tris += [[index[int(t)] for t in c] for c in np.asarray(enodes).reshape(-1, 3)]
        return tris

    wall = boundary([(2, ws)])
    layer = np.full(len(cells), -1, dtype=np.int32)
    source = np.full(len(cells), -1, dtype=np.int32)
    for s, tri in enumerate(wall):
        bottom = frozenset(tri)
        for k in range(layers):
            nxt = [c for c in face_cells.get(bottom, []) if layer[c] < 0]
            if len(nxt) != 1:
                break
            ci = nxt[0]
            cells[ci] = rotate_wedge(cells[ci], bottom)
            layer[ci], source[ci] = k, s
            bottom = frozenset(cells[ci][3:])

    far = boundary([(2, fs)])  # the far field's own triangles (the extrusion's top is no boundary)
    flat, vtypes, region, lay, src, marker = [], [], [], [], [], []
    for s, tri in enumerate(wall):
        flat += [3, *tri]; vtypes.append(VTK_TRIANGLE); region.append(REGION_WALL); lay.append(-1); src.append(s); marker.append(1)
    for tri in far:
        flat += [3, *tri]; vtypes.append(VTK_TRIANGLE); region.append(REGION_FARFIELD); lay.append(-1); src.append(-1); marker.append(2)
    for ci, c in enumerate(cells):
        flat += [len(c), *c]; vtypes.append(types[ci])
        region.append(REGION_WALL_LAYER if layer[ci] >= 0 else REGION_FILL)
        lay.append(int(layer[ci])); src.append(int(source[ci])); marker.append(0)
    grid = pv.UnstructuredGrid(np.array(flat, dtype=np.int64), np.array(vtypes, dtype=np.uint8), points)
    for name, values in (("region", region), ("layer", lay), ("source", src), ("marker", marker)):
        grid.cell_data[name] = np.array(values, dtype=np.int32)
    grid.field_data["blmesh_format_version"] = np.array([1], dtype=np.int32)
    grid.field_data["blmesh_dimension"] = np.array([3], dtype=np.int32)
    grid.field_data["blmesh_boundary:wall"] = np.array([1], dtype=np.int32)
    grid.field_data["blmesh_boundary:farfield"] = np.array([2], dtype=np.int32)
    for key, value in (("dimension", 3.0), ("layers", float(layers)), ("first_height", first_height), ("growth", growth)):
        grid.field_data[f"blmesh_parameter:{key}"] = np.array([value], dtype=np.float64)
    counts = {"nodes": len(points), "cells_3d": len(cells), "layer_cells": int(np.sum(layer >= 0)),
              "wall_triangles_out": len(wall), "farfield_triangles_out": len(far)}
    for name, t in (("tets", VTK_TETRA), ("prisms", VTK_WEDGE), ("pyramids", VTK_PYRAMID), ("hexahedra", VTK_HEXAHEDRON)):
        counts[name] = sum(1 for x in types if x == t)
    return grid, counts


def negative_jacobians(gmsh):
    """Gmsh's own count of 3D elements with minimal scaled Jacobian ≤ 0, by type: a cross-check."""
    out = {}
    for etype, name in ((4, "tets"), (5, "hexahedra"), (6, "prisms"), (7, "pyramids")):
        tags, _ = gmsh.model.mesh.getElementsByType(etype)
        if len(tags):
            out[name] = int(np.sum(np.asarray(gmsh.model.mesh.getElementQualities(tags, "minSJ")) <= 0))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("normals")
    parser.add_argument("output")
    parser.add_argument("--layers", type=int, required=True)
    parser.add_argument("--first-height", type=float, required=True)
    parser.add_argument("--growth", type=float, required=True)
    parser.add_argument("--method", choices=["extrude", "plugin"], default="extrude")
    parser.add_argument("--json")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    import gmsh

    result = {"status": "ok", "error": None, "fill_ok": False, "method": args.method, "seconds": {}}
    gmsh.initialize(["gmsh", "-v", "2"])  # errors and warnings only
    gmsh.option.setNumber("General.NumThreads", args.threads)
    try:
        points, wall, far = read_surface(args.normals)
        result["gmsh_version"] = gmsh.__version__
        result["wall_facets"], result["farfield_triangles"] = len(wall), len(far)
        result["wall_nodes"] = len({v for t in wall for v in t})
        t0, c0 = time.perf_counter(), time.process_time()
        gmsh.model.add("bench3d")
        ws, fs, total = build(gmsh, points, wall, far, args.layers, args.first_height, args.growth, args.method)
        t1 = time.perf_counter()
        result["seconds"]["geometry"] = t1 - t0
        try:
            gmsh.model.mesh.generate(3)
            result["fill_ok"] = True
            if args.method == "plugin":
                before = len(gmsh.model.mesh.getNodes()[0])
                wall_tags = sorted({v + 1 for t in wall for v in t})
                gmsh.plugin.setString("BoundaryLayer", "Surfaces", str(ws))
                gmsh.plugin.setString("BoundaryLayer", "Volumes", "1")
                gmsh.plugin.setNumber("BoundaryLayer", "Thickness", total)
                gmsh.plugin.setNumber("BoundaryLayer", "Size", args.first_height)
                gmsh.plugin.run("BoundaryLayer")
                # what the plugin did to the mesh: nodes it added, wall nodes it moved
                result["plugin_nodes_added"] = len(gmsh.model.mesh.getNodes()[0]) - before
                moved = [np.linalg.norm(np.asarray(gmsh.model.mesh.getNode(t)[0]) - points[t - 1]) for t in wall_tags]
                result["plugin_wall_nodes_moved"] = int(np.sum(np.asarray(moved) > 0))
        except Exception as e:  # the fill (or the plugin) failed: score what was made
            result["error"] = " ".join(str(e).split())[:300]
        finally:
            result["seconds"]["mesh"] = time.perf_counter() - t1
            result["seconds"]["cpu_geometry_mesh"] = time.process_time() - c0
        t2 = time.perf_counter()
        result["gmsh_negative_jacobians"] = negative_jacobians(gmsh)
        grid, counts = convert(gmsh, ws, fs, args.layers, args.first_height, args.growth)
        result.update(counts)
        if counts["cells_3d"] == 0:
            raise RuntimeError(result["error"] or "Gmsh produced no 3D element")
        grid.save(args.output, binary=True)
        result["seconds"]["convert"] = time.perf_counter() - t2
    except Exception as e:  # Gmsh failing on a case is a result, recorded as such
        result["status"] = "failed"
        result["error"] = " ".join(str(e).split())[:300]
    finally:
        gmsh.finalize()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)
    else:
        json.dump(result, sys.stdout, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
