"""Our engine next to what a Blender user would use instead, per demo, in one run.

    .venv/bin/python benchmarks/bench_peers.py [--size 960x540] [--frames 3] [--out DIR] [--demos a,b]

For each demo scene: our frame time (render_image, median, after one warm-up) against an F12
render of the same scene with EEVEE (1 sample) and Workbench, with the nearest built-in set-up
switched on for the peers: a Wave modifier for the wave, Subdivision Surface (level 2) for
tessellation, the compositor's Blur node for the blur, a Solidify inverted hull (flipped
normals, back-face culled outline material) for the cel outline, and the engines' own shadows.
Prints a table (with ratios) and writes DIR/bench_peers.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402


def timed_render(scene, frames: int) -> float:
    bpy.ops.render.render(scene=scene.name)  # warm-up: shader compilation, caches
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        bpy.ops.render.render(scene=scene.name)
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def ours(scene, width: int, height: int, frames: int) -> float:
    sd.render_image(scene, width, height)
    return statistics.median((sd.render_image(scene, width, height), sd.last_frame_stats()["total_ms"])[1]
                             for _ in range(frames))


def peer_setup(scene) -> list:
    """Switch on the built-in equivalent of each of our effects; returns undo callables."""
    undo = []
    for ob in [o for o in scene.objects if o.type == "MESH"]:
        settings = ob.shaderdemo
        if settings.wave.enabled:
            modifier = ob.modifiers.new("PeerWave", "WAVE")
            modifier.height, modifier.width = settings.wave.height, settings.wave.length / 2
            undo.append(lambda o=ob, m=modifier: o.modifiers.remove(m))
        if settings.tessellation.enabled:
            modifier = ob.modifiers.new("PeerSubdivision", "SUBSURF")
            modifier.levels = modifier.render_levels = 2
            modifier.subdivision_type = "SIMPLE" if settings.tessellation.surface == "FLAT" else "CATMULL_CLARK"
            undo.append(lambda o=ob, m=modifier: o.modifiers.remove(m))
        if settings.outline.enabled:
            outline = bpy.data.materials.new("PeerOutline")
            outline.diffuse_color = (*settings.outline.color, 1.0)
            outline.use_backface_culling = True
            ob.data.materials.append(outline)
            modifier = ob.modifiers.new("PeerHull", "SOLIDIFY")
            modifier.thickness, modifier.use_flip_normals = 0.04, True
            modifier.material_offset = len(ob.data.materials) - 1
            undo.append(lambda o=ob, m=modifier, mat=outline: (o.modifiers.remove(m), o.data.materials.pop(),
                                                                bpy.data.materials.remove(mat)))
    if scene.shaderdemo.blur.enabled:
        tree, output, restore = compat.compositor_tree(scene, "PeerBlur")
        layers = tree.nodes.new("CompositorNodeRLayers")
        layers.scene = scene
        blur = tree.nodes.new("CompositorNodeBlur")
        compat.set_gaussian_blur(blur, max(1, round(3 * scene.shaderdemo.blur.sigma)))
        tree.links.new(layers.outputs[0], blur.inputs[0])
        tree.links.new(blur.outputs[0], output)
        previous_compositing = scene.render.use_compositing
        scene.render.use_compositing = True
        undo.append(lambda: (setattr(scene.render, "use_compositing", previous_compositing), restore()))
    return undo


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--demos", help="comma-separated demo names (default: all)")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    sd.register()
    sd.blender.gpu_context.ensure()
    import gpu

    ids = [sd.demos.demo_id_from_slug(n) for n in args.demos.split(",")] if args.demos else list(sd.demos.DEMOS)
    rows = []
    for demo_id in ids:
        scene = sd.demos.demo_scene(demo_id)
        scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
        row = {"demo": sd.demos.slug(demo_id), "ours_ms": ours(scene, width, height, args.frames)}
        undo = peer_setup(scene)
        try:
            for engine, key in ((compat.EEVEE_ENGINE, "eevee_ms"), ("BLENDER_WORKBENCH", "workbench_ms")):
                scene.render.engine = engine
                if engine == compat.EEVEE_ENGINE:
                    scene.eevee.taa_render_samples = 1
                row[key] = timed_render(scene, args.frames)
        finally:
            scene.render.engine = "SHADERDEMO"
            for step in reversed(undo):
                step()
        row["vs_eevee"] = row["eevee_ms"] / row["ours_ms"]
        row["vs_workbench"] = row["workbench_ms"] / row["ours_ms"]
        rows.append(row)
        print(f"  {row['demo']:18} ours {row['ours_ms']:7.1f} ms  EEVEE {row['eevee_ms']:7.1f} ms  "
              f"Workbench {row['workbench_ms']:7.1f} ms", flush=True)
    print(f"\nDemo frames at {width}x{height}, median of {args.frames}, {gpu.platform.renderer_get()}")
    print("| demo | ours ms | EEVEE (1 sample) ms | x | Workbench ms | x |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['demo']} | {r['ours_ms']:.1f} | {r['eevee_ms']:.0f} | {r['vs_eevee']:.0f}x | "
              f"{r['workbench_ms']:.0f} | {r['vs_workbench']:.1f}x |")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_peers.json").write_text(json.dumps({"size": [width, height], "frames": args.frames,
                                                      "gpu": gpu.platform.renderer_get(), "rows": rows}, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
