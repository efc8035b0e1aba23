#!/usr/bin/env python3
"""Ratio study: every 2D stage's wall time and peak memory on the same case at a ratio of the
largest to the smallest length of 1e3 and of 1e9, at about the same cell count.

The case is the single airfoil (tests/data/2d/naca2412.dat, chord 1, its wall split to segments
of at most 0.001: about 2,400 of them) with 20 layers:
  ratio 1e3: far field 2 chords    (bl-normals --farfield 2),    first height 2e-3, growth 1
  ratio 1e9: far field 1000 chords (bl-normals --farfield 1000), first height 1e-6, growth 1.566
(total heights 0.04 and 0.013 chords). The layer cells are the same in number; the fill differs
by the graded annulus between 2 and 1000 chords (it grows with log K).
Each stage runs as its own process under /usr/bin/time (wall seconds, peak resident memory), the
fastest of --repeat runs kept. Prints a Markdown table (for docs/STATUS.md) and writes the raw
figures as JSON (--json).

    python3 pipelines/ratio_study.py [--repeat 3] [--json bench/ratio_study.json]
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release"
INPUT = ROOT / "tests" / "data" / "2d" / "naca2412.dat"
STAGES = ["normals", "initial", "target", "airmesh", "iterate", "retain", "fill"]
CASES = [
    ("1e3", ["--farfield", "2", "--max-segment", "0.001"], ["--first-height", "2e-3", "--growth", "1", "--layers", "20"]),
    ("1e9", ["--farfield", "1000", "--max-segment", "0.001"], ["--first-height", "1e-6", "--growth", "1.566", "--layers", "20"]),
]


def timed(cmd):
    """(wall seconds, CPU seconds = user + system, peak MiB) of one process; raises on failure."""
    with tempfile.NamedTemporaryFile("r", suffix=".rss") as rss:
        t0 = time.perf_counter()
        done = subprocess.run(["/usr/bin/time", "-f", "%M %U %S", "-o", rss.name] + cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed: {done.stderr.strip()[-500:]}")
        peak_kib, user, system = rss.read().strip().splitlines()[-1].split()
    return wall, float(user) + float(system), int(peak_kib) / 1024.0


def run_case(name, normals_flags, initial_flags, work, repeat):
    d = work / name
    d.mkdir(parents=True, exist_ok=True)
    f = lambda s: str(d / f"{s}.vtu")
    commands = {
        "normals": [str(BIN / "bl-normals"), "-q", str(INPUT), *normals_flags, "-o", f("normals")],
        "initial": [str(BIN / "bl-initial"), "-q", f("normals"), *initial_flags, "-o", f("initial")],
        "target": [str(BIN / "bl-target"), "-q", f("initial"), "-o", f("target")],
        "airmesh": [str(BIN / "bl-airmesh"), "-q", f("target"), "-o", f("airmesh")],
        "iterate": [str(BIN / "bl-iterate"), "-q", f("airmesh"), "-o", f("iterated"), "--log", str(d / "iterate.csv")],
        "retain": [str(BIN / "bl-retain"), "-q", f("iterated"), "-o", f("retained")],
        "fill": [str(BIN / "bl-fill"), "-q", f("retained"), "-o", f("mesh")],
    }
    out = {}
    for stage in STAGES:
        runs = [timed(commands[stage]) for _ in range(repeat)]
        out[stage] = {"seconds": min(r[0] for r in runs), "cpu_seconds": min(r[1] for r in runs), "peak_mib": max(r[2] for r in runs)}
    quality = d / "quality.json"
    subprocess.run([str(BIN / "bl-quality"), f("mesh"), "--json", str(quality)], check=True, capture_output=True)
    q = json.loads(quality.read_text())
    iterations = sum(1 for _ in open(d / "iterate.csv")) - 1
    out["cells"] = q["cells_by_type"]
    out["fill_cells"] = q["cells_by_region"].get("fill", 0)
    out["iterations"] = iterations
    out["inverted"] = q["inverted"]["total"]
    out["layers_reached_min"] = q["layers"]["layers_reached"]["min"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        results = {name: run_case(name, nf, inf, Path(tmp), args.repeat) for name, nf, inf in CASES}
    a, b = results["1e3"], results["1e9"]
    print("| stage | ratio 1e3: wall s / CPU s / MiB | ratio 1e9: wall s / CPU s / MiB | 1e9 / 1e3: wall, CPU |")
    print("|---|---|---|---|")
    for s in STAGES:
        x, y = a[s], b[s]
        cells = lambda r: f"{r['seconds']:.3f} / {r['cpu_seconds']:.2f} / {r['peak_mib']:.0f}"
        cpu = y["cpu_seconds"] / x["cpu_seconds"] if x["cpu_seconds"] > 0 else float("nan")
        print(f"| {s} | {cells(x)} | {cells(y)} | {y['seconds'] / x['seconds']:.2f}, {cpu:.2f} |")
    for key in ["cells", "fill_cells", "iterations", "inverted", "layers_reached_min"]:
        print(f"| {key} | {a[key]} | {b[key]} | |")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    worst = max(max(b[s]["seconds"] / a[s]["seconds"], a[s]["seconds"] / b[s]["seconds"]) for s in STAGES)
    peak = max(r[s]["peak_mib"] for r in results.values() for s in STAGES)
    print(f"\nlargest time ratio between the two (either way): {worst:.2f}; largest peak memory {peak:.0f} MiB", file=sys.stderr)


if __name__ == "__main__":
    main()
