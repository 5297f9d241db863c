"""Render every demo scene (or the scenes of a .blend) to PNGs (or multilayer EXRs), a contact sheet and a timing table.

    python scripts/render_all.py [--out DIR] [--size WxH] [--blend FILE] [--demos a,b,...] [--frames N] [--stages]
                                 [--format PNG|EXR] [--exr-codec CODEC]
    blender -b [FILE] --python scripts/render_all.py -- [same args]

--format EXR writes each scene through Blender's own render pipeline (F12, the scene's output set to a
32-bit multilayer EXR): every view layer that renders, with the passes it asks for, every view in one file.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
EXR_CODECS = ["ZIP", "NONE", "PIZ", "DWAA", "DWAB", "ZIPS", "RLE", "PXR24", "B44", "B44A"]  # Blender's, 4.2-5.0


def parse_args(argv: list[str]) -> argparse.Namespace:
    if "--" in argv:  # under `blender -b ... --python render_all.py -- args`
        argv = argv[argv.index("--") + 1:]
    elif argv and argv[0].endswith(".py"):
        argv = argv[1:]
    parser = argparse.ArgumentParser(prog="render_all.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out"), help="output folder (default: out/)")
    parser.add_argument("--size", default="960x540", help="WxH in pixels (default: 960x540)")
    parser.add_argument("--blend", help="render this file's Shader Demo scenes instead of the built-in demos")
    parser.add_argument("--demos", help="comma-separated demo names (default: all)")
    parser.add_argument("--frames", type=int, default=5, help="timed frames per demo after one warm-up (default: 5)")
    parser.add_argument("--stages", action="store_true",
                        help="also write every intermediate stage of each demo (pass inspector) and a sheet per demo")
    parser.add_argument("--format", default="PNG", type=str.upper, choices=["PNG", "EXR"],
                        help="PNG (default): the image; EXR: a multilayer EXR of F12 with the view layers' passes")
    parser.add_argument("--exr-codec", default="ZIP", type=str.upper, choices=EXR_CODECS,
                        help="the EXR's codec (default: ZIP, Blender's default, lossless; DWAA/DWAB are lossy)")
    args = parser.parse_args(argv)
    try:
        width, height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        parser.error(f"--size must look like 960x540, got '{args.size}'")
    args.width, args.height = width, height
    return args


def load_addon():
    """The registered Shader Demo package: an installed extension if Blender has one, else this repo's."""
    import bpy

    for engine in bpy.types.RenderEngine.__subclasses__():
        if getattr(engine, "bl_idname", "") == "SHADERDEMO" and getattr(engine, "is_registered", False):
            return sys.modules[engine.__module__.rsplit(".", 2)[0]]  # <package>.blender.engine
    sys.path.insert(0, str(REPO))
    import shaderdemo_addon

    shaderdemo_addon.register()
    return shaderdemo_addon


def scenes_to_render(args, addon) -> list[tuple[str, object]]:
    import bpy

    from_file = args.blend or bpy.data.filepath
    if args.blend:
        bpy.ops.wm.open_mainfile(filepath=args.blend)
    if from_file:
        scenes = [s for s in bpy.data.scenes if s.render.engine == "SHADERDEMO"] or [bpy.context.scene]
        wanted = set(args.demos.split(",")) if args.demos else None
        return [(s.name, s) for s in scenes if wanted is None or s.name in wanted]
    demos = addon.demos
    ids = [demos.demo_id_from_slug(name) for name in args.demos.split(",")] if args.demos else list(demos.DEMOS)
    return [(demos.slug(demo_id), demos.demo_scene(demo_id)) for demo_id in ids]


def file_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    import bpy

    addon = load_addon()
    from_name = addon.__name__
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"render_all: Shader Demo ({from_name}) -> {out}  {args.width}x{args.height}", flush=True)
    jobs = scenes_to_render(args, addon)
    if not jobs:
        raise RuntimeError("nothing to render: no demo or Shader Demo scene matched")
    timings, tiles = {}, []
    for index, (name, scene) in enumerate(jobs, 1):
        print(f"[{index}/{len(jobs)}] {name} ...", end=" ", flush=True)
        start = time.perf_counter()
        image = addon.render_image(scene, args.width, args.height)  # warm-up: extraction, compiles
        first_ms = (time.perf_counter() - start) * 1000.0
        frames = []
        for _ in range(max(1, args.frames)):
            image = addon.render_image(scene, args.width, args.height)
            frames.append(addon.last_frame_stats())
        stats = frames[-1]
        if args.format == "EXR":
            path, written = write_exr(addon, scene, out / f"{file_name(name)}.exr", args)
        else:
            path, written = out / f"{file_name(name)}.png", {}
            addon.image_io.save_png(image, path, scene)
        tiles.append((name, image))
        timings[name] = {
            "scene": scene.name, "size": stats["size"], "passes": stats["passes"],
            "pass_ms_median": {p: statistics.median(f["ms"][p] for f in frames) for p in stats["passes"]},
            "frame_ms_median": statistics.median(f["total_ms"] for f in frames),
            "first_frame_ms": first_ms, "triangles": stats["triangles"], "draw_calls": stats["draw_calls"],
            "texture_bytes": sum(t["bytes"] for t in stats["textures"]), "frames_timed": len(frames),
            "skipped": stats["skipped"], "warnings": stats["warnings"], "file": path.name, **written,
        }
        print(f"{timings[name]['frame_ms_median']:.1f} ms  -> {path.name}", flush=True)
        if args.stages:
            write_stages(addon, scene, name, out, args.width, args.height, image)

    sheet_scene = jobs[0][1]
    sheet_path = out / "contact_sheet.png"
    addon.image_io.save_png(addon.image_io.contact_sheet(tiles), sheet_path, sheet_scene)
    import gpu

    report = {"machine": {"gpu": gpu.platform.renderer_get(), "gl": gpu.platform.version_get(),
                          "blender": bpy.app.version_string}, "demos": timings}
    (out / "timings.json").write_text(json.dumps(report, indent=2))
    print_table(timings)
    print(f"render_all: wrote {len(jobs)} {'multilayer EXRs' if args.format == 'EXR' else 'images'}, "
          f"{sheet_path.name} and timings.json to {out}")
    return 0


