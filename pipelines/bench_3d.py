"""The 3D part of blmesh's benchmark (run through `pipelines/bench --3d`, or with the 2D part by default).

For box, ushape and spot (pipelines/Makefile's 3D parameters: first height 1e-3 × the bounding-box
diagonal and 20 layers, the U-shape 1e-5 × its diagonal and 45 layers, growth 1.15) it runs blmesh's
seven stages as separate processes (bench_driver.run_blmesh: wall time and peak resident memory of
each from /usr/bin/time), Gmsh 4.15 on the same wall triangles and far field (pipelines/bench_gmsh_3d.py:
`geo.extrudeBoundaryLayer` + tet fill, and `Plugin(BoundaryLayer)`), scores every mesh with
`bl-quality --json`, and runs a size study: spot refined 1× and 4× (every triangle split into 4 at
its edge midpoints, nothing projected), blmesh's time and memory per stage, with bl-iterate capped
at a fixed iteration count so that both sizes do the same work (the per-iteration cost is what
scales). Results go into results.json ("cases_3d", "scaling_3d") and RESULTS.md's 3D section.
"""

import json
import time
from pathlib import Path

import bench_driver as bd

DATA_3D = bd.ROOT / "tests" / "data" / "3d"

# name, input, bl-initial flags (pipelines/Makefile's box_FLAGS, ushape_FLAGS, spot_FLAGS), bounds
# (wall seconds, peak MiB) of the whole blmesh run.
CASES_3D = [
    ("box", "box.gltf", ["--first-height", "1.732e-3", "--layers", "20"], (120, None)),
    ("ushape", "ushape.stl", ["--first-height", "1.428e-4", "--layers", "45"], (600, 8 * 1024)),
    ("spot", "spot.obj", ["--first-height", "2.588e-3", "--layers", "20"], (120, None)),
]
# Gmsh's extrusion also at these layer counts (the U-shape at 20 layers was measured before).
GMSH_EXTRA_LAYERS = {"ushape": [20]}
SCALING_CASE_3D = "spot"
SCALING_FACTORS_3D = [1, 4]


def first_height(flags):
    return float(flags[flags.index("--first-height") + 1])


def layers_of(flags):
    return int(flags[flags.index("--layers") + 1])


def run_gmsh_3d(python, normals_vtu, layers, height, work, timeout, method="extrude", tag=None):
    tag = tag or f"gmsh_{method}_{layers}"
    out, report = work / f"{tag}.vtu", work / f"{tag}.json"
    for stale in (out, report):
        stale.unlink(missing_ok=True)
    r = bd.run_stage([python, bd.ROOT / "pipelines" / "bench_gmsh_3d.py", normals_vtu, out, "--layers", int(layers),
                      "--first-height", height, "--growth", bd.GROWTH, "--method", method, "--json", report],
                     timeout=timeout)
    result = {"process": r, "method": method, "layers": int(layers)}
    if report.exists():
        result.update(json.load(open(report)))
    else:
        result["status"] = "failed"
        if r["timed_out"]:
            result["error"] = "timed out"
        elif r["exit_code"] < 0 or r["exit_code"] > 128:
            # /usr/bin/time reports a signal as 128 + n
            sig = -r["exit_code"] if r["exit_code"] < 0 else r["exit_code"] - 128
            result["error"] = f"Gmsh crashed (signal {sig}{', SIGSEGV' if sig == 11 else ''})"
        else:
            result["error"] = " ".join(r["stderr_tail"]) or f"exit {r['exit_code']}"
    s = result.get("seconds", {})
    result["seconds_mesher"] = s.get("geometry", 0.0) + s.get("mesh", 0.0) if s else None  # None: it crashed
    result["cpu_seconds_mesher"] = s.get("cpu_geometry_mesh")
    if result.get("status") == "ok":
        result["quality"] = bd.quality(out, work / f"{tag}_quality.json")
    return result


def refine_obj(src, dst, levels):
    """Every triangle of an OBJ split into 4 at its edge midpoints, `levels` times (shared edges share
    their midpoint, so the surface stays closed); texture and normal indices are dropped."""
    vertices, faces = [], []
    for line in open(src):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append(tuple(float(x) for x in parts[1:4]))
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            faces += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    for _ in range(levels):
        mid = {}

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                mid[key] = len(vertices)
                vertices.append(tuple(0.5 * (x + y) for x, y in zip(vertices[a], vertices[b])))
            return mid[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            refined += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        faces = refined
    with open(dst, "w") as f:
        f.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices))
        f.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))
    return len(faces)


