#!/usr/bin/env python3
"""Gmsh's 2D boundary-layer mesh of the walls blmesh meshes, written as a blmesh .vtu for bl-quality.

    bench_gmsh.py NORMALS.vtu OUT.vtu --layers N --first-height A --growth G [--json FILE]

The input is bl-normals' output, so both meshers start from the same wall discretisation and the
same far field (issue 6). From it:
  * wall loops: the wall lines (region 5) with nonzero length, virtual fan copies (wall_vertex 2)
    merged into the wall vertex they copy; the far field: the region-7 lines;
  * fan points: the wall vertices that bl-normals gave virtual copies, i.e. the convex corners
    turning at least --fan-angle (60° by default); Gmsh's fan element count is the largest number
    of virtual segments blmesh put at one corner;
  * one Gmsh line per segment with exactly two nodes (transfinite), so Gmsh meshes the same walls.
Gmsh then meshes with its BoundaryLayer field: Size = first height, Ratio = growth, NbLayers = N,
Thickness = the ideal total height Σ_{k<N} A G^k, Quads = 1 (quads in the layer, triangles outside).

The result is converted to the blmesh data model (formats/SPEC.md) so that the same metric code
(bl-quality) scores both meshes: wall lines get region 5 and their segment index as `source`, far
field lines region 7; layer cells are found by walking out from each wall edge through the quads
stacked on it (the cell across the top edge of the previous one; all columns one layer at a time,
at most N, ending where the next cell is markedly thinner — the facing wall's layers in a slot),
giving `layer` k and the wall segment as `source`; the first-layer triangles of Gmsh's fans at a fan point start virtual columns
of their own (SPEC.md §3's virtual segment layout). Every other 2D cell is fill (region 4). Cells
are only rotated (never reflected) into SPEC.md's vertex order, so an inverted Gmsh cell stays
inverted. The layer parameters travel as FieldData, as in blmesh's own files.

--json writes {"status": "ok" | "failed", "error", "seconds": {"geometry", "mesh", "convert",
"cpu_geometry_mesh" (this process's CPU time over geometry + mesh)},
"nodes", "quads", "triangles", "layer_cells", "gmsh_negative_jacobians", ...}. A Gmsh failure is a result: status "failed" and exit code 0.
"""

import argparse
import json
import sys
import time

import numpy as np
import pyvista as pv

REGION_WALL_LAYER, REGION_FILL, REGION_WALL, REGION_FARFIELD = 1, 4, 5, 7
VTK_LINE, VTK_TRIANGLE, VTK_QUAD = 3, 5, 9


def signed_area(points):
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def point_in_polygon(p, polygon):
    """Even-odd ray casting."""
    x, y = p
    inside = False
    n = len(polygon)
    for i in range(n):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % n]
        if (y0 > y) != (y1 > y):
            if x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
    return inside


def read_walls(path):
    """Loops (lists of vertex indices, fluid on the left), their kinds, fan corners, points."""
    mesh = pv.read(path)
    points = np.asarray(mesh.points)[:, :2]
    region = np.asarray(mesh.cell_data["region"])
    wall_vertex = np.asarray(mesh.point_data["wall_vertex"])
    if not np.all(mesh.celltypes == VTK_LINE):
        raise ValueError("expected bl-normals output (lines only)")
    lines = mesh.cells.reshape(-1, 3)[:, 1:]

    # Virtual copies → the real wall vertex at the same place.
    real_at = {tuple(points[i]): i for i in np.flatnonzero(wall_vertex == 1)}
    canonical = np.arange(len(points))
    copies = {}
    for i in np.flatnonzero(wall_vertex == 2):
        original = real_at.get(tuple(points[i]))
        if original is None:
            raise ValueError(f"virtual wall vertex {i} copies no wall vertex")
        canonical[i] = original
        copies[original] = copies.get(original, 0) + 1

    loops = []
    for kind, code in (("wall", REGION_WALL), ("farfield", REGION_FARFIELD)):
        successor = {}
        for a, b in lines[region == code]:
            a, b = int(canonical[a]), int(canonical[b])
            if a == b:
                continue  # a virtual (fan) segment
            if a in successor:
                raise ValueError(f"{kind} vertex {a} starts two segments (not a set of closed loops)")
            successor[a] = b
        unvisited = set(successor)
        while unvisited:
            start = min(unvisited)
            loop = [start]
            unvisited.discard(start)
            v = successor[start]
            while v != start:
                if v not in unvisited:
                    raise ValueError(f"{kind} boundary is not a set of closed loops (at vertex {v})")
                loop.append(v)
                unvisited.discard(v)
                v = successor[v]
            loops.append((kind, loop))
    # Fan corners: a corner with c virtual copies has c virtual segments (fan cells) in blmesh.
    return points, loops, copies


