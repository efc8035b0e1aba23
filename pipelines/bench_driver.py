#!/usr/bin/env python3
"""blmesh against Gmsh and against its own limit (issue 6). Run through `pipelines/bench`.

For every 2D case it runs blmesh's seven stages (bl-normals … bl-fill) as separate processes (wall time and peak resident
memory of each, from /usr/bin/time) and Gmsh's 2D BoundaryLayer field on the same walls
(pipelines/bench_gmsh.py, its own process), scores both meshes with the same code (bl-quality
--json), then runs a scaling study (one case refined 1×, 2×, 4×, 8× in wall segments with
`bl-normals --max-segment`), and writes bench/RESULTS.md (generated, never hand-typed),
bench/results.json (every raw figure) and bench/machine.json. The 3D cases (box, ushape, spot against
Gmsh's 3D boundary layers) and the 3D size study are pipelines/bench_3d.py, run after the 2D part;
`--3d` runs them alone (the 2D part of the previous results.json is kept), `--2d` the 2D part alone.

Per-iteration split: bl-iterate --log's CSV (seconds_local, _assembly, _factorization, _solve,
_preconditioner, _cg, _line_search, _driver, _total per iteration). The floor of the method is one
linear solve of the same system per iteration (numeric Cholesky factorisation + solve; under PCG,
preconditioner + CG), so the ratio reported is Σ total / Σ (that solve) over the iterations.
"""

import argparse
import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release"
DATA = ROOT / "tests" / "data" / "2d"
FIRST_HEIGHT = 0.01
GROWTH = 1.15

# name, input, bl-normals flags, bl-initial flags (pipelines/Makefile's parameters).
CASES = [
    ("IMR", "IMR.wrl", [], ["--layers", "29"]),
    ("crmhl", "crmhl.wrl", [], ["--layers", "18"]),
    ("twocube", "twocube.wrl", [], ["--layers", "41"]),
    ("sharp", "sharp.wrl", [], ["--layers", "42"]),
    ("bunny", "bunny.wrl", [], []),  # N from the wall spacing
    ("naca2412", "naca2412.dat", ["--farfield", "20"], ["--layers", "20"]),  # the single airfoil, 20 layers
]
STAGES = ["normals", "initial", "target", "airmesh", "iterate", "retain", "fill"]

SCALING_CASE = ("bunny", "bunny.wrl", [], ["--layers", "38"])
SCALING_FACTORS = [1, 2, 4, 8]
SCALING_BUDGET_SECONDS = 540  # stop refining before the study would pass 10 minutes


