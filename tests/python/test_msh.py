"""Gmsh's view of blmesh's .msh output.

Usage: python tests/python/test_msh.py DIR

For every DIR/<tag>.msh with DIR/<tag>.msh.json (written by formats/tests/msh.rs, which runs this
script), opens the file with the gmsh Python module and checks: element counts per Gmsh element
type; the physical groups (dimension, tag, name, element count); every volume element has
positive Jacobian determinants at its nodes and Gauss points as Gmsh computes them (in 2D the
signed determinant of the xy block of Gmsh's Jacobian matrix, since Gmsh's own determinant of a
surface element is unsigned) and, in 3D, a positive "minSJ" quality. Prints one line per problem; exits 1 on any.
"""

import json
import os
import sys

import gmsh
import numpy as np

problems = []


def check_file(path, expect):
    name = os.path.basename(path)
    gmsh.clear()
    gmsh.open(path)
    dim = expect["dimension"]
    types, tags, _ = gmsh.model.mesh.getElements()
    counts = {str(int(t)): len(ts) for t, ts in zip(types, tags)}
    if counts != expect["elements"]:
        problems.append(f"{name}: element counts {counts}, expected {expect['elements']}")
    groups = {}
    for gdim, gtag in gmsh.model.getPhysicalGroups():
        n = 0
        for entity in gmsh.model.getEntitiesForPhysicalGroup(gdim, gtag):
            _, etags, _ = gmsh.model.mesh.getElements(gdim, entity)
            n += sum(len(t) for t in etags)
        groups[f"{gdim} {gtag}"] = [gmsh.model.getPhysicalName(gdim, gtag), n]
    if groups != expect["groups"]:
        problems.append(f"{name}: physical groups {groups}, expected {expect['groups']}")
    checked = 0
    for etype in gmsh.model.mesh.getElementTypes(dim):
        etags, _ = gmsh.model.mesh.getElementsByType(etype)
        _, _, _, n_nodes, local_nodes, _ = gmsh.model.mesh.getElementProperties(etype)
        gauss, _ = gmsh.model.mesh.getIntegrationPoints(etype, "Gauss2")
        for label, local in (("nodes", local_nodes), ("Gauss points", gauss)):
            jacobians, dets, _ = gmsh.model.mesh.getJacobians(etype, local)
            dets = np.asarray(dets)
            if dim == 2:
                # For surface elements Gmsh's determinant is unsigned (|dx/du x dx/dv|); the
                # orientation in the plane is the sign of the xy block of its Jacobian matrix.
                j = np.asarray(jacobians).reshape(-1, 3, 3)  # rows: d/du, d/dv, d/dw of (x, y, z)
                dets = j[:, 0, 0] * j[:, 1, 1] - j[:, 0, 1] * j[:, 1, 0]
            if dets.size == 0 or dets.min() <= 0:
                problems.append(f"{name}: element type {etype}: Jacobian determinant {dets.min() if dets.size else 'none'} <= 0 at {label}")
        quality = np.asarray(gmsh.model.mesh.getElementQualities(etags, "minSJ"))
        if dim == 3 and (quality.size == 0 or quality.min() <= 0):
            problems.append(f"{name}: element type {etype}: minSJ {quality.min() if quality.size else 'none'} <= 0")
        checked += len(etags)
    if checked != expect["volume"]:
        problems.append(f"{name}: {checked} volume elements checked, expected {expect['volume']}")
    return checked


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    directory = sys.argv[1]
    gmsh.initialize(["gmsh", "-noenv"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    total = 0
    files = sorted(f for f in os.listdir(directory) if f.endswith(".msh"))
    for f in files:
        with open(os.path.join(directory, f + ".json")) as j:
            total += check_file(os.path.join(directory, f), json.load(j))
    gmsh.finalize()
    for p in problems:
        print(p)
    if problems or not files:
        return 1
    print(f"gmsh {gmsh.__version__}: {len(files)} files, {total} volume elements with positive Jacobians")
    return 0


if __name__ == "__main__":
    sys.exit(main())