def build_geometry(gmsh, points, loops, fans, first_height, growth, layers):
    """Gmsh geo model; returns {segment index: (a, b) point tags} for the wall and the fan tags."""
    geo = gmsh.model.geo
    # Local size at each vertex: the mean length of its two segments (the fill grades from there).
    size = {}
    for _, loop in loops:
        n = len(loop)
        for k, v in enumerate(loop):
            prev, nxt = loop[k - 1], loop[(k + 1) % n]
            size[v] = 0.5 * (np.linalg.norm(points[v] - points[prev]) + np.linalg.norm(points[nxt] - points[v]))
    tag = {v: geo.addPoint(float(points[v, 0]), float(points[v, 1]), 0.0, float(size[v])) for v in size}

    wall_segments = []  # (line tag, a, b) in blmesh vertex indices
    curve_loops = []
    for kind, loop in loops:
        line_tags = []
        for k, a in enumerate(loop):
            b = loop[(k + 1) % len(loop)]
            line = geo.addLine(tag[a], tag[b])
            line_tags.append(line)
            if kind == "wall":
                wall_segments.append((line, a, b))
        curve_loops.append((kind, loop, geo.addCurveLoop(line_tags), line_tags))

    # Fluid regions: each counter-clockwise loop (fluid inside: the far field, or a pocket's wall)
    # bounds one region; each clockwise loop (a body) is a hole of the smallest such loop around it.
    outers = [c for c in curve_loops if signed_area(points[c[1]]) > 0]
    holes = [c for c in curve_loops if signed_area(points[c[1]]) <= 0]
    if not outers:
        raise ValueError("no counter-clockwise (outer) boundary loop")
    members = {id(o): [] for o in outers}
    for h in holes:
        probe = points[h[1][0]]
        around = [o for o in outers if point_in_polygon(probe, points[o[1]])]
        if not around:
            raise ValueError("a wall loop lies outside every outer loop")
        smallest = min(around, key=lambda o: abs(signed_area(points[o[1]])))
        members[id(smallest)].append(h[2])
    for o in outers:
        geo.addPlaneSurface([o[2]] + members[id(o)])
    geo.synchronize()
    for _, _, _, line_tags in curve_loops:
        for line in line_tags:
            gmsh.model.mesh.setTransfiniteCurve(line, 2)

    field = gmsh.model.mesh.field
    f = field.add("BoundaryLayer")
    field.setNumbers(f, "CurvesList", [s[0] for s in wall_segments])
    field.setNumber(f, "Size", first_height)
    field.setNumber(f, "Ratio", growth)
    field.setNumber(f, "NbLayers", layers)
    field.setNumber(f, "Thickness", sum(first_height * growth**k for k in range(layers)))
    field.setNumber(f, "Quads", 1)
    if fans:
        field.setNumbers(f, "FanPointsList", [tag[v] for v in fans])
        gmsh.option.setNumber("Mesh.BoundaryLayerFanElements", max(fans.values()))
    field.setAsBoundaryLayer(f)
    return wall_segments, {tag[v]: v for v in fans}, tag


def rotate_to(cell, first, second):
    """The cyclic rotation of `cell` that starts with the edge first → second, or None."""
    n = len(cell)
    for k in range(n):
        if cell[k] == first and cell[(k + 1) % n] == second:
            return cell[k:] + cell[:k]
    return None


