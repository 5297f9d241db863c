"""A World baked by Cycles into an equirectangular map of its radiance, for any node tree we do not
read ourselves (the Sky Texture of every type: Cycles and EEVEE share Blender's sky models).

The bake runs in a Blender process of its own (scene/world_bake_job.py): the World and what it uses
are written to a temporary .blend (`bpy.data.libraries.write`), rendered through an equirectangular
camera, and read back. It costs a Blender start and a small Cycles render (benchmarks/
eevee_world_light.py measures it), once per World change: the maps are cached (effects/world).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import bpy
import numpy as np

JOB = Path(__file__).with_name("world_bake_job.py")
BAKE_SAMPLES = 16
BAKE_TIMEOUT = 300.0  # seconds


class BakeError(RuntimeError):
    """The World could not be baked (the message says why)."""


def blender_command(script: Path, args: list[str]) -> list[str]:
    """How to run `script` in a new Blender: the Blender binary in the app, this Python with the bpy
    module otherwise (bpy.app.binary_path is empty there)."""
    binary = bpy.app.binary_path
    if binary and os.path.basename(binary).lower().startswith("blender"):
        return [binary, "--background", "--factory-startup", "--python", str(script), "--", *args]
    return [sys.executable, str(script), "--", *args]


def bake_world(world, width: int, samples: int = BAKE_SAMPLES) -> np.ndarray:
    """(width / 2, width, 3) float64 radiance of `world` (an original bpy World) as Cycles renders it."""
    with tempfile.TemporaryDirectory(prefix="shaderdemo_world_") as folder:
        blend = os.path.join(folder, "world.blend")
        out = os.path.join(folder, "world.npy")
        bpy.data.libraries.write(blend, {world}, path_remap="ABSOLUTE", fake_user=True)
        command = blender_command(JOB, [blend, world.name, out, str(int(width)), str(int(samples))])
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=BAKE_TIMEOUT, check=False)
        except (OSError, subprocess.TimeoutExpired) as error:
            raise BakeError(f"Cycles could not bake World '{world.name}': {error}") from error
        if done.returncode != 0 or not os.path.exists(out):
            tail = (done.stderr or done.stdout or "").strip().splitlines()[-1:]
            raise BakeError(f"Cycles could not bake World '{world.name}' (exit {done.returncode}): {' '.join(tail)}")
        return np.load(out).astype(np.float64)