def run_stage(cmd, timeout=None):
    """Runs cmd; its wall and CPU (user + system) seconds, peak resident memory, exit code, stderr tail.

    The peak comes from /usr/bin/time (%M): a child forked straight from this Python would report
    at least this Python's own resident size (Linux keeps the pre-exec high-water mark in maxrss).
    """
    import tempfile

    with tempfile.NamedTemporaryFile("r", suffix=".rss") as rss:
        t0 = time.perf_counter()
        proc = subprocess.Popen(["/usr/bin/time", "-f", "%U %S %M", "-o", rss.name, *[str(c) for c in cmd]],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
        timed_out = False
        try:
            err = proc.stderr.read() if timeout is None else _read_with_timeout(proc, timeout)
        except TimeoutError:
            os.killpg(proc.pid, 9)  # the process group this call started: /usr/bin/time and its child
            err, timed_out = proc.stderr.read(), True
        proc.wait()
        seconds = time.perf_counter() - t0
        usage = open(rss.name).read().strip().splitlines()
    fields = usage[-1].split() if usage else []
    try:
        user, system, peak_kb = float(fields[0]), float(fields[1]), int(fields[2])
    except (IndexError, ValueError):  # killed: /usr/bin/time wrote nothing
        user, system, peak_kb = None, None, None
    tail = err.decode(errors="replace").strip().splitlines()[-3:]
    return {
        "seconds": seconds,
        "cpu_seconds": None if user is None else user + system,
        "peak_mib": None if peak_kb is None else peak_kb / 1024.0,
        "exit_code": proc.returncode,
        "timed_out": timed_out,
        "stderr_tail": tail,
    }


def _read_with_timeout(proc, timeout):
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(proc.stderr, selectors.EVENT_READ)
    chunks, end = [], time.perf_counter() + timeout
    while True:
        left = end - time.perf_counter()
        if left <= 0:
            raise TimeoutError
        if sel.select(left):
            chunk = os.read(proc.stderr.fileno(), 65536)
            if not chunk:
                return b"".join(chunks)
            chunks.append(chunk)


def machine(label):
    info = {"label": label, "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    info["nproc"] = os.cpu_count()
    info["cpu_model"] = next(
        (l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
    mem_kb = next(int(l.split()[1]) for l in open("/proc/meminfo") if l.startswith("MemTotal"))
    info["memory_gib"] = round(mem_kb / 1024 / 1024, 1)
    info["kernel"] = platform.release()
    git = lambda *a: subprocess.run(["git", "-C", str(ROOT), *a], capture_output=True, text=True).stdout.strip()
    info["git_commit"] = git("rev-parse", "HEAD")
    info["git_dirty"] = bool(git("status", "--porcelain", "--untracked-files=no"))
    info["rustc"] = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return info


def loadavg():
    return open("/proc/loadavg").read().split()[:3]


def read_parameter(vtu, key):
    import pyvista as pv

    value = pv.read(str(vtu)).field_data.get(f"blmesh_parameter:{key}")
    return None if value is None else float(value[0])


def iteration_log(path):
    """Summary of bl-iterate's CSV: iterations, per-iteration median and sum of each split."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    # The PCG columns (preconditioner, cg, cg_iterations) are 0 or absent under the direct solver.
    value = lambda r, key: float(r.get(key) or 0.0)
    parts = ["local", "assembly", "factorization", "solve", "preconditioner", "cg", "line_search", "driver", "total"]
    summary = {"iterations": len(rows), "sum": {}, "median": {}}
    for p in parts:
        values = sorted(value(r, f"seconds_{p}") for r in rows)
        summary["sum"][p] = sum(values)
        summary["median"][p] = values[len(values) // 2] if values else None
    cg = sorted(value(r, "cg_iterations") for r in rows)
    summary["cg_iterations"] = {"sum": sum(cg), "median": cg[len(cg) // 2] if cg else None}
    summary["linear_solver"] = sorted({r.get("linear_solver") or "direct" for r in rows})
    # the floor: the linear solve of the global step (direct: factorisation + solve; PCG: preconditioner + CG)
    solve = lambda r: sum(value(r, f"seconds_{p}") for p in ("factorization", "solve", "preconditioner", "cg"))
    floor = sum(solve(r) for r in rows)
    summary["ratio_to_factorization_solve"] = summary["sum"]["total"] / floor if floor > 0 else None
    ratios = sorted(value(r, "seconds_total") / solve(r) for r in rows if solve(r) > 0)
    summary["median_iteration_ratio"] = ratios[len(ratios) // 2] if ratios else None
    return summary


def quality(vtu, json_path):
    """bl-quality's report of a mesh (the one metric code for both meshers), condensed."""
    r = run_stage([BIN / "bl-quality", "-q", vtu, "--json", json_path])
    if r["exit_code"] != 0:
        return {"error": " ".join(r["stderr_tail"])}
    q = json.load(open(json_path))
    layers = q.get("layers") or {}
    reached = layers.get("layers_reached") or {}
    height = layers.get("total_height_ratio") or {}
    skew = q.get("skewness", {})
    fill = q.get("fill") or {}
    return {
        "cells": q["cells"],
        "cells_by_type": q.get("cells_by_type"),
        "inverted": q["inverted"]["total"],
        "segments": layers.get("segments"),
        "virtual_segments": layers.get("virtual_segments"),
        "layers_requested": layers.get("requested_layers"),
        "layers_min": reached.get("min"),
        "layers_mean": reached.get("mean"),
        "segments_short": layers.get("segments_short_of_requested"),
        "height_ratio_min": height.get("min"),
        "height_ratio_median": height.get("median"),
        "quad_skew_max": (skew.get("quad") or {}).get("max"),
        "quad_skew_p99": (skew.get("quad") or {}).get("p99"),
        "tri_skew_max": (skew.get("triangle") or {}).get("max"),
        "tri_skew_p99": (skew.get("triangle") or {}).get("p99"),
        "fill_min_angle": fill.get("min_angle_deg"),
        "fill_below_20": fill.get("below_20_deg"),
        # 3D
        "wedge_skew_max": (skew.get("wedge") or {}).get("max"),
        "wedge_skew_p99": (skew.get("wedge") or {}).get("p99"),
        "hexahedron_skew_max": (skew.get("hexahedron") or {}).get("max"),
        "tetra_skew_max": (skew.get("tetra") or {}).get("max"),
        "tetra_skew_p99": (skew.get("tetra") or {}).get("p99"),
        "tet_dihedral_min": (q.get("tet_dihedral") or {}).get("min_deg"),
        "first_height_ratio_median": (layers.get("first_height_ratio") or {}).get("median"),
        "inverted_by_type": q["inverted"].get("by_type"),
    }


def run_blmesh(name, input_file, normals_flags, initial_flags, work, extra_normals=(), data=DATA,
               initial_base=("--first-height", FIRST_HEIGHT, "--growth", GROWTH), iterate_flags=(), quiet_iterate=True):
    """The seven stages, each a process reading the previous stage's file; then bl-quality.

    `data` is the input's folder (an absolute input_file overrides it); 3D passes its first height in
    initial_flags and only the growth in initial_base (pipelines/Makefile's 3D parameters); with
    quiet_iterate False bl-iterate's progress lines end up in the stage's stderr tail (how far a
    failed run got: it writes no log then)."""
    work.mkdir(parents=True, exist_ok=True)
    (work / "iterate.csv").unlink(missing_ok=True)  # a failed run must not report an older run's log
    files = {s: work / f"{s}.vtu" for s in STAGES}
    commands = {
        "normals": [BIN / "bl-normals", "-q", *normals_flags, *extra_normals, Path(data) / input_file, "-o", files["normals"]],
        "initial": [BIN / "bl-initial", "-q", *initial_base, *initial_flags,
                    files["normals"], "-o", files["initial"]],
        "target": [BIN / "bl-target", "-q", files["initial"], "-o", files["target"]],
        "airmesh": [BIN / "bl-airmesh", "-q", files["target"], "-o", files["airmesh"]],
        "iterate": [BIN / "bl-iterate", *(["-q"] if quiet_iterate else []), *iterate_flags, files["airmesh"], "-o", files["iterate"],
                    "--log", work / "iterate.csv"],
        "retain": [BIN / "bl-retain", "-q", files["iterate"], "-o", files["retain"]],
        "fill": [BIN / "bl-fill", "-q", files["retain"], "-o", files["fill"]],
    }
    result = {"status": "ok", "stages": {}}
    for stage in STAGES:
        r = run_stage(commands[stage])
        result["stages"][stage] = r
        if r["exit_code"] != 0:
            result["status"] = f"failed in bl-{stage}"
            result["error"] = " ".join(r["stderr_tail"])
            break
    done = result["stages"].values()
    result["seconds_total"] = sum(r["seconds"] for r in done)
    result["cpu_seconds_total"] = sum(r["cpu_seconds"] or 0.0 for r in done)
    result["peak_mib"] = max(r["peak_mib"] or 0.0 for r in done)
    if (work / "iterate.csv").exists() and "iterate" in result["stages"]:
        result["iteration"] = iteration_log(work / "iterate.csv")
    if result["status"] == "ok":
        result["layers"] = read_parameter(files["initial"], "layers")
        result["quality"] = quality(files["fill"], work / "quality.json")
    return result, files


def run_gmsh(python, normals_vtu, layers, work, timeout, tag="gmsh"):
    out, report = work / f"{tag}.vtu", work / f"{tag}.json"
    for stale in (out, report):
        stale.unlink(missing_ok=True)
    r = run_stage([python, ROOT / "pipelines" / "bench_gmsh.py", normals_vtu, out, "--layers", int(layers),
                   "--first-height", FIRST_HEIGHT, "--growth", GROWTH, "--json", report], timeout=timeout)
    result = {"process": r}
    if report.exists():
        result.update(json.load(open(report)))
    else:
        result["status"] = "failed"
        result["error"] = "timed out" if r["timed_out"] else (" ".join(r["stderr_tail"]) or f"exit {r['exit_code']}")
    s = result.get("seconds", {})
    result["seconds_mesher"] = s.get("geometry", 0.0) + s.get("mesh", 0.0)  # Gmsh's own work
    result["cpu_seconds_mesher"] = s.get("cpu_geometry_mesh")
    if result.get("status") == "ok":
        result["quality"] = quality(out, work / f"{tag}_quality.json")
    return result


def largest_gmsh_layers(python, normals_vtu, layers, work, timeout):
    """When Gmsh fails with N layers: the largest N' < N it meshes (bisection), and that run."""
    lo, hi, best, last = 0, int(layers), None, None
    while hi - lo > 1:
        last = (lo + hi) // 2
        r = run_gmsh(python, normals_vtu, last, work, timeout, tag="gmsh_reduced")
        if r.get("status") == "ok":
            lo, best = last, r
        else:
            hi = last
    if best is not None and last != lo:
        best = run_gmsh(python, normals_vtu, lo, work, timeout, tag="gmsh_reduced")  # leave its files behind
    return lo, best


def least_squares_slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((x - mx) ** 2 for x in lx)
    return sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx if sxx > 0 else None


def fastest(runs, seconds):
    """The fastest successful run of repeated ones (the least disturbed on a shared machine)."""
    ok = [r for r in runs if r[0].get("status") == "ok"]
    best = min(ok, key=lambda r: seconds(r[0])) if ok else runs[-1]
    best[0]["repeats"] = len(runs)
    best[0]["seconds_all_repeats"] = [seconds(r[0]) for r in runs]
    return best


def scaling_study(work, repeats):
    name, input_file, normals_flags, initial_flags = SCALING_CASE
    base = work / "scaling_probe"
    base.mkdir(parents=True, exist_ok=True)
    # The longest wall segment of the unrefined case: L = that / factor halves it each level.
    probe = base / "normals.vtu"
    subprocess.run([str(BIN / "bl-normals"), "-q", *normals_flags, str(DATA / input_file), "-o", str(probe)], check=True)
    import numpy as np
    import pyvista as pv

    m = pv.read(str(probe))
    lines = m.cells.reshape(-1, 3)[:, 1:][np.asarray(m.cell_data["region"]) == 5]
    longest = float(np.max(np.linalg.norm(m.points[lines[:, 1]] - m.points[lines[:, 0]], axis=1)))
    rows, started = [], time.perf_counter()
    for factor in SCALING_FACTORS:
        extra = [] if factor == 1 else ["--max-segment", repr(longest / factor * 1.0000001)]
        result, files = fastest(
            [run_blmesh(name, input_file, normals_flags, initial_flags, work / f"scaling_{factor}x", extra)
             for _ in range(repeats)], lambda r: r["stages"].get("iterate", {}).get("seconds", math.inf))
        row = {"factor": factor, "max_segment": None if factor == 1 else longest / factor, "status": result["status"],
               "seconds_total": result["seconds_total"]}
        if result["status"] == "ok":
            q, it = result["quality"], result["iteration"]
            cells = pv.read(str(files["airmesh"]))
            region = np.asarray(cells.cell_data["region"])
            row.update({
                "wall_segments": q["segments"],  # real segments (fan columns are counted apart)
                "layer_cells": int(np.sum((region == 1) | (region == 2))),
                "system_cells": int(np.sum((region == 1) | (region == 2) | (region == 3))),
                "iterations": it["iterations"],
                "seconds_iterate": result["stages"]["iterate"]["seconds"],
                "seconds_per_iteration": it["sum"]["total"] / it["iterations"],
                "cpu_seconds_per_iteration": result["stages"]["iterate"]["cpu_seconds"] / it["iterations"],
                "seconds_factorization_solve_per_iteration":
                    (it["sum"]["factorization"] + it["sum"]["solve"]) / it["iterations"],
                "ratio_to_factorization_solve": it["ratio_to_factorization_solve"],
                "inverted": q["inverted"],
                "peak_mib_iterate": result["stages"]["iterate"]["peak_mib"],
            })
        rows.append(row)
        print(f"  scaling {factor}x: {row.get('layer_cells')} layer cells, {row.get('iterations')} iterations, "
              f"{row.get('seconds_per_iteration', float('nan')):.4f} s/iteration", flush=True)
        projected = (time.perf_counter() - started) * 6  # the next level costs several times this one
        if time.perf_counter() - started > SCALING_BUDGET_SECONDS or (factor != SCALING_FACTORS[-1] and projected > SCALING_BUDGET_SECONDS * 2):
            if factor != SCALING_FACTORS[-1]:
                rows.append({"factor": factor * 2, "status": "skipped: the study's 10-minute budget"})
            break
    ok = [r for r in rows if r.get("status") == "ok"]
    fits = {}
    if len(ok) >= 2:
        cells = [r["layer_cells"] for r in ok]
        fits["seconds_per_iteration"] = least_squares_slope(cells, [r["seconds_per_iteration"] for r in ok])
        fits["iterations"] = least_squares_slope(cells, [r["iterations"] for r in ok])
        fits["cpu_seconds_per_iteration"] = least_squares_slope(cells, [r["cpu_seconds_per_iteration"] for r in ok])
        fits["seconds_iterate"] = least_squares_slope(cells, [r["seconds_iterate"] for r in ok])
        fits["factorization_solve_per_iteration"] = least_squares_slope(
            cells, [r["seconds_factorization_solve_per_iteration"] for r in ok])
    return {"case": name, "initial_flags": initial_flags, "longest_segment": longest, "rows": rows,
            "exponents_vs_layer_cells": fits, "seconds": time.perf_counter() - started}


def fmt(x, digits=3):
    if x is None:
        return "–"
    if isinstance(x, int):
        return str(x)
    return f"{x:.{digits}f}"


def markdown(results):
    m = results["machine"]
    out = ["# blmesh benchmark results", "",
           "Generated by `pipelines/bench` (pipelines/bench_driver.py) — do not edit by hand; rerun it.", "",
           "## Machine", "",
           f"- date (UTC): {m['date_utc']}; git commit `{m['git_commit']}`{' (with uncommitted changes)' if m['git_dirty'] else ''}",
           f"- CPU: {m['cpu_model']}, nproc {m['nproc']}; memory {m['memory_gib']} GiB; Linux {m['kernel']}; {m['rustc']}",
           f"- Gmsh {results.get('gmsh_version', '?')} (Python API, 1 thread); blmesh release build; every "
           f"measurement run {results['repeats']}× and the fastest run kept",
           f"- load average (1/5/15 min) at start {' / '.join(results['load_start'])}, at end {' / '.join(results['load_end'])}"
           " — the machine is shared, so absolute timings are noisy; ratios measured within one run are more telling.",
           "",
           f"Parameters: first height {FIRST_HEIGHT}, growth {GROWTH}, layer counts of pipelines/Makefile (bunny: N from the "
           "wall spacing, passed to Gmsh as NbLayers). Gmsh meshes the walls and far field of blmesh's bl-normals output "
           "(one transfinite 2-node line per segment), BoundaryLayer field with Quads = 1 and FanPointsList at blmesh's "
           "fan corners (convex turning ≥ 60°). Both meshes are scored by `bl-quality --json` (Gmsh's converted to the "
           "blmesh data model by pipelines/bench_gmsh.py: layer cells found by walking out from the wall edges).", ""]

    out += ["## Quality (same metric code for both)", "",
            "| case | mesher | status | cells | inverted | layers min / mean (of N) | segments short of N | total height / ideal min / median | quad skew max / p99 | triangle skew max / p99 | fill min angle (° ; cells < 20°) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in results["cases"]:
        for mesher in ("blmesh", "gmsh", "gmsh_reduced"):
            if mesher not in c:
                continue
            r = c[mesher]
            q = r.get("quality") or {}
            status = r.get("status", "?")
            if status != "ok":
                status = f"{status}: {r.get('error', '')}"[:90].replace("|", "/")
            label = f"gmsh, N reduced to {r['layers']}" if mesher == "gmsh_reduced" else mesher
            inverted = fmt(q.get('inverted'))
            if mesher != "blmesh" and r.get("gmsh_negative_jacobians") is not None:
                inverted += f" (Gmsh's minSJ ≤ 0: {r['gmsh_negative_jacobians']})"
            out.append(
                f"| {c['name']} | {label} | {status} | {fmt(q.get('cells'))} | {inverted} | "
                f"{fmt(q.get('layers_min'))} / {fmt(q.get('layers_mean'), 2)} (of {fmt(q.get('layers_requested'))}) | "
                f"{fmt(q.get('segments_short'))} | {fmt(q.get('height_ratio_min'))} / {fmt(q.get('height_ratio_median'))} | "
                f"{fmt(q.get('quad_skew_max'))} / {fmt(q.get('quad_skew_p99'))} | {fmt(q.get('tri_skew_max'))} / {fmt(q.get('tri_skew_p99'))} | "
                f"{fmt(q.get('fill_min_angle'), 2)} ; {fmt(q.get('fill_below_20'))} |")
    out += ["", "\"gmsh, N reduced to n\": when Gmsh fails with the case's N, the largest layer count it meshes "
            "(bisection over 1..N−1, assuming success is monotone in N), to show what it can do there. "
            "Layers are counted per real wall segment (fan/virtual segments apart); \"fill\" is every 2D cell outside "
            "the layers (for Gmsh also any fan cell the walk did not attribute to a column).", ""]

    out += ["## Wall time and memory", "",
            "| case | " + " | ".join(STAGES) + " | blmesh total (s) | blmesh CPU (s) | iterations | Gmsh geometry + mesh (s) | Gmsh CPU (s) | Gmsh process (s) | blmesh / Gmsh | blmesh / Gmsh CPU | peak MiB blmesh (largest stage) / Gmsh |",
            "|---|" + "---|" * len(STAGES) + "---|---|---|---|---|---|---|---|---|"]
    for c in results["cases"]:
        b, g = c["blmesh"], c["gmsh"]
        stages = [fmt(b["stages"][s]["seconds"], 2) if s in b["stages"] else "–" for s in STAGES]
        it = (b.get("iteration") or {}).get("iterations")
        ratio = c.get("time_ratio")
        gmsh_time = fmt(g.get('seconds_mesher'), 2) if g.get('status') == 'ok' else 'failed'
        ratio_text = fmt(ratio, 1) if ratio else '–'
        red = c.get("gmsh_reduced")
        if red and red.get("status") == "ok":
            gmsh_time += f" (N = {red['layers']}: {fmt(red['seconds_mesher'], 2)})"
            ratio_text += f" (vs N = {red['layers']}: {fmt(b['seconds_total'] / red['seconds_mesher'], 1)})"
        out.append(f"| {c['name']} | " + " | ".join(stages) + f" | {fmt(b['seconds_total'], 2)} | {fmt(b.get('cpu_seconds_total'), 2)} | {fmt(it)} | "
                   f"{gmsh_time} | {fmt(g.get('cpu_seconds_mesher'), 2) if g.get('status') == 'ok' else '–'} | "
                   f"{fmt(g['process']['seconds'], 2)} | {ratio_text} | {fmt(c.get('cpu_ratio'), 1) if c.get('cpu_ratio') else '–'} | {fmt(b['peak_mib'], 0)} / {fmt(g['process']['peak_mib'], 0)} |")
    out += ["", "Stage times are whole processes (start-up, reading and writing the intermediate .vtu included); "
            "\"Gmsh geometry + mesh\" is measured inside its process around geometry building and `mesh.generate(2)` "
            "(Python start-up, gmsh import and the conversion for scoring excluded); \"blmesh / Gmsh\" is the ratio of "
            "these wall times. CPU columns: user + system time (blmesh: the seven stage processes; Gmsh: its process "
            "over geometry + mesh), less disturbed by the load than wall time.", ""]

    out += ["## bl-iterate per-iteration split (median ms per iteration)", "",
            "| case | iterations | local | assembly | factorization | solve | line search | driver | total | Σ total / Σ (factorization + solve) |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for c in results["cases"]:
        it = c["blmesh"].get("iteration")
        if not it:
            continue
        med = it["median"]
        cols = " | ".join(fmt(1000 * med[p], 1) for p in ["local", "assembly", "factorization", "solve", "line_search", "driver", "total"])
        out.append(f"| {c['name']} | {it['iterations']} | {cols} | {fmt(it['ratio_to_factorization_solve'], 2)} |")
    out.append("")

    s = results.get("scaling")
    if s:
        out += [f"## Scaling: {s['case']} refined in wall segments ({' '.join(s['initial_flags'])}; "
                f"`bl-normals --max-segment L`, L = longest segment / factor)", "",
                "| factor | wall segments | layer cells | cells in the system (layer + air) | iterations | s / iteration | CPU s / iteration | factorization + solve s / iteration | Σ total / Σ (fact. + solve) | bl-iterate (s) | inverted | peak MiB (bl-iterate) |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in s["rows"]:
            if r.get("status") != "ok":
                out.append(f"| {r['factor']}× | {r.get('status')} |" + " |" * 10)
                continue
            out.append(f"| {r['factor']}× | {r['wall_segments']} | {r['layer_cells']} | {r['system_cells']} | {r['iterations']} | "
                       f"{fmt(r['seconds_per_iteration'], 4)} | {fmt(r['cpu_seconds_per_iteration'], 4)} | {fmt(r['seconds_factorization_solve_per_iteration'], 4)} | "
                       f"{fmt(r['ratio_to_factorization_solve'], 2)} | {fmt(r['seconds_iterate'], 2)} | {r['inverted']} | {fmt(r['peak_mib_iterate'], 0)} |")
        e = s["exponents_vs_layer_cells"]
        out += ["", "Fitted exponents (least squares on log–log, against layer cells): "
                f"time per iteration ∝ cells^{fmt(e.get('seconds_per_iteration'), 2)} "
                f"(CPU time per iteration: ^{fmt(e.get('cpu_seconds_per_iteration'), 2)}), "
                f"factorization + solve per iteration ∝ cells^{fmt(e.get('factorization_solve_per_iteration'), 2)}, "
                f"iterations ∝ cells^{fmt(e.get('iterations'), 2)}, whole bl-iterate ∝ cells^{fmt(e.get('seconds_iterate'), 2)}. "
                f"Study wall time: {fmt(s['seconds'], 0)} s. \"s / iteration\" and the split are bl-iterate's own wall "
                "clock (--log); \"CPU s / iteration\" is the bl-iterate process's user + system time over its iterations "
                "(set-up and file I/O included), less disturbed by other processes than wall time.", ""]
    if results.get("cases_3d"):
        import bench_3d

        out += bench_3d.markdown(results)
    out += ["## Ratios", ""] + [f"- {line}" for line in results["ratio_lines"]] + [""]
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description="blmesh vs Gmsh benchmark (issue 6)")
    parser.add_argument("--python", default=sys.executable, help="python with gmsh and pyvista (the venv)")
    parser.add_argument("--cases", nargs="*", help="only these cases (names as in the table)")
    parser.add_argument("--no-scaling", action="store_true", help="no scaling study (2D) and no size study (3D)")
    only = parser.add_mutually_exclusive_group()
    only.add_argument("--3d", dest="only_3d", action="store_true",
                      help="only the 3D cases (box, ushape, spot) and the 3D size study; the 2D part of RESULTS.md "
                           "is kept from the previous results.json")
    only.add_argument("--2d", dest="only_2d", action="store_true",
                      help="only the 2D cases and scaling study; the 3D part is kept from the previous results.json")
    parser.add_argument("--render-only", action="store_true",
                        help="only regenerate RESULTS.md from the results.json already in --results")
    parser.add_argument("--repeats-3d", type=int, default=1, help="runs per 3D blmesh measurement (the U-shape takes minutes)")
    parser.add_argument("--scaling-3d-iterations", type=int, default=5,
                        help="bl-iterate --max-iterations in the 3D size study (both sizes do the same work)")
    parser.add_argument("--repeats", type=int, default=3, help="runs per measurement; the fastest is kept")
    parser.add_argument("--gmsh-timeout", type=float, default=600)
    parser.add_argument("--work", default=str(ROOT / "pipelines" / "out" / "bench"), help="intermediate files")
    parser.add_argument("--results", default=str(ROOT / "bench"), help="where RESULTS.md and the JSON go")
    args = parser.parse_args()

    work, results_dir = Path(args.work), Path(args.results)
    results_dir.mkdir(parents=True, exist_ok=True)
    import bench_3d

    if args.render_only:
        (results_dir / "RESULTS.md").write_text(markdown(json.loads((results_dir / "results.json").read_text())))
        print(f"written: {results_dir / 'RESULTS.md'}")
        return 0
    previous = {}
    if (args.only_3d or args.only_2d) and (results_dir / "results.json").exists():
        previous = json.loads((results_dir / "results.json").read_text())
    if args.only_3d and previous.get("machine"):  # the 2D part as measured before
        results = {k: previous[k] for k in ("machine", "load_start", "load_end", "repeats", "cases", "scaling",
                                            "ratio_lines", "gmsh_version") if k in previous}
        results["ratio_lines"] = [l for l in results.get("ratio_lines", []) if not l.startswith("3D ")]
    else:
        results = {"machine": machine("bench"), "load_start": loadavg(), "repeats": args.repeats, "cases": []}
    if args.only_2d:
        results.update({k: previous[k] for k in ("machine_3d", "load_start_3d", "load_end_3d", "cases_3d", "scaling_3d")
                        if k in previous})
    for name, input_file, normals_flags, initial_flags in CASES:
        if args.only_3d:
            break
        if args.cases and name not in args.cases:
            continue
        print(f"{name}: blmesh", flush=True)
        blmesh, files = fastest([run_blmesh(name, input_file, normals_flags, initial_flags, work / name)
                                 for _ in range(args.repeats)], lambda r: r["seconds_total"])
        case = {"name": name, "input": input_file, "blmesh": blmesh}
        layers = blmesh.get("layers")
        if layers is None and files["initial"].exists():
            layers = read_parameter(files["initial"], "layers")
        if files["normals"].exists() and layers:
            print(f"{name}: gmsh", flush=True)
            case["gmsh"] = fastest([(run_gmsh(args.python, files["normals"], layers, work / name, args.gmsh_timeout),)
                                    for _ in range(args.repeats)], lambda r: r["seconds_mesher"])[0]
            results.setdefault("gmsh_version", case["gmsh"].get("gmsh_version"))
        else:
            case["gmsh"] = {"status": "not run (no walls from bl-normals)", "process": {"seconds": None, "peak_mib": None}}
        g = case["gmsh"]
        if g.get("status") == "failed" and layers:
            print(f"{name}: gmsh failed with {int(layers)} layers; searching the largest count it meshes", flush=True)
            n, reduced = largest_gmsh_layers(args.python, files["normals"], layers, work / name, args.gmsh_timeout)
            case["gmsh_reduced"] = {"layers": n, **(reduced or {"status": "failed at every layer count"})}
        if blmesh["status"] == "ok" and g.get("status") == "ok" and g["seconds_mesher"] > 0:
            case["time_ratio"] = blmesh["seconds_total"] / g["seconds_mesher"]
            if g.get("cpu_seconds_mesher"):
                case["cpu_ratio"] = blmesh["cpu_seconds_total"] / g["cpu_seconds_mesher"]
        results["cases"].append(case)
    if not args.no_scaling and not args.only_3d and (not args.cases or SCALING_CASE[0] in args.cases):
        print("scaling study", flush=True)
        results["scaling"] = scaling_study(work, args.repeats)
    if not args.only_3d or "load_end" not in results:
        results["load_end"] = loadavg()
    names_3d = [c[0] for c in bench_3d.CASES_3D]
    if not args.only_2d and (not args.cases or any(n in names_3d for n in args.cases)):
        results.update(bench_3d.run(args, args.python, work))

    lines = []
    for c in results["cases"]:
        b, g = c["blmesh"], c["gmsh"]
        bq, gq = b.get("quality") or {}, g.get("quality") or {}
        t = f"{c['time_ratio']:.2f}" if c.get("time_ratio") else f"– (Gmsh {g.get('status')})"
        if c.get("cpu_ratio"):
            t += f" (CPU time {c['cpu_ratio']:.2f})"
        it = b.get("iteration") or {}
        r = it.get("ratio_to_factorization_solve")
        lines.append(f"{c['name']}: blmesh/Gmsh total time {t}; blmesh iteration/(factorisation+solve) "
                     f"{r:.2f}" if r else f"{c['name']}: blmesh {b['status']}")
        lines[-1] += f"; inverted blmesh {bq.get('inverted', '–')}, Gmsh {gq.get('inverted', '–')}"
        red = c.get("gmsh_reduced")
        if red and red.get("status") == "ok" and b["status"] == "ok":
            lines[-1] += (f"; Gmsh's largest layer count (bisection): N = {red['layers']} of {int(b['layers'])} layers: blmesh/Gmsh(N = "
                          f"{red['layers']}) time {b['seconds_total'] / red['seconds_mesher']:.2f}, Gmsh inverted "
                          f"{(red.get('quality') or {}).get('inverted', '–')}")
    if results.get("scaling"):
        e = results["scaling"]["exponents_vs_layer_cells"]
        lines.append(f"scaling ({results['scaling']['case']}): time per iteration ∝ cells^{fmt(e.get('seconds_per_iteration'), 2)}, "
                     f"iterations ∝ cells^{fmt(e.get('iterations'), 2)}")
    if args.only_3d:
        lines = results.get("ratio_lines", [])
    if results.get("cases_3d"):
        lines += bench_3d.ratio_lines(results)
    results["ratio_lines"] = lines

    (results_dir / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    (results_dir / "machine.json").write_text(json.dumps(
        {**results["machine"], "load_start": results["load_start"], "load_end": results["load_end"],
         **({"3d": {**results["machine_3d"], "load_start": results["load_start_3d"], "load_end": results["load_end_3d"]}}
            if results.get("machine_3d") else {})}, indent=1) + "\n")
    (results_dir / "RESULTS.md").write_text(markdown(results))
    print("\n".join(lines))
    print(f"written: {results_dir / 'RESULTS.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
