"""Live shader editing benchmark: what the per-frame change check costs.

    .venv/bin/python benchmarks/bench_shader_reload.py [--out DIR] [--files 30] [--checks 1000] [--rounds 7]

A real shader is compiled from FILES files (fullscreen_vert.glsl, a fragment body and the
FILES - 2 include files it includes), so the shader cache watches FILES files. Then, per
configuration, the median over ROUNDS rounds of CHECKS back-to-back checks, in microseconds per
check:
- packaged only: no user folder, every file in the add-on's folder (one stat per file);
- user folder, all copied: every file overridden there (one stat per file);
- user folder, none copied: the folder is set but holds none of them (two stats per file);
- whole begin_frame: what a frame pays before drawing (preference and environment variable read,
  folder test, the check, the frame's lists), user folder with all files;
and, for scale, one render_image of a small scene and the rebuild of the FILES-file shader after
an edit (detection + recompile), in milliseconds. Prints a table and writes DIR/bench_shader_reload.json.
The add-on's glsl folder is not touched: the "packaged" files live in a temporary folder the
shader loader is pointed at for the run (glsl_source.set_packaged_folder).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402,F401  (bpy first: starts Blender, makes gpu importable)
import gpu  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.blender import shader_reload
from shaderdemo_addon.draw import shaders  # noqa: E402
from shaderdemo_addon.core import glsl_source  # noqa: E402
from shaderdemo_addon.draw.fullscreen import fullscreen_shader_info  # noqa: E402


def write_shader_files(folder: Path, files: int) -> None:
    """fullscreen_vert.glsl, bench_frag.glsl and files - 2 libraries it includes."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(glsl_source.PACKAGED["fullscreen_vert.glsl"], folder / "fullscreen_vert.glsl")
    libraries = [f"bench_lib_{i:02d}.glsl" for i in range(files - 2)]
    for i, name in enumerate(libraries):
        (folder / name).write_text(f"/* library {i} */\nfloat bench_term_{i}(float x)\n{{\n  return x * {i + 1}.0;\n}}\n")
    body = "".join(f'#include "{name}"\n' for name in libraries)
    body += "void main()\n{\n  float sum = 0.0;\n"
    body += "".join(f"  sum += bench_term_{i}(1.0);\n" for i in range(len(libraries)))
    body += "  out_color = vec4(sum);\n}\n"
    (folder / "bench_frag.glsl").write_text(body)


def per_check_us(cache, checks: int, rounds: int) -> list[float]:
    samples = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(checks):
            cache.check_files()
        samples.append((time.perf_counter() - start) / checks * 1e6)
    return samples


def per_begin_frame_us(cache, checks: int, rounds: int) -> list[float]:
    samples = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(checks):
            shader_reload.begin_frame(cache, "RENDER")
        samples.append((time.perf_counter() - start) / checks * 1e6)
    return samples


def small_scene():
    scene = sd.demos.demo_scene("DIRECTIONAL_LIGHTS")
    return scene


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--files", type=int, default=30)
    parser.add_argument("--checks", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args(argv)
    if args.files < 3:
        parser.error("--files must be at least 3")

    sd.register()
    sd.blender.gpu_context.ensure()
    work = Path(tempfile.mkdtemp(prefix="bench_shader_reload_"))
    packaged, copies, empty = work / "packaged", work / "copies", work / "empty"
    write_shader_files(packaged, args.files)
    shutil.copytree(packaged, copies)
    empty.mkdir()
    os.environ.pop(shader_reload.ENV_VAR, None)
    rows = []
    try:
        glsl_source.set_packaged_folder(packaged)
        cache = shaders.ShaderCache()
        cache.declare("bench", lambda: fullscreen_shader_info("bench_frag.glsl"))
        cache.begin_frame()
        cache.get("bench")
        watched = len(cache.watched_files)
        assert watched == args.files, (watched, args.files)

        configurations = (("packaged only (1 stat per file)", None),
                          ("user folder, all copied (1 stat per file)", copies),
                          ("user folder, none copied (2 stats per file)", empty))
        for label, folder in configurations:
            glsl_source.set_user_folder(folder)
            cache.check_files()  # the switch itself is a change; measure the steady state
            assert cache.check_files() == []
            samples = per_check_us(cache, args.checks, args.rounds)
            rows.append({"case": label, "us": statistics.median(samples), "min_us": min(samples),
                         "max_us": max(samples)})
            print(f"  {label}: {rows[-1]['us']:.1f} us", flush=True)

        os.environ[shader_reload.ENV_VAR] = str(copies)
        shader_reload.begin_frame(cache, "RENDER")
        samples = per_begin_frame_us(cache, args.checks, args.rounds)
        rows.append({"case": "whole begin_frame, user folder (all copied)", "us": statistics.median(samples),
                     "min_us": min(samples), "max_us": max(samples)})
        print(f"  {rows[-1]['case']}: {rows[-1]['us']:.1f} us", flush=True)

        rebuild_ms = []
        for i in range(args.rounds):  # an edit: detection and recompile of the FILES-file shader
            lib = copies / "bench_lib_00.glsl"
            lib.write_text(lib.read_text().replace("x *", "x * 1.0 *", 1) if i % 2 == 0
                           else lib.read_text().replace("x * 1.0 *", "x *", 1))
            start = time.perf_counter()
            shader_reload.begin_frame(cache, "RENDER")
            cache.get("bench")
            rebuild_ms.append((time.perf_counter() - start) * 1000.0)
            assert cache.compiled_this_frame == ["bench"], cache.compiled_this_frame
        del cache
    finally:
        glsl_source.set_packaged_folder(None)
        os.environ.pop(shader_reload.ENV_VAR, None)
        glsl_source.set_user_folder(None)
        shutil.rmtree(work, ignore_errors=True)

    scene = small_scene()
    sd.render_image(scene, 256, 256)  # compile, upload
    frame_ms = []
    for _ in range(args.rounds):
        start = time.perf_counter()
        sd.render_image(scene, 256, 256)
        frame_ms.append((time.perf_counter() - start) * 1000.0)
    real_files = len(sd.render.renderer.get_renderer().shaders.watched_files)
    sd.unregister()

    frame = statistics.median(frame_ms)
    check = rows[1]["us"]
    print(f"\nShader change check, {args.files} watched files, median of {args.rounds} rounds of "
          f"{args.checks} checks, {gpu.platform.renderer_get()}")
    print("case | us per frame (median) | range")
    print("--- | --- | ---")
    for row in rows:
        print(f"{row['case']} | {row['us']:.1f} | {row['min_us']:.1f}-{row['max_us']:.1f}")
    print(f"\nfor scale: a 256x256 directional_lights frame (render_image) {frame:.1f} ms "
          f"(a {args.files}-file check is {check / 10 / frame:.2f} % of it; that frame's shaders watch {real_files} files); "
          f"an edit's detection + recompile of the {args.files}-file shader {statistics.median(rebuild_ms):.0f} ms")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"files": args.files, "checks": args.checks, "rounds": args.rounds, "gpu": gpu.platform.renderer_get(),
              "rows": rows, "frame_ms_256": frame, "frame_watched_files": real_files,
              "rebuild_ms": statistics.median(rebuild_ms)}
    (out / "bench_shader_reload.json").write_text(json.dumps(result, indent=2))
    print(f"wrote {out / 'bench_shader_reload.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