def iterations_reached(stage):
    """The last 'iteration N' bl-iterate printed before failing (it writes no log then)."""
    n = None
    for line in stage.get("stderr_tail", []):
        words = line.split()
        if "iteration" in words:
            try:
                n = int(words[words.index("iteration") + 1])
            except (IndexError, ValueError):
                pass
    return n


def run_cases(args, python, work):
    cases = []
    for name, input_file, flags, bounds in CASES_3D:
        if args.cases and name not in args.cases:
            continue
        print(f"3D {name}: blmesh", flush=True)
        runs = [bd.run_blmesh(name, input_file, [], flags, work / "3d" / name, data=DATA_3D,
                              initial_base=("--growth", bd.GROWTH), quiet_iterate=False)
                for _ in range(args.repeats_3d)]
        blmesh, files = bd.fastest(runs, lambda r: r["seconds_total"])
        if "iterate" in blmesh["stages"] and blmesh["stages"]["iterate"]["exit_code"] != 0:
            blmesh["iterations_before_failure"] = iterations_reached(blmesh["stages"]["iterate"])
        if blmesh["status"] != "ok":  # the error line, not the progress lines before it
            failed = list(blmesh["stages"].values())[-1]
            blmesh["error"] = (failed["stderr_tail"] or [f"exit {failed['exit_code']}"])[-1]
        case = {"name": name, "input": input_file, "flags": flags, "layers": layers_of(flags),
                "first_height": first_height(flags), "bounds": {"seconds": bounds[0], "peak_mib": bounds[1]},
                "blmesh": blmesh, "gmsh": []}
        if files["normals"].exists():
            runs = [("extrude", case["layers"]), ("plugin", case["layers"])]
            runs += [("extrude", n) for n in GMSH_EXTRA_LAYERS.get(name, [])]
            for method, n in runs:
                print(f"3D {name}: gmsh {method}, {n} layers", flush=True)
                g = run_gmsh_3d(python, files["normals"], n, case["first_height"], work / "3d" / name,
                                args.gmsh_timeout, method)
                case["gmsh"].append(g)
        cases.append(case)
    return cases


def scaling(args, work):
    name, input_file, flags, _ = next(c for c in CASES_3D if c[0] == SCALING_CASE_3D)
    base = work / "3d" / "scaling"
    base.mkdir(parents=True, exist_ok=True)
    rows, started = [], time.perf_counter()
    iterate_flags = ["--max-iterations", str(args.scaling_3d_iterations)]
    for factor in SCALING_FACTORS_3D:
        levels = {1: 0, 4: 1, 16: 2}[factor]
        obj = base / f"{name}_{factor}x.obj"
        facets = refine_obj(DATA_3D / input_file, obj, levels)
        print(f"3D scaling {name} {factor}x ({facets} triangles)", flush=True)
        result, files = bd.run_blmesh(name, obj, [], flags, base / f"{factor}x", data=base,
                                      initial_base=("--growth", bd.GROWTH), iterate_flags=iterate_flags,
                                      quiet_iterate=False)
        error = None
        if result["status"] != "ok":
            failed = list(result["stages"].values())[-1]
            error = (failed["stderr_tail"] or [f"exit {failed['exit_code']}"])[-1]
        row = {"factor": factor, "input_triangles": facets, "status": result["status"], "error": error, "seconds_total": result["seconds_total"],
               "cpu_seconds_total": result["cpu_seconds_total"], "peak_mib": result["peak_mib"],
               "stages": {s: {k: r[k] for k in ("seconds", "cpu_seconds", "peak_mib", "exit_code")}
                          for s, r in result["stages"].items()}}
        it = result.get("iteration")
        if it:
            row["iterations"] = it["iterations"]
            row["seconds_per_iteration"] = it["sum"]["total"] / it["iterations"]
            row["iteration_sum"] = it["sum"]
        q = result.get("quality") or {}
        row["inverted"] = q.get("inverted")
        row["cells"] = q.get("cells")
        rows.append(row)
    ratio = {}
    if len(rows) == 2:
        a, b = rows
        ratio["input_triangles"] = b["input_triangles"] / a["input_triangles"]
        for s in bd.STAGES:
            if s in a["stages"] and s in b["stages"] and a["stages"][s]["seconds"] > 0:
                ratio[f"seconds_{s}"] = b["stages"][s]["seconds"] / a["stages"][s]["seconds"]
                if a["stages"][s]["peak_mib"] and b["stages"][s]["peak_mib"]:
                    ratio[f"peak_mib_{s}"] = b["stages"][s]["peak_mib"] / a["stages"][s]["peak_mib"]
        ratio["seconds_total"] = b["seconds_total"] / a["seconds_total"] if a["seconds_total"] else None
        ratio["peak_mib"] = b["peak_mib"] / a["peak_mib"] if a["peak_mib"] else None
        if a.get("seconds_per_iteration") and b.get("seconds_per_iteration"):
            ratio["seconds_per_iteration"] = b["seconds_per_iteration"] / a["seconds_per_iteration"]
    return {"case": name, "flags": flags, "iterate_flags": iterate_flags, "rows": rows, "ratio": ratio,
            "seconds": time.perf_counter() - started}


