"""Where a steady F12 frame's time goes outside the passes, the post AA's cost and edge error, and
the resident memory a 1M-triangle scene adds (ours against Workbench, separate processes).

    .venv/bin/python benchmarks/bench_frame_overhead.py [--repo DIR] [--frames 5] [--size 960x540] [--out DIR]
    .venv/bin/python benchmarks/bench_frame_overhead.py --memory ours|workbench [--repo DIR]

The user-like scene: Suzanne under a level-3 Subdivision Surface modifier (63k triangles, cel +
hull outline), a floor, three suns (one shadowed) and a spot; steady F12 (`bpy.ops.render.render`,
nothing changed since the last one) in one process, Workbench with Render AA off interleaved.
Each part is timed by wrapping the add-on's own functions (no change to it): the snapshot
(`build_snapshot`, of which the evaluated mesh lookup `MeshSources.source`), uniform packing
(`_frame_resources`), the passes (the frame graph's GPU-synced pass times), the read-back
(`read_pixels`) and the Render Result write (`_write_result`); "Blender" is the rest of the
operator's wall time (its render pipeline, depsgraph). `--repo` runs another checkout's add-on
(e.g. the main branch: the "before" column); the frame's pixels are hashed so two runs show
bit-identical output. Without --memory it also runs --memory for both engines in subprocesses.
Prints tables and writes DIR/bench_frame_overhead.json.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ARGS = argparse.ArgumentParser()
ARGS.add_argument("--repo", default=str(Path(__file__).resolve().parent.parent))
ARGS.add_argument("--frames", type=int, default=5)
ARGS.add_argument("--size", default="960x540")
ARGS.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "out" / "benchmarks"))
ARGS.add_argument("--memory", choices=("ours", "workbench"))
ARGS.add_argument("--no-memory", action="store_true")
OPTIONS = ARGS.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:])
sys.path.insert(0, OPTIONS.repo)

import bpy  # noqa: E402
import bmesh  # noqa: E402  (after bpy)
import numpy as np  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.blender import demos  # noqa: E402


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def user_scene(width: int, height: int, subdivisions: int = 3, name: str = "bench_overhead"):
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    scene.shaderdemo.widgets.enabled = False
    demos.add_camera(scene, (0.0, -5.0, 3.0), (0.0, 0.0, 0.8))
    monkey = demos.add_mesh(scene, "Suzanne", lambda bm: bmesh.ops.create_monkey(bm), (0.9, 0.5, 0.3, 1.0), True)
    monkey.location = (0.0, 0.0, 1.0)
    modifier = monkey.modifiers.new("Subdivision", "SUBSURF")
    modifier.levels = modifier.render_levels = subdivisions
    monkey.shaderdemo.shading_model, monkey.shaderdemo.outline.enabled = "CEL", True
    demos.add_plane(scene, "Floor", size=10.0)
    demos.add_sun(scene, "Key", (1.0, 0.95, 0.9), (0.4, -0.3, 1.0), 1.0, shadow=True)
    demos.add_sun(scene, "Fill", (0.3, 0.4, 0.6), (-0.6, -0.2, 0.5), 0.5)
    demos.add_sun(scene, "Rim", (0.5, 0.5, 0.5), (0.0, 1.0, 0.3), 0.4)
    demos.add_spot(scene, "Spot", (2.0, -2.0, 3.0), (0.0, 0.0, 0.5))
    return scene


def f12(scene) -> float:
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render()
    return (time.perf_counter() - start) * 1000.0


class Timers:
    """Wall-clock ms per wrapped function, per frame."""

    def __init__(self) -> None:
        self.ms: dict[str, float] = {}
        self.last_pixels = None

    def wrap(self, owner, attribute: str, label: str, keep_result: bool = False) -> None:
        function = getattr(owner, attribute)

        def timed(*args, **kwargs):
            start = time.perf_counter()
            result = function(*args, **kwargs)
            self.ms[label] = self.ms.get(label, 0.0) + (time.perf_counter() - start) * 1000.0
            if keep_result:
                self.last_pixels = result
            return result

        setattr(owner, attribute, timed)


def install_timers() -> Timers:
    from shaderdemo_addon.blender import engine
    from shaderdemo_addon.render import renderer
    from shaderdemo_addon.scene import mesh_sources

    timers = Timers()
    timers.wrap(renderer, "build_snapshot", "snapshot")
    timers.wrap(mesh_sources.MeshSources, "source", "of which mesh lookup")
    timers.wrap(renderer.Renderer, "_frame_resources", "uniform packing")
    timers.wrap(engine, "read_pixels", "read-back", keep_result=True)
    timers.wrap(engine.ShaderDemoRenderEngine, "_write_result", "Render Result write")
    return timers


def breakdown(scene, frames: int, timers: Timers) -> dict:
    """Steady frames of ours and Workbench (Render AA off) interleaved: medians and spreads."""
    rows: dict[str, list] = {}
    for _ in range(2):
        f12(scene)  # warm-up: shaders, caches
    digest = hashlib.sha256(np.ascontiguousarray(timers.last_pixels).tobytes()).hexdigest()[:16]
    for _ in range(frames):
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.display.render_aa = "OFF"
        rows.setdefault("Workbench F12 (Render AA off)", []).append(f12(scene))
        scene.render.engine = "SHADERDEMO"
        timers.ms = {}
        total = f12(scene)
        stats = sd.last_frame_stats()
        passes = sum(stats["ms"].values())
        parts = {"F12 (wall)": total, "renderer total_ms": stats["total_ms"], "passes": passes, **timers.ms}
        parts["outside the passes"] = total - passes
        parts["Blender (rest of the operator)"] = total - stats["total_ms"] - timers.ms["read-back"] - \
            timers.ms["Render Result write"]
        for name, value in parts.items():
            rows.setdefault(name, []).append(value)
    return {"digest": digest, "triangles": stats["triangles"],
            "rows": {k: {"median": statistics.median(v), "min": min(v), "max": max(v)} for k, v in rows.items()}}


def post_aa_rows(scene, frames: int) -> list[dict]:
    """The post AA's two passes (copy, edges) at the frame size through F12, GPU-synced wall ms, in
    interleaved rounds; its edge error at 1/4 size against coverage
    (8x that size, one sample, box-filtered down). Edge pixels: blocks whose colours span > 0.05
    (hard edges: silhouettes, outlines, shadow borders; not the smooth shading across a block)."""
    width, height = scene.render.resolution_x // 4, scene.render.resolution_y // 4
    scene.shaderdemo.post_aa.enabled = False
    big = sd.render_image(scene, width * 8, height * 8).astype(np.float64).reshape(height, 8, width, 8, 4)
    reference = big.mean(axis=(1, 3))
    edges = (big.max(axis=(1, 3)) - big.min(axis=(1, 3))).max(axis=-1) > 0.05
    qualities = ("OFF", "LOW", "MEDIUM", "HIGH")
    settings = scene.shaderdemo.post_aa

    def use(quality):
        settings.enabled = quality != "OFF"
        if settings.enabled:
            settings.quality = quality

    rmse = {}
    for quality in qualities:
        use(quality)
        image = sd.render_image(scene, width, height).astype(np.float64)
        rmse[quality] = float(np.sqrt(((image[edges] - reference[edges]) ** 2).mean()))
        f12(scene)  # its shaders compiled
    times = {q: [] for q in qualities}
    for _ in range(frames):  # interleaved rounds: the machine's load shifts alike for each
        for quality in qualities:
            use(quality)
            f12(scene)
            ms = sd.last_frame_stats()["ms"]
            times[quality].append(ms.get("post_aa", 0.0) + ms.get("post_aa_copy", 0.0))
    rows = []
    for quality in qualities:
        rows.append({"post AA": quality, "pass ms": statistics.median(times[quality]),
                     "spread": [min(times[quality]), max(times[quality])],
                     "edge RMSE": rmse[quality], "edge pixels": int(edges.sum())})
    scene.shaderdemo.post_aa.enabled = False
    return rows


def memory(engine: str) -> dict:
    """RSS added by a 1M-triangle scene (Suzanne at level 5) and three F12 frames, in this process."""
    sd.register()  # for both: its scene properties are set on the scene either way
    sd.blender.gpu_context.ensure()
    scene = user_scene(480, 270, subdivisions=1, name="bench_memory_warm")
    scene.render.engine = "SHADERDEMO" if engine == "ours" else "BLENDER_WORKBENCH"
    f12(scene)  # the GPU context, shaders: not what the scene adds
    before = rss_mb()
    scene = user_scene(480, 270, subdivisions=5, name="bench_memory")
    scene.render.engine = "SHADERDEMO" if engine == "ours" else "BLENDER_WORKBENCH"
    scene.display.render_aa = "OFF"
    built = rss_mb()
    for _ in range(3):
        f12(scene)
    return {"engine": engine, "scene built MB": built - before, "after 3 F12 MB": rss_mb() - before,
            "triangles": sd.last_frame_stats().get("triangles") if engine == "ours" else None}


def table(title: str, header: list, rows: list) -> str:
    lines = [f"\n{title}", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def main() -> int:
    if OPTIONS.memory:
        print("MEMORY " + json.dumps(memory(OPTIONS.memory)))
        return 0
    width, height = (int(v) for v in OPTIONS.size.split("x"))
    sd.register()
    sd.blender.gpu_context.ensure()
    timers = install_timers()
    scene = user_scene(width, height)
    result = {"repo": OPTIONS.repo, "size": [width, height], "frames": OPTIONS.frames,
              "breakdown": breakdown(scene, OPTIONS.frames, timers)}
    rows = result["breakdown"]["rows"]
    print(table(f"steady F12, {width}x{height}, {result['breakdown']['triangles']} triangles drawn, "
                f"frame sha256 {result['breakdown']['digest']} ({OPTIONS.repo})",
                ["part", "median ms", "min-max"],
                [[k, f"{v['median']:.1f}", f"{v['min']:.1f}-{v['max']:.1f}"] for k, v in rows.items()]))
    if hasattr(sd, "render_image") and "post_aa" in scene.shaderdemo.bl_rna.properties:
        result["post_aa"] = post_aa_rows(scene, OPTIONS.frames)
        print(table(f"post AA: pass ms at {width}x{height}; edge RMSE at {width // 4}x{height // 4} against "
                    "8x-resolution coverage",
                    ["post AA", "pass ms", "min-max", "edge RMSE", "edge pixels"],
                    [[r["post AA"], f"{r['pass ms']:.1f}", f"{r['spread'][0]:.1f}-{r['spread'][1]:.1f}",
                      f"{r['edge RMSE']:.4f}", r["edge pixels"]]
                     for r in result["post_aa"]]))
    if not OPTIONS.no_memory:
        result["memory"] = []
        for engine in ("ours", "workbench"):
            run = subprocess.run([sys.executable, __file__, "--memory", engine, "--repo", OPTIONS.repo],
                                 capture_output=True, text=True, check=True)
            line = next(l for l in run.stdout.splitlines() if l.startswith("MEMORY "))
            result["memory"].append(json.loads(line[len("MEMORY "):]))
        print(table("resident memory added by a 1M-triangle scene (separate processes)",
                    ["engine", "scene built MB", "after 3 F12 MB"],
                    [[m["engine"], f"{m['scene built MB']:.0f}", f"{m['after 3 F12 MB']:.0f}"]
                     for m in result["memory"]]))
    out = Path(OPTIONS.out)
    out.mkdir(parents=True, exist_ok=True)
    name = "bench_frame_overhead.json" if Path(OPTIONS.repo).resolve() == Path(__file__).resolve().parent.parent \
        else f"bench_frame_overhead_{Path(OPTIONS.repo).name}.json"
    (out / name).write_text(json.dumps(result, indent=2))
    print(f"\nwrote {out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
