#!/usr/bin/env python3
"""External 2D filler for bl-fill's export/import: triangulates a cavity .poly written by
`bl-fill --export poly` with Shewchuk's Triangle (PyPI `triangle`, run as a separate tool, so
blmesh links none of its code) and writes Triangle's .node/.ele result for `bl-fill --import`.

Usage: triangle_fill.py CAVITY.poly OUT_PREFIX [--switches pYq20]
  p: triangulate the PSLG; Y: no Steiner point on any segment (a split front edge would leave a
  hanging node on a quad); q20: 20 degree minimum angle.
"""

import argparse
import os
import sys

import triangle


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("poly")
    parser.add_argument("out_prefix")
    parser.add_argument("--switches", default="pYq20")
    args = parser.parse_args()
    directory, file = os.path.split(os.path.abspath(args.poly))
    if not file.endswith(".poly"):
        sys.exit(f"triangle_fill.py: {args.poly}: expected a .poly file")
    cavity = triangle.load(directory, file[: -len(".poly")])
    result = triangle.triangulate(cavity, args.switches)
    vertices, triangles = result["vertices"], result["triangles"]
    with open(args.out_prefix + ".node", "w") as node:
        node.write(f"{len(vertices)} 2 0 0\n")
        for i, (x, y) in enumerate(vertices, start=1):
            node.write(f"{i} {float(x)!r} {float(y)!r}\n")
    with open(args.out_prefix + ".ele", "w") as ele:
        ele.write(f"{len(triangles)} 3 0\n")
        for i, (a, b, c) in enumerate(triangles, start=1):
            ele.write(f"{i} {int(a) + 1} {int(b) + 1} {int(c) + 1}\n")
    print(f"triangle_fill.py: {len(triangles)} triangles, {len(vertices)} vertices -> {args.out_prefix}.node/.ele")


if __name__ == "__main__":
    main()
