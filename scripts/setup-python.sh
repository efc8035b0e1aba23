#!/usr/bin/env bash
# Creates (or reuses) the git-ignored virtual environment `.venv` at the repository root with the
# Python packages the test suite uses: pyvista (VTK 9 reader/writer, tests/check.py) and gmsh (checks
# our .msh output as Gmsh itself sees it). Idempotent: when both import already, it returns at once.
# Usage: scripts/setup-python.sh   (prints the venv's python path on its last line)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
python="$venv/bin/python"

if [ -x "$python" ] && "$python" -c 'import pyvista, gmsh, numpy, triangle' >/dev/null 2>&1; then
    echo "$python"
    exit 0
fi

if [ ! -x "$python" ]; then
    host_python="${PYTHON:-python3}"
    if ! "$host_python" -m venv "$venv" 2>/dev/null; then
        # Debian/Ubuntu ship venv separately; install it only when it is missing.
        if command -v apt-get >/dev/null 2>&1; then
            apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
            "$host_python" -m venv "$venv"
        else
            echo "setup-python.sh: cannot create a venv with $host_python" >&2
            exit 1
        fi
    fi
fi
"$python" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$python" -m pip install --quiet --disable-pip-version-check pyvista gmsh numpy triangle
"$python" -c 'import pyvista, gmsh, numpy, triangle' >/dev/null
echo "$python"
