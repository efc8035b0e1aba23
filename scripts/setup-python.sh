#!/usr/bin/env bash
# Creates .venv (git-ignored) with the Python packages the tests use to check blmesh's output
# independently: pyvista (reads every stage's VTK file) and gmsh (reads the .msh results).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
if ! .venv/bin/python -c "import pyvista, gmsh" 2>/dev/null; then
    .venv/bin/pip install --quiet --disable-pip-version-check pyvista gmsh
fi