def run(args, python, work):
    out = {"machine_3d": bd.machine("bench-3d"), "load_start_3d": bd.loadavg()}
    out["cases_3d"] = run_cases(args, python, work)
    if not args.no_scaling and (not args.cases or SCALING_CASE_3D in args.cases):
        out["scaling_3d"] = scaling(args, work)
    out["load_end_3d"] = bd.loadavg()
    return out


def _gmsh_label(g):
    return f"Gmsh {g['method']}" + (f", N = {g['layers']}" if g.get("method") == "extrude" else "")


def _status(r):
    if r.get("status") == "ok":
        return "ok"
    error = r.get("error") or ""
    if ".vtu: " in error:  # "bl-STAGE: /path/to/FILE.vtu: message": the message
        error = error.rsplit(".vtu: ", 1)[1]
    return f"{r.get('status')}: {error}"[:120].replace("|", "/")


def markdown(results):
    fmt = bd.fmt
    m = results["machine_3d"]
    out = ["## 3D: blmesh against Gmsh", "",
           f"Measured {m['date_utc']} at git commit `{m['git_commit']}`{' (with uncommitted changes)' if m['git_dirty'] else ''}; "
           f"load average at start {' / '.join(results['load_start_3d'])}, at end {' / '.join(results['load_end_3d'])} "
           "(2 cores shared with other engineers' builds and runs: wall times are noisy, CPU times less so). "
           "One run per measurement.", "",
           "Parameters of pipelines/Makefile: growth 1.15; box and spot first height 1e-3 × the bounding-box diagonal and "
           "20 layers, the U-shape 1e-5 × its diagonal (1.428e-4) and 45 layers. Gmsh (pipelines/bench_gmsh_3d.py) starts "
           "from blmesh's bl-normals output: the real wall facets (copies merged) and the far-field cube as two discrete "
           "surfaces that Gmsh keeps as they are; `extrude` = `geo.extrudeBoundaryLayer` along Gmsh's mesh normals (one "
           "prism per layer, cumulative heights A Σ G^j) then tets between its top and the far field; `plugin` = tets "
           "first, then `Plugin(BoundaryLayer)` on the wall (Thickness = the ideal total height, Size = A). Both meshes "
           "are scored by `bl-quality --json` (Gmsh's converted to the blmesh data model: layer prisms found by walking "
           "out from each wall facet through the prisms stacked on it). When Gmsh's tet fill fails, the prisms it made "
           "are still scored (fill \"failed\"). `Plugin(BoundaryLayer)` in 3D: it adds one node per wall node inside "
           "the volume, reconnects the tets to them, its Winslow untangler fails (Alglib LBFGS: NaN) and it leaves the "
           "wall triangles collapsed at (0, 0, 0): no prism; the tets are scored as they are.", ""]
    out += ["### Quality (same metric code for both)", "",
            "| case | mesher | status | fill | cells (wedge / hex / pyramid / tet) | inverted (sub-tet rules) | "
            "layers per facet min / mean (of N) | facets short of N | first height / A (median) | total height / ideal "
            "min / median | wedge skew max / p99 | tet skew max ; min dihedral (°) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in results["cases_3d"]:
        for label, r in [("blmesh", c["blmesh"])] + [(_gmsh_label(g), g) for g in c["gmsh"]]:
            q = r.get("quality") or {}
            types = q.get("cells_by_type") or {}
            fill = ("ok" if r.get("status") == "ok" else "–") if label == "blmesh" else \
                ("ok" if r.get("fill_ok") else ("failed" if r.get("status") == "ok" else "–"))
            inverted = fmt(q.get("inverted"))
            neg = r.get("gmsh_negative_jacobians")
            if label != "blmesh" and neg:
                inverted += " (Gmsh minSJ ≤ 0: " + ", ".join(f"{k} {v}" for k, v in neg.items()) + ")"
            status = _status(r)
            if label != "blmesh" and r.get("status") == "ok" and r.get("error"):
                status = f"ok (Gmsh: {r['error'][:80]})".replace("|", "/")
            if label != "blmesh" and r.get("status") == "ok" and r.get("prisms") == 0:
                status = "ok: no prism made"
                if r.get("plugin_nodes_added") is not None:
                    status += (f" (added {r['plugin_nodes_added']} nodes, moved {r['plugin_wall_nodes_moved']} "
                               f"of the {r.get('wall_nodes', '?')} wall nodes)")
            if label == "blmesh" and r.get("iterations_before_failure"):
                status += f" (after iteration {r['iterations_before_failure']})"
            cells = " / ".join(fmt(types.get(t, 0)) for t in ("wedge", "hexahedron", "pyramid", "tetra")) if types else "–"
            out.append(
                f"| {c['name']} | {label} | {status} | {fill} | {cells} | {inverted} | "
                f"{fmt(q.get('layers_min'))} / {fmt(q.get('layers_mean'), 2)} (of {fmt(q.get('layers_requested'))}) | "
                f"{fmt(q.get('segments_short'))} | {fmt(q.get('first_height_ratio_median'))} | "
                f"{fmt(q.get('height_ratio_min'))} / {fmt(q.get('height_ratio_median'))} | "
                f"{fmt(q.get('wedge_skew_max'))} / {fmt(q.get('wedge_skew_p99'))} | "
                f"{fmt(q.get('tetra_skew_max'))} ; {fmt(q.get('tet_dihedral_min'), 2)} |")
    out += ["", "\"layers per facet\": regular layer cells per real wall facet (blmesh's ridge strips and corner fans, "
            "which Gmsh does not have, are counted apart by bl-quality and not shown). Skewness is bl-quality's "
            "(equiangle for wedges). Gmsh's own count of elements with minimal scaled Jacobian ≤ 0 is a cross-check of "
            "the sub-tet rules.", ""]

    out += ["### Wall time and memory", "",
            "| case | " + " | ".join(bd.STAGES) + " | blmesh total (s) | blmesh CPU (s) | peak MiB (largest stage) | bound "
            "(s ; MiB) | within | Gmsh run | Gmsh geometry + mesh (s) | Gmsh CPU (s) | Gmsh process (s) | Gmsh peak MiB |",
            "|---|" + "---|" * len(bd.STAGES) + "---|---|---|---|---|---|---|---|---|---|"]
    for c in results["cases_3d"]:
        b = c["blmesh"]
        stages = [fmt(b["stages"][s]["seconds"], 2) if s in b["stages"] else "–" for s in bd.STAGES]
        bound_s, bound_m = c["bounds"]["seconds"], c["bounds"]["peak_mib"]
        within = b["status"] == "ok" and b["seconds_total"] <= bound_s and (bound_m is None or b["peak_mib"] <= bound_m)
        within_text = "yes" if within else ("no" if b["status"] == "ok" else f"no ({b['status']})")
        for k, g in enumerate(c["gmsh"] or [{}]):
            head = (f"| {c['name']} | " + " | ".join(stages) + f" | {fmt(b['seconds_total'], 1)} | "
                    f"{fmt(b['cpu_seconds_total'], 1)} | {fmt(b['peak_mib'], 0)} | {bound_s} ; {bound_m or '–'} | {within_text} |") \
                if k == 0 else ("| |" + " |" * len(bd.STAGES) + " | | | | |")
            p = g.get("process") or {}
            mesher = g.get("seconds_mesher") if g.get("seconds") else None
            out.append(head + f" {_gmsh_label(g) if g else '–'} | {fmt(mesher, 2)} | "
                       f"{fmt(g.get('cpu_seconds_mesher'), 2)} | {fmt(p.get('seconds'), 2)} | {fmt(p.get('peak_mib'), 0)} |")
    out += ["", "Stage times are whole processes (start-up and the intermediate .vtu files included). Bounds: "
            "box and spot ≤ 2 minutes, the U-shape ≤ 10 minutes and ≤ 8 GiB, for the whole blmesh run. \"Gmsh geometry + "
            "mesh\" is measured inside its process (Python start-up, reading bl-normals' file and the conversion for "
            "scoring excluded); its peak memory is the whole Python process's.", ""]

    out += ["### bl-iterate per-iteration split (median ms per iteration)", "",
            "| case | solver | iterations | local | assembly | preconditioner | CG (median CG iterations) | "
            "factorization + solve | line search | driver | total | Σ total / Σ linear solve |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in results["cases_3d"]:
        b = c["blmesh"]
        it = b.get("iteration")
        if not it:
            reached = b.get("iterations_before_failure")
            out.append(f"| {c['name']} | – | {'failed after ' + str(reached) if reached else '–'} |" + " – |" * 9)
            continue
        med = it["median"]
        ms = lambda p: fmt(1000 * med[p], 1)
        out.append(f"| {c['name']} | {'/'.join(it['linear_solver'])} | {it['iterations']} | {ms('local')} | "
                   f"{ms('assembly')} | {ms('preconditioner')} | {ms('cg')} ({fmt(it['cg_iterations']['median'], 0)}) | "
                   f"{fmt(1000 * (med['factorization'] + med['solve']), 1)} | {ms('line_search')} | {ms('driver')} | "
                   f"{ms('total')} | {fmt(it['ratio_to_factorization_solve'], 2)} |")
    out += ["", "From bl-iterate --log's CSV. \"linear solve\" = factorisation + solve (direct) or preconditioner + CG "
            "(PCG). A failed bl-iterate writes no log: then only the iteration it reached is known.", ""]

    s = results.get("scaling_3d")
    if s:
        out += [f"### Size study: {s['case']} refined 1× and 4× (every triangle split into 4, nothing projected; "
                f"{' '.join(s['flags'])}; bl-iterate {' '.join(s['iterate_flags'])})", "",
                "| factor | input triangles | status | " + " | ".join(f"{st} s (MiB)" for st in bd.STAGES) +
                " | total s | CPU s | peak MiB | bl-iterate s / iteration | inverted |",
                "|---|---|---|" + "---|" * len(bd.STAGES) + "---|---|---|---|---|"]
        for r in s["rows"]:
            st = [f"{fmt(r['stages'][x]['seconds'], 1)} ({fmt(r['stages'][x]['peak_mib'], 0)})" if x in r["stages"] else "–"
                  for x in bd.STAGES]
            out.append(f"| {r['factor']}× | {r['input_triangles']} | {_status(r)} | " + " | ".join(st) +
                       f" | {fmt(r['seconds_total'], 1)} | {fmt(r['cpu_seconds_total'], 1)} | {fmt(r['peak_mib'], 0)} | "
                       f"{fmt(r.get('seconds_per_iteration'), 2)} | {fmt(r.get('inverted'))} |")
        ra = s["ratio"]
        if ra:
            st = [f"{fmt(ra.get('seconds_' + x), 2)} ({fmt(ra.get('peak_mib_' + x), 2)})" for x in bd.STAGES]
            out.append(f"| 4×/1× | {fmt(ra.get('input_triangles'), 1)} | | " + " | ".join(st) +
                       f" | {fmt(ra.get('seconds_total'), 2)} | | {fmt(ra.get('peak_mib'), 2)} | "
                       f"{fmt(ra.get('seconds_per_iteration'), 2)} | |")
        out += ["", "Each cell: the stage's wall seconds (its peak resident MiB). bl-iterate stops after a fixed "
                "number of iterations at both sizes (a size benchmark: the per-iteration cost is what scales; the "
                "iteration count to convergence is in the case table above). O(n log n) would give a ratio of about 4.", ""]
    return out


def ratio_lines(results):
    lines = []
    for c in results["cases_3d"]:
        b = c["blmesh"]
        bq = b.get("quality") or {}
        text = f"3D {c['name']}: blmesh {b['status']}"
        if b["status"] == "ok":
            text += f" in {b['seconds_total']:.1f} s, peak {b['peak_mib']:.0f} MiB, inverted {bq.get('inverted')}"
        for g in c["gmsh"]:
            gq = g.get("quality") or {}
            text += (f"; {_gmsh_label(g)}: {g.get('status')}" + (f", fill {'ok' if g.get('fill_ok') else 'failed'}"
                     if g.get("status") == "ok" else "") + f", inverted {gq.get('inverted', '–')}, "
                     f"layer cells {g.get('layer_cells', '–')}")
            if b["status"] == "ok" and g.get("status") == "ok" and g.get("seconds_mesher"):
                text += f", blmesh/Gmsh time {b['seconds_total'] / g['seconds_mesher']:.1f}"
        lines.append(text)
    s = results.get("scaling_3d")
    if s and s["ratio"]:
        lines.append(f"3D size study ({s['case']} 4×/1×): total time {bd.fmt(s['ratio'].get('seconds_total'), 2)}, "
                     f"peak memory {bd.fmt(s['ratio'].get('peak_mib'), 2)}, bl-iterate per iteration "
                     f"{bd.fmt(s['ratio'].get('seconds_per_iteration'), 2)}")
    return lines
