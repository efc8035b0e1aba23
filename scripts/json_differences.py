"""Lists the leaves that differ between two JSON files (keys only on one side included), with the
relative difference of numbers: scripts/compare-stage-outputs explains a differing quality.json."""
import json
import sys


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                out.append(f"{path}.{key}: only in {'head' if key not in a else 'base'}")
            else:
                walk(a[key], b[key], f"{path}.{key}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif a != b:
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) and a != 0:
            out.append(f"{path}: {a!r} -> {b!r} (relative {abs(b - a) / abs(a):.1e})")
        else:
            out.append(f"{path}: {a!r} -> {b!r}")


if __name__ == "__main__":
    with open(sys.argv[1]) as f, open(sys.argv[2]) as g:
        found = []
        walk(json.load(f), json.load(g), "", found)
    print("\n".join("    " + line for line in found))
