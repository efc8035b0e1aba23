#!/usr/bin/env bash
# TetGen 1.5 for the 3D air mesh (bl-airmesh runs the separate `tetgen` program, never links it:
# TetGen is AGPL) and its tests: Debian's `tetgen` package (1.5.0, /usr/bin/tetgen, with its library libtet1.5). When
# `tetgen` is not on PATH it is installed with apt-get; without apt-get this fails loudly, so CI
# never runs the 3D air tests without it.
set -euo pipefail

if command -v tetgen >/dev/null; then
    exit 0
fi
if ! command -v apt-get >/dev/null; then
    echo "setup-tetgen: tetgen not found and no apt-get to install Debian's tetgen:" \
        "install TetGen 1.5 (https://wias-berlin.de/software/tetgen/) on PATH" >&2
    exit 1
fi
sudo=()
if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "setup-tetgen: installing tetgen needs root or sudo" >&2; exit 1; }
    sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
install=("${sudo[@]}" apt-get install -y --no-install-recommends tetgen)
echo "setup-tetgen: installing Debian's tetgen" >&2
"${install[@]}" >/dev/null || { "${sudo[@]}" apt-get update >/dev/null && "${install[@]}" >/dev/null; }
command -v tetgen >/dev/null || { echo "setup-tetgen: tetgen is installed but not on PATH" >&2; exit 1; }
