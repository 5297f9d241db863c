"""This checkout's add-on against another's (the "before", e.g. a checkout of main), each in processes of
its own (a process imports one checkout's add-on), in interleaved rounds: what bench_light_terms.py and
bench_principled.py share. The script runs itself with `--child REPO` for one process's measurement,
which prints one `RESULT <json>` line."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
RESULT = "RESULT "


def arguments(doc: str, argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--before", help="another checkout's folder: its add-on in the alternate processes")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--child", help=argparse.SUPPRESS)
    return parser.parse_args(argv)


def print_child_result(run_one, args: argparse.Namespace) -> bool:
    """In a child process (--child REPO): print run_one(repo, frames, size) as its RESULT line; False in
    the parent."""
    if not args.child:
        return False
    print(RESULT + json.dumps(run_one(args.child, args.frames, args.size)), flush=True)
    return True


def checkouts(args: argparse.Namespace) -> dict[str, str]:
    return {"after": str(REPO)} if not args.before else {"before": args.before, "after": str(REPO)}


def rounds(script: str, args: argparse.Namespace):
    """(round index, checkout name, its child's result) for every round, the checkouts alternating."""
    for round_index in range(args.rounds):
        for name, repo in checkouts(args).items():
            done = subprocess.run([sys.executable, script, "--child", repo, "--frames", str(args.frames),
                                   "--size", str(args.size)], capture_output=True, text=True, check=True)
            line = next(l for l in done.stdout.splitlines() if l.startswith(RESULT))
            yield round_index, name, json.loads(line[len(RESULT):])


def write_json(args: argparse.Namespace, name: str, data: dict) -> None:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / name).write_text(json.dumps(data, indent=2))


def collect(script: str, args: argparse.Namespace) -> dict[str, list]:
    """Every round's child results by checkout name, each printed as it arrives."""
    runs: dict[str, list] = {name: [] for name in checkouts(args)}
    for round_index, name, result in rounds(script, args):
        runs[name].append(result)
        print(f"round {round_index + 1} {name}: {result}", flush=True)
    return runs


def camera_scene(bpy, name: str, size: int, location, rotation):
    """A new Shader Demo scene in the Blender units at 1 sample, `size` pixels square, with a camera at
    `location` turned by the Euler angles `rotation`."""
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.shaderdemo.light_units = "BLENDER"
    scene.shaderdemo.sampling.render_samples = 1
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location, camera.rotation_euler = location, rotation
    scene.collection.objects.link(camera)
    scene.camera = camera
    return scene
