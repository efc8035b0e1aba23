#!/usr/bin/env bash
# OpenFOAM for tests/openfoam.rs (checkMesh on blmesh's polyMesh output): Debian's `openfoam`
# package (v1912), whose tools run after `source /usr/share/openfoam/etc/bashrc`. When checkMesh
# is missing it is installed with apt-get (without the recommended examples: 75 MB to download,
# 450 MB installed, 40 s here). Without apt-get this fails loudly, so CI never skips the check in silence; a
# developer without OpenFOAM sets BLMESH_SKIP_OPENFOAM=1, which skips this step and the test.
set -euo pipefail

have_check_mesh() {
    (
        set +eu
        [ -n "${WM_PROJECT_DIR:-}" ] || . /usr/share/openfoam/etc/bashrc >/dev/null 2>&1
        command -v checkMesh >/dev/null
    )
}

if have_check_mesh; then
    exit 0
fi
if [ -n "${BLMESH_SKIP_OPENFOAM:-}" ]; then
    echo "setup-openfoam: BLMESH_SKIP_OPENFOAM is set: the OpenFOAM test will be skipped" >&2
    exit 0
fi
if ! command -v apt-get >/dev/null; then
    echo "setup-openfoam: checkMesh not found and no apt-get to install Debian's openfoam:" \
        "install OpenFOAM, or set BLMESH_SKIP_OPENFOAM=1 to skip its test" >&2
    exit 1
fi
sudo=()
if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "setup-openfoam: installing openfoam needs root or sudo" >&2; exit 1; }
    sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
install=("${sudo[@]}" apt-get install -y --no-install-recommends openfoam)
echo "setup-openfoam: installing Debian's openfoam" >&2
"${install[@]}" >/dev/null || { "${sudo[@]}" apt-get update >/dev/null && "${install[@]}" >/dev/null; }
have_check_mesh || { echo "setup-openfoam: openfoam is installed but checkMesh does not run" >&2; exit 1; }
