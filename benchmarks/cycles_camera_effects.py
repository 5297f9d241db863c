"""Depth of field and motion blur next to Cycles (CPU) at the same sample counts, and what they cost.

    .venv/bin/python benchmarks/cycles_camera_effects.py [--size 96] [--reference 1024] [--out DIR] [--quick]
        [--parts dof,motion,cost,evaluation] [--cost-size 480x270] [--repeats 3]

1. Depth of field (tests/helpers/camera_effects.py: edge_scene): a white half-plane at 2, 4, 6, 8 and
   16 m in front of a 50 mm camera at f/0.4 focused at 8 m (the issue's numbers); the 10-90 % width of
   the step edge and its profile's RMS error against the thin lens's (its circle of confusion blurred by
   the 1.5-pixel Blackman-Harris film filter, float64), ours and Cycles' at 1-64 samples, and Cycles at
   --reference samples.
2. Motion blur (moving_box_scene): an 8-pixel box moving 32 pixels a frame, shutter 0.5 frame at START,
   CENTER and END: the smear's centroid (expected +8, 0, -8 pixels) and length (16) from its profile's
   first two moments, ours and Cycles'.
3. Cost at --cost-size (bench_samples.py's user-like scene: a subdivided Suzanne, floor, three suns one
   shadowed, a spot): F12 ms and ms a sample with neither, depth of field, motion blur (Suzanne and the
   camera keyed), both; what is done once per frame (the walk at the shutter's times: `motion_ms`).
4. Sub-frame evaluation against interpolation: 10, 100 and 1000 keyed cubes: ms per evaluated time
   (RenderEngine.frame_set and the instance walk) against ms to interpolate every transform once (what
   a sample does instead), i.e. what evaluating at every sample's own time would cost.

Prints tables and writes DIR/cycles_camera_effects.json (DIR: out/benchmarks).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from helpers import camera_effects as ce  # noqa: E402
from helpers.renders import load_exr  # noqa: E402

DEPTHS = (2.0, 4.0, 6.0, 8.0, 16.0)
FSTOP, FOCUS = 0.4, 8.0
SAMPLES = (1, 4, 8, 16, 32, 64)
SPEED, SHUTTER, BOX = 32.0, 0.5, 8


def fresh_scene(name: str):
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.world = bpy.data.worlds.new(name)
    scene.world.color = (0.0, 0.0, 0.0)
    scene.view_settings.view_transform = "Standard"
    return scene


def for_cycles(scene, samples: int) -> None:
    """The same scene for Cycles on the CPU: its unlit materials as Emission, no bounces, no denoising,
    the 1.5-pixel Blackman-Harris filter (Cycles' default, as ours)."""
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device, cycles.samples, cycles.use_denoising, cycles.use_adaptive_sampling = "CPU", samples, False, False
    cycles.max_bounces = 0
    cycles.filter_width = 1.5
    cycles.seed = 1
    for ob in scene.objects:
        if ob.type != "MESH":
            continue
        for slot in ob.material_slots:
            material = slot.material
            if material is None or material.get("emission_done"):
                continue
            material.use_nodes = True
            tree = material.node_tree
            tree.nodes.clear()
            emission = tree.nodes.new("ShaderNodeEmission")
            emission.inputs["Color"].default_value = material.diffuse_color
            output = tree.nodes.new("ShaderNodeOutputMaterial")
            tree.links.new(emission.outputs[0], output.inputs["Surface"])
            material["emission_done"] = True


def render(scene, engine: str, samples: int, folder: Path) -> tuple[np.ndarray, float]:
    """(image row 0 at the top, ms) of an F12 of `scene` with `engine` at `samples`."""
    if engine == "CYCLES":
        for_cycles(scene, samples)
        path = folder / f"{scene.name}_{samples}.exr"
        scene.render.filepath = str(path)
        settings = scene.render.image_settings
        settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
        start = time.perf_counter()
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(write_still=True)
        ms = (time.perf_counter() - start) * 1000.0
        return load_exr(path), ms
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.sampling.render_samples = samples
    start = time.perf_counter()
    image = sd.render_image(scene)
    return image, (time.perf_counter() - start) * 1000.0


def depth_of_field(size: int, reference: int, counts, folder: Path) -> dict:
    rows = []
    for depth in DEPTHS:
        scene = fresh_scene(f"dof_{depth:g}")
        ce.edge_scene(scene, size, depth, FSTOP, FOCUS)
        coc = ce.coc_pixels(depth, FSTOP, FOCUS, size)
        formula = ce.reference_profile(coc, size)
        row = {"depth": depth, "coc_px": coc, "formula_width": ce.width_10_90(formula), "ours": {}, "cycles": {}}
        render(scene, "SHADERDEMO", 1, folder)  # warm
        for engine, key in (("SHADERDEMO", "ours"), ("CYCLES", "cycles")):
            for samples in counts + ((reference,) if engine == "CYCLES" else ()):
                image, ms = render(scene, engine, samples, folder)
                profile = ce.edge_profile(image)
                pixels = ce.edge_band(image)
                row[key][samples] = {"width": ce.width_10_90(profile), "ms": ms,
                                     "rms_formula": float(np.sqrt(np.mean((profile - formula) ** 2))),
                                     "pixel_rms_formula": float(np.sqrt(np.mean((pixels - formula) ** 2))),
                                     "profile": profile}
        best = row["cycles"][reference]["profile"]
        for key in ("ours", "cycles"):
            for samples, cell in row[key].items():
                cell["rms_cycles"] = float(np.sqrt(np.mean((cell.pop("profile") - best) ** 2)))
        rows.append(row)
        bpy.data.scenes.remove(scene)
    print(f"\nDepth of field: 10-90 % edge width in pixels ({size} px, 50 mm, f/{FSTOP}, focus {FOCUS:g} m)")
    print("| depth m | CoC radius px | thin lens | Cycles " + str(reference) + " | " +
          " | ".join(f"ours {n} / Cycles {n}" for n in counts) + " |")
    print("|---" * (4 + len(counts)) + "|")
    for row in rows:
        cells = " | ".join(f"{row['ours'][n]['width']:.2f} / {row['cycles'][n]['width']:.2f}" for n in counts)
        print(f"| {row['depth']:g} | {row['coc_px']:.2f} | {row['formula_width']:.2f} | "
              f"{row['cycles'][reference]['width']:.2f} | {cells} |")
    summary = []
    for n in counts:
        entry = {"samples": n}
        for key in ("ours", "cycles"):
            entry[f"{key}_pixel_rms_formula"] = statistics.mean(r[key][n]["pixel_rms_formula"] for r in rows)
            entry[f"{key}_rms_formula"] = statistics.mean(r[key][n]["rms_formula"] for r in rows)
            entry[f"{key}_rms_cycles"] = statistics.mean(r[key][n]["rms_cycles"] for r in rows)
            entry[f"{key}_width_error"] = statistics.mean(abs(r[key][n]["width"] - r["formula_width"]) for r in rows)
            entry[f"{key}_ms"] = statistics.median(r[key][n]["ms"] for r in rows)
        summary.append(entry)
    print("\nDepth of field, error per pixel: RMS of each pixel of the rows measured against the thin lens's "
          "profile (mean over the depths); then the row-averaged profile's RMS against the thin lens and against "
          f"Cycles at {reference} (Cycles' noise averages out over rows, our samples' copies do not); mean |width "
          "error| in pixels; F12 ms (median)")
    print("| samples | ours per pixel | Cycles per pixel | ours profile vs lens | Cycles profile vs lens | "
          "ours vs Cycles " + str(reference) + " | Cycles vs Cycles " + str(reference) +
          " | ours width err | Cycles width err | ours ms | Cycles ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for e in summary:
        print(f"| {e['samples']} | {e['ours_pixel_rms_formula']:.4f} | {e['cycles_pixel_rms_formula']:.4f} | "
              f"{e['ours_rms_formula']:.4f} | {e['cycles_rms_formula']:.4f} | "
              f"{e['ours_rms_cycles']:.4f} | {e['cycles_rms_cycles']:.4f} | {e['ours_width_error']:.2f} | "
              f"{e['cycles_width_error']:.2f} | {e['ours_ms']:.0f} | {e['cycles_ms']:.0f} |")
    return {"rows": rows, "summary": summary}


def motion_blur(size: int, counts, folder: Path) -> dict:
    rows = []
    expected = {"START": SPEED * SHUTTER / 2, "CENTER": 0.0, "END": -SPEED * SHUTTER / 2}
    for position in ("START", "CENTER", "END"):
        scene = fresh_scene(f"mb_{position}")
        ce.moving_box_scene(scene, size, SPEED, BOX, shutter=SHUTTER, position=position)
        row = {"position": position, "centroid_expected": expected[position], "length_expected": SPEED * SHUTTER}
        for engine, key in (("SHADERDEMO", "ours"), ("CYCLES", "cycles")):
            row[key] = {}
            for samples in counts:
                image, ms = render(scene, engine, samples, folder)
                centre, variance, _ = ce.smear(image)
                row[key][samples] = {"centroid": centre, "length": ce.smear_length(variance, BOX), "ms": ms}
        rows.append(row)
        bpy.data.scenes.remove(scene)
    print(f"\nMotion blur: an {BOX}-px box moving {SPEED:g} px a frame, shutter {SHUTTER} frame: smear centroid / "
          f"length in pixels (expected: centroid +{SPEED * SHUTTER / 2:g} / 0 / -{SPEED * SHUTTER / 2:g}, length "
          f"{SPEED * SHUTTER:g})")
    print("| position | samples | ours centroid | Cycles centroid | ours length | Cycles length | ours ms | Cycles ms |")
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        for n in counts:
            o, c = row["ours"][n], row["cycles"][n]
            print(f"| {row['position']} | {n} | {o['centroid']:+.2f} | {c['centroid']:+.2f} | {o['length']:.2f} | "
                  f"{c['length']:.2f} | {o['ms']:.0f} | {c['ms']:.0f} |")
    return {"rows": rows}


def cost(width: int, height: int, samples: int, repeats: int) -> dict:
    """F12 ms and ms a sample of bench_samples.py's scene with neither, DOF, motion blur, both."""
    from bench_samples import build_scene

    scene = build_scene(width, height)
    camera, monkey = scene.camera, scene.objects["Suzanne"]
    camera.data.dof.focus_object = monkey
    camera.data.dof.aperture_fstop = 1.4
    for ob, path, delta in ((monkey, "location", (0.4, 0.0, 0.0)), (camera, "location", (0.1, 0.0, 0.0))):
        start = tuple(getattr(ob, path))
        for frame, sign in ((1, -1.0), (3, 1.0)):
            setattr(ob, path, tuple(s + sign * d for s, d in zip(start, delta)))
            ob.keyframe_insert(path, frame=frame)
        setattr(ob, path, start)
    scene.frame_set(2)
    scene.shaderdemo.sampling.render_samples = samples
    configs = {"neither": (False, False), "depth of field": (True, False), "motion blur": (False, True),
               "both": (True, True)}
    results = {name: [] for name in configs}

    def run(name):
        dof, blur = configs[name]
        camera.data.dof.use_dof, scene.render.use_motion_blur = dof, blur
        start = time.perf_counter()
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render()
        ms = (time.perf_counter() - start) * 1000.0
        stats = sd.last_frame_stats()
        return {"ms": ms, "sample_ms": statistics.median(stats["sample_ms"]),
                "motion_ms": stats["camera_effects"]["motion_ms"],
                "shadow_runs": sum(v for k, v in stats["pass_runs"].items() if k.startswith("shadow_depth")),
                "warnings": stats["warnings"]}

    for name in configs:
        run(name)  # warm
    for _ in range(repeats):
        for name in configs:
            results[name].append(run(name))
    rows = [{"config": name, "ms": statistics.median(r["ms"] for r in runs),
             "sample_ms": statistics.median(r["sample_ms"] for r in runs),
             "motion_ms": statistics.median(r["motion_ms"] for r in runs),
             "shadow_runs": runs[-1]["shadow_runs"], "warnings": runs[-1]["warnings"]} for name, runs in results.items()]
    camera.data.dof.use_dof, scene.render.use_motion_blur = True, True  # Cycles, the same scene, once
    for_cycles_timing(scene, samples)
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render()
    cycles_ms = (time.perf_counter() - start) * 1000.0
    print(f"\nCost: F12 at {width}x{height}, {samples} samples, median of {repeats} interleaved (Suzanne and the "
          f"camera keyed for motion blur; the shadowed sun's map is drawn per sample when a caster moves)")
    print("| configuration | F12 ms | ms a sample | once a frame: walk at the shutter's times ms | shadow map draws |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['config']} | {r['ms']:.0f} | {r['sample_ms']:.1f} | {r['motion_ms']:.1f} | {r['shadow_runs']} |")
    print(f"| Cycles (CPU), both, {samples} samples, its own lighting, one run | {cycles_ms:.0f} | | | |")
    bpy.data.scenes.remove(scene)
    return {"rows": rows, "cycles_both_ms": cycles_ms}


def for_cycles_timing(scene, samples: int) -> None:
    """Cycles on the CPU at `samples`, no denoising or adaptive sampling, default bounces (its materials
    as they are: Principled BSDFs lit by the scene's lights)."""
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device, cycles.samples, cycles.use_denoising, cycles.use_adaptive_sampling = "CPU", samples, False, False


def evaluation(counts=(10, 100, 1000), samples: int = 16) -> dict:
    """ms per evaluated shutter time (frame_set + the instance walk) vs ms to interpolate all transforms."""
    from shaderdemo_addon.scene.motion import TransformBatch, TransformSteps
    from shaderdemo_addon.scene.snapshot import normal_matrix

    rows = []
    for count in counts:
        scene = fresh_scene(f"cubes_{count}")
        _camera, box, _ = ce.moving_box_scene(scene, 64, 4.0, 2, shutter=0.5)
        for i in range(count - 1):
            copy = box.copy()
            copy.animation_data.action = box.animation_data.action.copy()
            copy.location.y = (i % 30) - 15.0
            scene.collection.objects.link(copy)
        scene.shaderdemo.sampling.render_samples = samples
        scene.render.resolution_x = scene.render.resolution_y = 64
        sd.render_image(scene)  # warm
        times = []
        for _ in range(5):
            sd.render_image(scene)
            stats = sd.last_frame_stats()["camera_effects"]
            times.append(stats["motion_ms"] / (stats["motion_steps"] + 1))  # each time, and back to the frame
        keyed = [np.eye(4) for _ in range(3)]
        for k, matrix in enumerate(keyed):
            matrix[0, 3] = float(k)
        batch = TransformBatch.of([TransformSteps.of(keyed) for _ in range(count)])
        runs = []
        for _ in range(9):
            start = time.perf_counter()
            for model in batch.at(0.37):  # what a sample does: every transform and its normal matrix
                normal_matrix(model)
            runs.append((time.perf_counter() - start) * 1000.0)
        interpolate = statistics.median(runs)
        per_step = statistics.median(times)
        rows.append({"objects": count, "ms_per_evaluated_time": per_step, "interpolate_all_ms": interpolate,
                     "evaluate_every_sample_ms": per_step * (samples + 1), "evaluate_3_times_ms": per_step * 4,
                     "interpolate_every_sample_ms": interpolate * samples})
        bpy.data.scenes.remove(scene)
    print(f"\nSub-frame evaluation (RenderEngine.frame_set + instance walk) against interpolation, {samples} samples")
    print("| keyed objects | ms per evaluated time | 3 times and back (default steps) | every sample's time and back | "
          "interpolate all, one sample | interpolate, all samples |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['objects']} | {r['ms_per_evaluated_time']:.2f} | {r['evaluate_3_times_ms']:.1f} | "
              f"{r['evaluate_every_sample_ms']:.1f} | {r['interpolate_all_ms']:.2f} | "
              f"{r['interpolate_every_sample_ms']:.1f} |")
    return {"rows": rows}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=96)
    parser.add_argument("--reference", type=int, default=1024, help="Cycles' reference sample count")
    parser.add_argument("--cost-size", default="480x270")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="1, 8 and 32 samples, Cycles' reference at 256")
    parser.add_argument("--parts", default="dof,motion,cost,evaluation", help="which of the four to run")
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    args = parser.parse_args(argv)
    parts = set(args.parts.split(","))
    counts = (1, 8, 32) if args.quick else SAMPLES
    reference = 256 if args.quick else args.reference
    sd.register()
    sd.blender.gpu_context.ensure()
    import gpu

    print(f"GPU: {gpu.platform.renderer_get()}; Blender {bpy.app.version_string}")
    result = {"blender": bpy.app.version_string, "size": args.size, "samples": counts, "reference": reference}
    with tempfile.TemporaryDirectory() as folder:
        if "dof" in parts:
            result["depth_of_field"] = depth_of_field(args.size, reference, counts, Path(folder))
        if "motion" in parts:
            result["motion_blur"] = motion_blur(args.size, counts, Path(folder))
    width, height = (int(v) for v in args.cost_size.lower().split("x"))
    sys.path.insert(0, str(REPO / "benchmarks"))
    if "cost" in parts:
        result["cost"] = cost(width, height, 16, args.repeats)
    if "evaluation" in parts:
        result["evaluation"] = evaluation()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "cycles_camera_effects.json").write_text(json.dumps(result, indent=1, default=float))
    print(f"\nwrote {out / 'cycles_camera_effects.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]))
