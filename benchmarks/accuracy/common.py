"""Helpers shared by the accuracy studies: cameras, meshes, timing, the GPU sync and Markdown tables."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import bpy
import gpu

REPO = Path(__file__).resolve().parent.parent.parent


def gpu_sync(texture) -> None:
    """Wait for the GPU: a one-texel read-back of `texture`, so a timed draw is finished, not queued.

    The benchmark's own copy of the frame graph's pass sync (which is private to the add-on);
    the framebuffer is made per call, as there, since framebuffers belong to a GPU context."""
    if texture.format.startswith("DEPTH"):
        framebuffer = gpu.types.GPUFrameBuffer(depth_slot=texture)
        with framebuffer.bind():
            framebuffer.read_depth(0, 0, 1, 1)
    else:
        framebuffer = gpu.types.GPUFrameBuffer(color_slots=(texture,))
        with framebuffer.bind():
            framebuffer.read_color(0, 0, 1, 1, 4, 0, "FLOAT")


def top_camera(scene, name: str, ortho_scale: float, height: float):
    """The scene's camera: orthographic, `height` above the origin, looking straight down."""
    data = bpy.data.cameras.new(name)
    data.type, data.ortho_scale = "ORTHO", ortho_scale
    camera = bpy.data.objects.new(name, data)
    camera.location = (0.0, 0.0, height)
    scene.collection.objects.link(camera)
    scene.camera = camera
    return camera


def icosphere(subdivisions: int):
    """A smooth-shaded unit icosphere mesh (with UVs)."""
    import bmesh

    mesh = bpy.data.meshes.new(f"accuracy_ico_{subdivisions}")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=1.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def timed_median(function, repeats: int) -> float:
    """Median wall-clock ms of `repeats` calls of `function`."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def markdown_table(header, rows) -> list[str]:
    """A Markdown table's lines: the header, its rule, one line per row of cells."""
    return [f"| {' | '.join(header)} |", "|" + "---|" * len(header)] + [
        f"| {' | '.join(str(cell) for cell in row)} |" for row in rows]


def default_mark(row: dict) -> str:
    return " **(default)**" if row["default"] else ""
