"""What accuracy costs in time: run the accuracy studies and write their report.

    .venv/bin/python benchmarks/accuracy/run.py [--out report] [--studies lighting,blur,tessellation,shadows,cascades]
                                                [--size 1920x1080] [--sigma 3] [--frames 7] [--quick]
    blender -b --python benchmarks/accuracy/run.py -- [same args]

(`python -m benchmarks.accuracy` from the repository root is the same; `--sections` is an alias of
`--studies`.) Every study is a module of this package (see its __init__); this runner parses the
arguments, sets up Blender and its GPU context, runs the chosen studies in the order of STUDIES and
writes, per study, OUT/<name>.json, OUT/<name>.md and its plot (OUT/<name>_accuracy.png), prints
its table, and at the end writes OUT/index.md: the machine, then every study's table and plot.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
if sys.path and sys.path[0] and Path(sys.path[0]).resolve() == HERE:
    sys.path.pop(0)  # run as a script: keep the study modules (blur, shadows, plot ...) off the top level
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402
import gpu  # noqa: E402
import numpy as np  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from benchmarks.accuracy import antialiasing, blur, cascades, lighting, outlines, shadows, tessellation  # noqa: E402
from benchmarks.accuracy.plot import display_to_linear  # noqa: E402

STUDIES = (lighting, blur, tessellation, shadows, cascades, outlines, antialiasing)  # the order they run in and appear in index.md
BY_NAME = {study.NAME: study for study in STUDIES}


def parse_args(argv: list[str]) -> argparse.Namespace:
    if "--" in argv:  # under `blender -b --python benchmarks/accuracy/run.py -- args`
        argv = argv[argv.index("--") + 1:]
    parser = argparse.ArgumentParser(prog="benchmarks/accuracy/run.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "report"), help="output folder (default: report/)")
    parser.add_argument("--size", default="1920x1080", help="WxH of the blur study's image (default: 1920x1080)")
    parser.add_argument("--sigma", type=float, default=3.0, help="the blur study's sigma in pixels (default: 3)")
    parser.add_argument("--frames", type=int, default=7, help="timed frames per measurement (default: 7)")
    parser.add_argument("--studies", "--sections", dest="studies", default=",".join(BY_NAME),
                        help=f"comma-separated, run in this order: {', '.join(BY_NAME)} (default: all)")
    parser.add_argument("--quick", action="store_true", help="a small configuration (CI): few settings, small images")
    args = parser.parse_args(argv)
    try:
        args.width, args.height = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        parser.error(f"--size must look like 1920x1080, got '{args.size}'")
    args.studies = [name.strip() for name in args.studies.split(",") if name.strip()]
    unknown = [name for name in args.studies if name not in BY_NAME]
    if unknown or not args.studies:
        parser.error(f"unknown studies {', '.join(unknown) or '(none given)'}; choose from {', '.join(BY_NAME)}")
    return args


def machine_description() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            cpu = next((line.split(":", 1)[1].strip() for line in info if line.startswith("model name")), cpu)
    except OSError:
        pass
    return (f"{gpu.platform.renderer_get()} ({gpu.platform.version_get()}), {cpu}, {os.cpu_count()} cores, "
            f"Blender {bpy.app.version_string}")


_plot_scene = None


def plot_scene():
    """A scene of the runner's own, with default colour management, to save the plots through."""
    global _plot_scene
    if _plot_scene is None:
        _plot_scene = bpy.data.scenes.new("accuracy_plots")
    return _plot_scene


def save_plot(canvas: np.ndarray, path: Path, scene) -> None:
    """A display-referred plot saved through the Standard view transform, so its colours are kept."""
    rgba = np.concatenate([display_to_linear(canvas), np.ones(canvas.shape[:2] + (1,))], axis=-1)
    previous = scene.view_settings.view_transform, scene.view_settings.look
    scene.view_settings.view_transform, scene.view_settings.look = "Standard", "None"
    try:
        sd.image_io.save_png(rgba, path, scene)
    finally:
        scene.view_settings.view_transform, scene.view_settings.look = previous


def write_study(out: Path, study, summary: dict) -> None:
    """OUT/<name>.json and OUT/<name>.md, the study's plot if it has one, and its table on stdout."""
    text = study.markdown(summary)
    (out / f"{study.NAME}.json").write_text(json.dumps(summary, indent=2))
    (out / f"{study.NAME}.md").write_text(text)
    if study.PLOT:
        save_plot(study.plot(summary), out / study.PLOT, plot_scene())
    print(text)


def write_index(out: Path, studies: list, args) -> None:
    """OUT/index.md: the machine, then every study's table, with links to the plots."""
    lines = ["# What accuracy costs in time", "",
             f"Measured on: {machine_description()}{' (quick configuration)' if args.quick else ''}.",
             "The numbers are for this machine; run `benchmarks/accuracy/run.py` on yours.", ""]
    for study in studies:
        lines.append((out / f"{study.NAME}.md").read_text())
        if study.PLOT:
            lines += [f"![{study.NAME}]({study.PLOT})", ""]
    (out / "index.md").write_text("\n".join(lines))


def main(argv: list[str]) -> int:
    args = parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    studies = [BY_NAME[name] for name in args.studies]
    sd.register()
    try:
        sd.blender.gpu_context.ensure()
        for study in studies:
            write_study(out, study, study.run(args, out))
        write_index(out, studies, args)
    finally:
        sd.unregister()
    print(f"wrote the report to {out} (index.md)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as error:
        print(f"benchmarks/accuracy/run.py: error: {error}", file=sys.stderr)
        raise