def written_layers(addon, scene, context_layer) -> dict[str, dict[str, str]]:
    """{view layer: {pass: its channel letters}} of a multilayer EXR of `scene`: each view layer F12 renders
    (only the context's with Single Layer), with the passes the engine registers for it (Combined, what the
    layer asks for that Shader Demo makes, Combined_<group>, Shadow_<light>), channels named
    `<view layer>.<pass>.<letter>` in the file."""
    import importlib

    render_passes = importlib.import_module(f"{addon.__name__}.scene.render_passes")
    layers = [context_layer] if scene.render.use_single_layer else [v for v in scene.view_layers if v.use]
    return {layer.name: {f.name: f.channels for f in render_passes.registered_passes(layer, scene)}
            for layer in layers}


def write_exr(addon, scene, path: Path, args) -> tuple[Path, dict]:
    """F12 of `scene` at the asked size into `path` as Blender writes it (bpy.ops.render.render(write_still=True),
    the output set to a 32-bit multilayer EXR with --exr-codec, every view in one file); the scene's own
    settings are put back after. Returns the path and what DIR/timings.json says of the file."""
    import bpy

    render = scene.render
    settings = render.image_settings
    context_layer = bpy.context.view_layer if scene == bpy.context.scene else scene.view_layers[0]
    changes = [(render, "resolution_x", args.width), (render, "resolution_y", args.height),
               (render, "resolution_percentage", 100), (render, "filepath", str(path)),
               (render, "use_file_extension", True)]
    if hasattr(settings, "media_type"):  # 5.0: the media type chooses multilayer; before: the file format
        changes.append((settings, "media_type", "MULTI_LAYER_IMAGE"))
    changes += [(settings, "file_format", "OPEN_EXR_MULTILAYER"), (settings, "color_depth", "32"),
                (settings, "exr_codec", args.exr_codec), (settings, "views_format", "MULTIVIEW")]
    previous = [(owner, name, getattr(owner, name)) for owner, name, _ in changes]
    try:
        for owner, name, value in changes:
            setattr(owner, name, value)
        with bpy.context.temp_override(scene=scene, view_layer=context_layer):
            result = bpy.ops.render.render(write_still=True)
        if result != {"FINISHED"} or not path.is_file():
            raise RuntimeError(f"F12 of '{scene.name}' wrote no {path.name}")
        views = [v.name for v in render.views if v.use and (render.views_format != "STEREO_3D" or
                                                           v.name in ("left", "right"))] if render.use_multiview else []
        written = {"format": "OPEN_EXR_MULTILAYER", "exr_codec": args.exr_codec, "frame": scene.frame_current,
                   "views": views, "layers": written_layers(addon, scene, context_layer)}
    finally:
        for owner, name, value in previous:
            setattr(owner, name, value)
    return path, written


def write_stages(addon, scene, name: str, out: Path, width: int, height: int, final) -> None:
    """Every stage the frame produced, as DIR/<demo>/<stage>.png, and DIR/<demo>/contact_sheet.png."""
    from shaderdemo_addon.effects.inspector import STAGES

    folder = out / file_name(name)
    folder.mkdir(parents=True, exist_ok=True)
    props = scene.shaderdemo
    previous = props.inspector.stage
    tiles = [("final", final)]
    try:
        for stage in addon.last_frame_stats()["stages"][1:]:
            props.inspector.stage = stage
            image = addon.render_image(scene, width, height)
            addon.image_io.save_png(image, folder / f"{stage.lower()}.png", scene)
            tiles.append((STAGES[stage].label, image))
    finally:
        props.inspector.stage = previous
    addon.image_io.save_png(final, folder / "final.png", scene)
    addon.image_io.save_png(addon.image_io.contact_sheet(tiles), folder / "contact_sheet.png", scene)
    print(f"      stages: {', '.join(label for label, _ in tiles)} -> {folder.name}/", flush=True)


def print_table(timings: dict) -> None:
    rows = [("demo", "size", "triangles", "frame ms", "passes (median ms)")]
    for name, t in timings.items():
        passes = ", ".join(f"{p} {ms:.1f}" for p, ms in t["pass_ms_median"].items())
        rows.append((name, "x".join(map(str, t["size"])), f"{t['triangles']:,}", f"{t['frame_ms_median']:.1f}", passes))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for i, row in enumerate(rows):
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)))
        if i == 0:
            print("  ".join("-" * w for w in widths))


if __name__ == "__main__":
    try:
        code = main(sys.argv)
    except Exception as error:  # one line for the user; the farm log keeps the exit code
        print(f"render_all: error: {error}", file=sys.stderr)
        code = 1
    sys.exit(code)