def convert(gmsh, wall_segments, fan_tags, point_tag, layers, first_height, growth):
    """The Gmsh mesh as a pyvista grid with SPEC.md's region/layer/source/marker arrays."""
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(node_tags)}
    points = np.asarray(coords).reshape(-1, 3).copy()
    points[:, 2] = 0.0

    def point_node(geo_point):
        tags, _, _ = gmsh.model.mesh.getNodes(0, geo_point)
        return index[int(tags[0])]

    cells = []
    for etype, _, enodes in zip(*gmsh.model.mesh.getElements(2)):
        nv = {2: 3, 3: 4}.get(int(etype))
        if nv is None:
            raise ValueError(f"unexpected Gmsh element type {etype}")
        for c in np.asarray(enodes).reshape(-1, nv):
            cells.append([index[int(t)] for t in c])

    edge_cells = {}
    for ci, c in enumerate(cells):
        for k in range(len(c)):
            edge_cells.setdefault(frozenset((c[k], c[(k + 1) % len(c)])), []).append(ci)

    layer = np.full(len(cells), -1, dtype=np.int32)
    source = np.full(len(cells), -1, dtype=np.int32)
    ordered = list(cells)
    max_walk = layers  # Gmsh's NbLayers: a column never has more

    def claim(ci, bottom, k, src):
        """Puts cell ci in layer k of column src, rotated so `bottom` comes first (SPEC.md §3)."""
        cell = rotate_to(cells[ci], *bottom) if len(bottom) == 2 else None
        if cell is None:  # a first-layer fan triangle: its fan point goes first
            j = cells[ci].index(bottom[0])
            cell = cells[ci][j:] + cells[ci][:j]
        ordered[ci], layer[ci], source[ci] = cell, k, src
        return ci

    def top_edge(ci):
        cell = ordered[ci]
        return (cell[2], cell[3]) if len(cell) == 4 else (cell[1], cell[2])

    def height(ci):
        """Bottom (edge midpoint, or the fan point) to top edge midpoint."""
        cell = ordered[ci]
        bottom = cell[:2] if len(cell) == 4 else cell[:1]
        return float(np.linalg.norm(points[list(top_edge(ci))].mean(0) - points[bottom].mean(0)))

    # Layer 0: the quad on each wall edge; the triangles of Gmsh's fans at each fan point.
    fronts = []
    wall_lines = []
    for s, (_, a, b) in enumerate(wall_segments):
        na, nb = point_node(point_tag[a]), point_node(point_tag[b])
        wall_lines.append((na, nb, s))
        on_edge = edge_cells.get(frozenset((na, nb)), [])
        if len(on_edge) == 1 and len(cells[on_edge[0]]) == 4 and layer[on_edge[0]] < 0:
            ci = on_edge[0]
            # An inverted quad runs b → a; it still is this segment's first layer.
            bottom = (na, nb) if rotate_to(cells[ci], na, nb) else (nb, na)
            fronts.append(claim(ci, bottom, 0, s))
    next_source = len(wall_segments)
    for geo_point in fan_tags:
        w = point_node(geo_point)
        for ci, c in enumerate(cells):
            if len(c) != 3 or w not in c or layer[ci] >= 0:
                continue
            j = c.index(w)
            top = frozenset((c[(j + 1) % 3], c[(j + 2) % 3]))
            above = [x for x in edge_cells.get(top, []) if x != ci]
            if above and len(cells[above[0]]) == 4 and layer[above[0]] < 0:
                fronts.append(claim(ci, (w,), 0, next_source))
                next_source += 1
    # Upwards, one layer at a time for all columns together, so that where the layers of facing walls
    # meet (a narrow slot) each column keeps its own cells; a column also ends where the cell above is
    # markedly thinner than its top cell (Gmsh's layers grow outwards: a thinner one belongs to the
    # facing wall's column).
    for k in range(1, max_walk):
        grown = []
        for ci in fronts:
            top = top_edge(ci)
            nxt = [c for c in edge_cells.get(frozenset(top), []) if c != ci]
            if not nxt or len(cells[nxt[0]]) != 4 or layer[nxt[0]] >= 0:
                continue
            up = claim(nxt[0], (top[1], top[0]), k, int(source[ci]))
            if height(up) < 0.9 * height(ci):
                layer[up], source[up], ordered[up] = -1, -1, cells[up]
                continue
            grown.append(up)
        if not grown:
            break
        fronts = grown

    far_lines = []
    for dim, tag in gmsh.model.getEntities(1):
        if any(tag == s[0] for s in wall_segments):
            continue
        for etype, _, enodes in zip(*gmsh.model.mesh.getElements(1, tag)):
            for a, b in np.asarray(enodes).reshape(-1, 2):
                far_lines.append((index[int(a)], index[int(b)]))

    flat, types, region, lay, src, marker = [], [], [], [], [], []
    for a, b, s in wall_lines:
        flat += [2, a, b]; types.append(VTK_LINE); region.append(REGION_WALL); lay.append(-1); src.append(s); marker.append(1)
    for a, b in far_lines:
        flat += [2, a, b]; types.append(VTK_LINE); region.append(REGION_FARFIELD); lay.append(-1); src.append(-1); marker.append(2)
    for ci, c in enumerate(ordered):
        flat += [len(c)] + list(c)
        types.append(VTK_QUAD if len(c) == 4 else VTK_TRIANGLE)
        region.append(REGION_WALL_LAYER if layer[ci] >= 0 else REGION_FILL)
        lay.append(int(layer[ci])); src.append(int(source[ci])); marker.append(0)
    grid = pv.UnstructuredGrid(np.array(flat, dtype=np.int64), np.array(types, dtype=np.uint8), points)
    for name, values in (("region", region), ("layer", lay), ("source", src), ("marker", marker)):
        grid.cell_data[name] = np.array(values, dtype=np.int32)
    grid.field_data["blmesh_format_version"] = np.array([1], dtype=np.int32)
    grid.field_data["blmesh_dimension"] = np.array([2], dtype=np.int32)
    grid.field_data["blmesh_boundary:wall"] = np.array([1], dtype=np.int32)
    grid.field_data["blmesh_boundary:farfield"] = np.array([2], dtype=np.int32)
    for key, value in (("dimension", 2.0), ("layers", float(layers)), ("first_height", first_height), ("growth", growth)):
        grid.field_data[f"blmesh_parameter:{key}"] = np.array([value], dtype=np.float64)
    quads = sum(1 for c in cells if len(c) == 4)
    return grid, {"nodes": len(points), "quads": quads, "triangles": len(cells) - quads,
                  "layer_cells": int(np.sum(layer >= 0))}


