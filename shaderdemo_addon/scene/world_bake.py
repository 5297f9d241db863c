"""A World baked by Cycles into an equirectangular map of its radiance, for any node tree we do not
read ourselves (the Sky Texture of every type: Cycles and EEVEE share Blender's sky models).

The bake runs in a Blender process of its own (scene/world_bake_job.py): the World and what it uses
are written to a temporary .blend (`bpy.data.libraries.write`), rendered through an equirectangular
camera, and read back. It costs a Blender start and a small Cycles render (benchmarks/
eevee_world_light.py measures it), once per World change: the maps are cached (effects/world). A
viewport does not wait for it (BakeJob.poll); F12 does.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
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


class BakeJob:
    """One bake running in its own Blender process: poll() while it runs (a viewport draws on meanwhile),
    wait() for it (F12), cancel() to stop it. Its output goes to a file, not a pipe: a pipe that nobody
    reads fills up and stops the process."""

    def __init__(self, world, width: int, samples: int = BAKE_SAMPLES) -> None:
        self.world_name = world.name
        self.started = time.monotonic()
        self.folder = tempfile.mkdtemp(prefix="shaderdemo_world_")
        blend = os.path.join(self.folder, "world.blend")
        self.out = os.path.join(self.folder, "world.npy")
        self.log_path = os.path.join(self.folder, "bake.log")
        self.process = None
        try:
            bpy.data.libraries.write(blend, {world}, path_remap="ABSOLUTE", fake_user=True)
            command = blender_command(JOB, [blend, world.name, self.out, str(int(width)), str(int(samples))])
            with open(self.log_path, "w") as log:
                self.process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, text=True)
        except OSError as error:
            self.cancel()
            raise BakeError(f"Cycles could not bake World '{world.name}': {error}") from error

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None \
            and time.monotonic() - self.started < BAKE_TIMEOUT

    def poll(self) -> np.ndarray | None:
        """The World's radiance once the bake has ended, None while it runs; BakeError if it failed."""
        return None if self.running() else self.wait()

    def wait(self) -> np.ndarray:
        """(width / 2, width, 3) float64 radiance, waiting for the process to end."""
        try:
            code = self.process.wait(timeout=max(BAKE_TIMEOUT - (time.monotonic() - self.started), 0.0))
        except subprocess.TimeoutExpired as error:
            self.cancel()
            raise BakeError(f"Cycles could not bake World '{self.world_name}': {error}") from error
        try:
            if code != 0 or not os.path.exists(self.out):
                with open(self.log_path) as log:
                    tail = log.read().strip().splitlines()[-1:]
                raise BakeError(f"Cycles could not bake World '{self.world_name}' (exit {code}): {' '.join(tail)}")
            return np.load(self.out).astype(np.float64)
        finally:
            self.cancel()

    def cancel(self) -> None:
        """Stop the process if it runs and remove its files."""
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.folder, ignore_errors=True)

