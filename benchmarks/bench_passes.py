"""What each render pass for the compositor costs an F12, on bench_samples.py's user-like scene.

    .venv/bin/python benchmarks/bench_passes.py [--size 960x540] [--repeats 3] [--samples 1,8] [--out DIR]

The scene is bench_samples.py's (a 63k-triangle Cel Suzanne with a hull outline on a lit floor, three
suns, one shadowed, and a spot; imported, not copied). Each row is an F12 (`bpy.ops.render.render`,
write_still off, wall clock) with the view layer asking for no pass (the baseline), one pass alone,
one or four light groups, or every pass at once; after one warm-up each, the rows run interleaved
round by round (so that the machine's load shifts hit all alike), median and spread (min-max) of
--repeats rounds. Beside the F12 time: the renderer's own GPU pass time for the passes
(stats["ms"] of render_pass_* and samples_resolve), and what blender/engine.py adds after the
renderer: the read-back of Combined and of every pass (`read_pixels`) and the Render Result write
(`_write_result`: begin_result, foreach_set per pass, end_result), timed by wrapping those two in
this process (the code that runs is the engine's own). A pass the view layer asks for that the
frame's stats["render_passes"] lacks is listed "not made". Like with like: Workbench's F12 of the
same scene at the same sample count (*Render* anti-aliasing, `scene.display.render_aa`: Off for 1
sample) without and with its one render pass, Depth, interleaved in the same rounds. Prints a table
per sample count and the Workbench comparison, and writes DIR/bench_passes.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_samples import build_scene, f12_ms  # noqa: E402  (imports bpy, puts the repository on sys.path)

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.blender import engine as engine_module  # noqa: E402

# Blender's flags on the view layer (scene/render_passes.py MADE) and ours on view_layer.shaderdemo.
BLENDER_PASSES = (("Depth", "use_pass_z"), ("Mist", "use_pass_mist"), ("Normal", "use_pass_normal"),
                  ("Position", "use_pass_position"), ("IndexOB", "use_pass_object_index"),
                  ("IndexMA", "use_pass_material_index"), ("Shadow", "use_pass_shadow"), ("Emit", "use_pass_emit"),
                  ("Env", "use_pass_environment"))
OUR_PASSES = (("Cel Band", "use_pass_cel_band"), ("Outline", "use_pass_outline"), ("Pre-Blur", "use_pass_pre_blur"))
SHADOW_FACTORS = "use_pass_shadow_factors"
GROUPS = (("key", "Key"), ("fill", "Fill"), ("rim", "Rim"), ("spot", "Spot"))  # group, its light


def rows_asked() -> list[tuple[str, dict]]:
    """(label, what the view layer asks): flags (Blender's), ours, shadow factors, light groups."""
    rows = [("no passes (baseline)", {})]
    rows += [(name, {"flags": [flag]}) for name, flag in BLENDER_PASSES]
    rows += [(name, {"ours": [flag]}) for name, flag in OUR_PASSES]
    rows += [("Shadow factors", {"shadow_factors": True}), ("1 light group", {"groups": 1}),
             ("4 light groups", {"groups": 4})]
    rows.append(("all passes", {"flags": [f for _, f in BLENDER_PASSES], "ours": [f for _, f in OUR_PASSES],
                                "shadow_factors": True, "groups": 4}))
    return rows


def expected_names(asked: dict, shadowed_lights) -> set:
    names = {name for name, flag in BLENDER_PASSES if flag in asked.get("flags", ())}
    names |= {name for name, flag in OUR_PASSES if flag in asked.get("ours", ())}
    if asked.get("shadow_factors"):
        names |= {f"Shadow_{light}" for light in shadowed_lights}
    names |= {f"Combined_{group}" for group, _ in GROUPS[:asked.get("groups", 0)]}
    return names


def ask(scene, asked: dict) -> None:
    """Set the view layer to ask exactly `asked` (everything else off, no light group)."""
    layer = scene.view_layers[0]
    ours = layer.shaderdemo
    for _, flag in BLENDER_PASSES:
        setattr(layer, flag, flag in asked.get("flags", ()))
    for _, flag in OUR_PASSES:
        if hasattr(ours, flag):
            setattr(ours, flag, flag in asked.get("ours", ()))
    ours.use_pass_shadow_factors = bool(asked.get("shadow_factors"))
    while len(layer.lightgroups):
        layer.lightgroups.remove(layer.lightgroups[0])
    for group, _ in GROUPS[:asked.get("groups", 0)]:
        layer.lightgroups.add(name=group)


class EngineTimes:
    """ms spent in blender/engine.py's read_pixels (Combined's and the passes' read-back) and
    _write_result (the Render Result write) during one F12: the engine's own functions, wrapped."""

    def __init__(self) -> None:
        self.read_ms = self.write_ms = 0.0
        self._read, self._write = engine_module.read_pixels, engine_module.ShaderDemoRenderEngine._write_result

    def __enter__(self):
        def read_pixels(texture):
            start = time.perf_counter()
            try:
                return self._read(texture)
            finally:
                self.read_ms += (time.perf_counter() - start) * 1000.0

        def write_result(engine, *args, **kwargs):
            start = time.perf_counter()
            try:
                return self._write(engine, *args, **kwargs)
            finally:
                self.write_ms += (time.perf_counter() - start) * 1000.0

        engine_module.read_pixels = read_pixels
        engine_module.ShaderDemoRenderEngine._write_result = write_result
        return self

    def __exit__(self, *exc) -> None:
        engine_module.read_pixels = self._read
        engine_module.ShaderDemoRenderEngine._write_result = self._write


WORKBENCH_ROWS = (("Workbench, no passes", {}), ("Workbench, Depth", {"flags": ["use_pass_z"]}))


def workbench_f12(scene, samples: int) -> dict:
    """One timed Workbench F12 at `samples` (Render AA; 1 sample: Off), back to our engine after."""
    try:
        return {"f12_ms": f12_ms(scene, "BLENDER_WORKBENCH", "OFF" if samples == 1 else str(samples))}
    finally:
        scene.render.engine = "SHADERDEMO"


def one_f12(scene, samples: int) -> dict:
    """One timed F12; {"error": message} when the render failed (the row is then listed as failed)."""
    with EngineTimes() as times:
        try:
            ms = f12_ms(scene, "SHADERDEMO", samples)
        except RuntimeError as error:  # the operator's error: the engine reported a failed render
            message = str(error).strip().splitlines()[-1].replace("Error: Shader Demo failed: ", "")
            return {"error": message.replace(" (details on the console)", "")}
    stats = sd.last_frame_stats()
    pass_ms = {name: value for name, value in stats["ms"].items()
               if name.startswith("render_pass_") or name == "samples_resolve"}
    runs = {name: stats["pass_runs"].get(name, 1) for name in pass_ms if name.startswith("render_pass_")}
    return {"f12_ms": ms, "total_ms": stats["total_ms"], "read_ms": times.read_ms, "write_ms": times.write_ms,
            "pass_ms": pass_ms, "pass_runs": runs, "made": list(stats["render_passes"]),
            "pass_targets": sorted(t["name"] for t in stats["textures"] if "pass" in t["name"])}


def summarise(label: str, asked: dict, runs: list[dict], shadowed) -> dict:
    failed = next((r["error"] for r in runs if "error" in r), None)
    if failed:
        return {"pass": label, "failed": failed}
    f12 = [r["f12_ms"] for r in runs]
    last = runs[-1]
    missing = sorted(expected_names(asked, shadowed) - set(last["made"]))
    names = set().union(*(r["pass_ms"] for r in runs))
    return {"pass": label, "median_ms": statistics.median(f12), "min_ms": min(f12), "max_ms": max(f12), "runs_ms": f12,
            "renderer_total_ms": statistics.median(r["total_ms"] for r in runs),
            "pass_ms": {n: statistics.median(r["pass_ms"].get(n, 0.0) for r in runs) for n in sorted(names)},
            "pass_runs": last["pass_runs"], "read_ms": statistics.median(r["read_ms"] for r in runs),
            "write_ms": statistics.median(r["write_ms"] for r in runs),
            "outside_renderer_ms": statistics.median(r["f12_ms"] - r["total_ms"] for r in runs),
            "made": last["made"], "not_made": missing, "pass_targets": last["pass_targets"]}


def print_table(rows: list[dict], samples: int, width: int, height: int, repeats: int, load: str) -> None:
    base = rows[0]
    print(f"\nF12 at {width}x{height}, {samples} sample{'s' if samples > 1 else ''}, median of {repeats} interleaved "
          f"(spread min-max); load average {load}")
    print("| pass | F12 ms | spread | extra ms | GPU pass ms (runs) | resolve ms | read-back ms "
          "| Render Result write ms |")
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        if "failed" in row:
            print(f"| {row['pass']} (failed: {row['failed']}) | | | | | | | |")
            continue
        gpu_ms = sum(v for n, v in row["pass_ms"].items() if n.startswith("render_pass_"))
        runs = "+".join(str(n) for n in row["pass_runs"].values())
        extra = "" if row is base else f"{row['median_ms'] - base['median_ms']:+.0f}"
        note = f" (not made: {', '.join(row['not_made'])})" if row["not_made"] else ""
        gpu, resolve = f"{gpu_ms:.0f} ({runs})" if runs else "0", row["pass_ms"].get("samples_resolve", 0.0)
        print(f"| {row['pass']}{note} | {row['median_ms']:.0f} | {row['min_ms']:.0f}-{row['max_ms']:.0f} | {extra} | "
              f"{gpu} | {resolve:.0f} | {row['read_ms']:.0f} | {row['write_ms']:.0f} |")


def print_workbench(rows: list[dict], workbench: dict, samples: int) -> None:
    """Depth, the one pass both engines make, at equal samples: each engine's extra ms over its own F12."""
    ours = {row["pass"]: row["median_ms"] for row in rows if "median_ms" in row}
    base, depth = (statistics.median(workbench[label]) for label, _ in WORKBENCH_ROWS)
    print(f"\nDepth at {samples} sample{'s' if samples > 1 else ''}, both engines (median ms)")
    print("| engine | F12, no passes | F12, Depth | Depth's extra ms |")
    print("|---|---|---|---|")
    print(f"| Workbench | {base:.0f} | {depth:.0f} | {depth - base:+.0f} |")
    print(f"| Shader Demo | {ours['no passes (baseline)']:.0f} | {ours['Depth']:.0f} | "
          f"{ours['Depth'] - ours['no passes (baseline)']:+.0f} |")


def commit() -> str:
    """The repository's commit the numbers are of ('' outside a git checkout)."""
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except OSError:
        return ""


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--samples", default="1,8")
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    sd.register()
    sd.blender.gpu_context.ensure()
    import bpy
    import gpu

    scene = build_scene(width, height)
    for group, light in GROUPS:
        bpy.data.objects[light].lightgroup = group
    monkey = bpy.data.objects["Suzanne"]
    monkey.pass_index, monkey.active_material.pass_index = 1, 2
    shadowed = sorted(ob.name for ob in scene.objects if ob.type == "LIGHT" and ob.data.use_shadow)
    asked_rows = rows_asked()
    loads = [os.getloadavg()]
    results, workbench_results = {}, {}
    for samples in (int(s) for s in args.samples.split(",")):
        runs = {label: [] for label, _ in asked_rows}
        workbench = {label: [] for label, _ in WORKBENCH_ROWS}
        for _, asked in WORKBENCH_ROWS:  # warm-up
            ask(scene, asked)
            workbench_f12(scene, samples)
        for label, asked in asked_rows:  # warm-up: each configuration's shaders and targets
            ask(scene, asked)
            warm = one_f12(scene, samples)
            if "error" in warm:
                runs[label].append(warm)
                print(f"  {samples} x {label:24} failed: {warm['error']}", flush=True)
        for _ in range(args.repeats):
            for label, asked in asked_rows:
                if runs[label] and "error" in runs[label][0]:
                    continue
                ask(scene, asked)
                runs[label].append(one_f12(scene, samples))
                print(f"  {samples} x {label:24} {runs[label][-1].get('f12_ms', float('nan')):8.1f} ms", flush=True)
            for label, asked in WORKBENCH_ROWS:
                ask(scene, asked)
                workbench[label].append(workbench_f12(scene, samples)["f12_ms"])
                print(f"  {samples} x {label:24} {workbench[label][-1]:8.1f} ms", flush=True)
        loads.append(os.getloadavg())
        results[samples] = [summarise(label, asked, runs[label], shadowed) for label, asked in asked_rows]
        workbench_results[samples] = workbench
    load = f"{min(l[0] for l in loads):.1f}-{max(l[0] for l in loads):.1f} (1 min, sampled between runs)"
    for samples, rows in results.items():
        print_table(rows, samples, width, height, args.repeats, load)
        print_workbench(rows, workbench_results[samples], samples)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_passes.json").write_text(json.dumps({
        "size": [width, height], "repeats": args.repeats, "gpu": gpu.platform.renderer_get(),
        "blender": bpy.app.version_string, "commit": commit(), "load_average": loads, "cpus": os.cpu_count(),
        "rows": {str(samples): rows for samples, rows in results.items()},
        "workbench_ms": {str(samples): runs for samples, runs in workbench_results.items()}}, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