def negative_jacobians(gmsh):
    """Gmsh's own count of 2D elements with minimal scaled Jacobian ≤ 0: a cross-check of bl-quality."""
    count = 0
    for etype in (2, 3):
        tags, _ = gmsh.model.mesh.getElementsByType(etype)
        if len(tags):
            count += int(np.sum(np.asarray(gmsh.model.mesh.getElementQualities(tags, "minSJ")) <= 0))
    return count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("normals")
    parser.add_argument("output")
    parser.add_argument("--layers", type=int, required=True)
    parser.add_argument("--first-height", type=float, required=True)
    parser.add_argument("--growth", type=float, required=True)
    parser.add_argument("--json")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    import gmsh

    result = {"status": "ok", "error": None, "seconds": {}}
    gmsh.initialize(["gmsh", "-v", "2"])  # errors and warnings only
    gmsh.option.setNumber("General.NumThreads", args.threads)
    try:
        points, loops, fans = read_walls(args.normals)
        t0, c0 = time.perf_counter(), time.process_time()
        gmsh.model.add("bench")
        segments, fan_tags, point_tag = build_geometry(
            gmsh, points, loops, fans, args.first_height, args.growth, args.layers)
        t1 = time.perf_counter()
        result["seconds"]["geometry"] = t1 - t0
        result["wall_segments"] = len(segments)
        result["fan_points"] = len(fans)
        result["gmsh_version"] = gmsh.__version__
        try:
            gmsh.model.mesh.generate(2)
        finally:
            result["seconds"]["mesh"] = time.perf_counter() - t1
            result["seconds"]["cpu_geometry_mesh"] = time.process_time() - c0
        t2 = time.perf_counter()
        result["gmsh_negative_jacobians"] = negative_jacobians(gmsh)
        grid, counts = convert(gmsh, segments, fan_tags, point_tag, args.layers, args.first_height, args.growth)
        if counts["quads"] + counts["triangles"] == 0:
            raise RuntimeError("Gmsh produced no 2D element")
        grid.save(args.output, binary=True)
        result["seconds"]["convert"] = time.perf_counter() - t2
        result.update(counts)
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
