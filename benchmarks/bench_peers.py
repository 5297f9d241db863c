"""Our engine next to what a Blender user would use instead, in one run.

    .venv/bin/python benchmarks/bench_peers.py [--size 960x540] [--frames 3] [--out DIR] [--demos a,b]
        [--rounds 3] [--configs ours,Workbench] [--curves] [--memory] [--skip-demos] [--skip-samples]

1. Equal samples, F12 with F12 (`bpy.ops.render.render`, wall clock, interleaved rounds in one process,
   medians and spread min-max; load average beside every table): on a user-like scene (peer_scene.py: a
   Cel subdivided Suzanne with a hull outline and a Lit sphere on a 12 m floor, a shadowed sun, an
   unshadowed spot and point light), ours at 1 and 8 samples (and at 8 with every pixel shaded in every
   sample: render/sparse_samples.py off), against Workbench as a user first meets it (its default:
   studio light, no shadows, no outline), Workbench matched (shadows and the object outline on), both
   with Render AA (`scene.display.render_aa`) OFF for 1 sample and '8' for 8, EEVEE at 1 and 8, and the
   F12 floor (a RenderEngine that writes one flat image: what the pipeline costs by itself).
2. --curves: the same ratios against resolution (to 3840x2160), triangles and light count.
3. --memory: the memory a 1 M-triangle scene adds after 3 F12s, each engine in its own process.
4. Per demo (unless --skip-demos): our frame time (render_image) against an F12 of the same scene with
   EEVEE (1 sample) and Workbench, with the nearest built-in set-up switched on for the peers: a Wave
   modifier for the wave, Subdivision Surface (level 2) for tessellation, the compositor's Blur node for
   the blur, a Solidify inverted hull (flipped normals, back-face culled outline material) for the cel
   outline, and the engines' own shadows.
Prints tables (with ratios) and writes DIR/bench_peers.json.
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
from benchmarks import peer_scene  # noqa: E402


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


def demo_rows(ids, width: int, height: int, frames: int) -> list[dict]:
    rows = []
    for demo_id in ids:
        scene = sd.demos.demo_scene(demo_id)
        scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
        row = {"demo": sd.demos.slug(demo_id), "samples": scene.shaderdemo.sampling.render_samples,
               "ours_ms": ours(scene, width, height, frames)}
        kept, scene.shaderdemo.sampling.render_samples = scene.shaderdemo.sampling.render_samples, 1
        row["ours_1_sample_ms"] = ours(scene, width, height, frames)  # EEVEE's sample count here
        scene.shaderdemo.sampling.render_samples = kept
        undo = peer_setup(scene)
        try:
            for engine, key in ((compat.EEVEE_ENGINE, "eevee_ms"), ("BLENDER_WORKBENCH", "workbench_ms")):
                scene.render.engine = engine
                if engine == compat.EEVEE_ENGINE:
                    scene.eevee.taa_render_samples = 1
                row[key] = timed_render(scene, frames)
        finally:
            scene.render.engine = "SHADERDEMO"
            for step in reversed(undo):
                step()
        row["vs_eevee"] = row["eevee_ms"] / row["ours_ms"]
        row["vs_eevee_1_sample"] = row["eevee_ms"] / row["ours_1_sample_ms"]
        row["vs_workbench"] = row["workbench_ms"] / row["ours_ms"]
        rows.append(row)
        print(f"  {row['demo']:18} ours {row['ours_ms']:7.1f} ms ({row['samples']} samples), "
              f"{row['ours_1_sample_ms']:7.1f} ms (1)  EEVEE {row['eevee_ms']:7.1f} ms  "
              f"Workbench {row['workbench_ms']:7.1f} ms", flush=True)
    print(f"\nDemo frames at {width}x{height}, median of {frames}; {peer_scene.load()}")
    print("| demo | ours ms (its samples) | Workbench ms (Render AA 8) | x | ours ms, 1 sample | EEVEE ms, 1 sample | x |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['demo']} | {r['ours_ms']:.1f} ({r['samples']}) | {r['workbench_ms']:.0f} | {r['vs_workbench']:.1f}x | "
              f"{r['ours_1_sample_ms']:.1f} | {r['eevee_ms']:.0f} | {r['vs_eevee_1_sample']:.0f}x |")
    return rows


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds of the equal-samples table")
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--demos", help="comma-separated demo names (default: all)")
    parser.add_argument("--skip-demos", action="store_true")
    parser.add_argument("--skip-samples", action="store_true", help="no equal-samples table")
    parser.add_argument("--configs", default="", help="equal samples: only the configurations whose label starts "
                                                      "with one of these, comma-separated (e.g. 'ours,Workbench')")
    parser.add_argument("--curves", action="store_true", help="resolution, triangle and light curves")
    parser.add_argument("--memory", action="store_true", help="memory of a 1 M-triangle scene, a process each")
    parser.add_argument("--memory-child", help=argparse.SUPPRESS)
    parser.add_argument("--triangles", type=int, default=1_000_000, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    if args.memory_child:
        print(json.dumps(peer_scene.memory_child(args.memory_child, args.triangles)))
        return 0
    sd.register()
    sd.blender.gpu_context.ensure()
    import gpu

    result = {"size": [width, height], "frames": args.frames, "gpu": gpu.platform.renderer_get()}
    if not args.skip_samples:
        result["equal_samples"] = peer_scene.equal_samples(width, height, args.rounds, args.configs)
    if args.curves:
        result["curves"] = peer_scene.curves(args.rounds)
    if not args.skip_demos:
        ids = [sd.demos.demo_id_from_slug(n) for n in args.demos.split(",")] if args.demos else list(sd.demos.DEMOS)
        result["rows"] = demo_rows(ids, width, height, args.frames)
    sd.unregister()
    if args.memory:
        result["memory"] = peer_scene.memory(args.triangles)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_peers.json").write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
