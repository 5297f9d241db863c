"""Frames rendered as a render farm renders them equal the same frames of an animation render: an animated
scene (a wave, a keyed cel object with an outline, a keyed shadow-casting sun, the blur, 4 samples) saved
to a .blend; in a fresh process the whole range as `blender -b FILE -S SCENE -a` does, then each frame
alone as `-f N` does, in two more fresh processes, each taking its frames in reverse order. Every pass of
every frame (multilayer EXR, ZIP) is compared bit for bit: the engine keeps no state between frames that
changes a frame, so any frame range on any worker, in any order, makes the same files."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import bpy
import numpy as np
from helpers.paths import REPO
from helpers.exr import read_passes
from helpers.scenes import sphere, sun
from helpers.renders import multilayer_exr

from shaderdemo_addon.blender.demos import add_camera, add_plane

FRAMES = 4
FARM = ([4, 2], [3, 1])  # two workers, each given its frames last first
PASSES = ("Combined", "Depth", "Shadow", "Outline")

# A farm worker: a fresh Blender that opens the file and renders a scene's frames, through Blender's
# render pipeline as the command line does (-a: the scene's range; -f N: RE_RenderAnim of N to N).
WORKER = """
import sys
sys.path.insert(0, {repo!r})
import bpy
import shaderdemo_addon
shaderdemo_addon.register()
blend, scene_name, output, frames = sys.argv[1:5]
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.data.scenes[scene_name]
scene.render.filepath = output  # -o
with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
    if frames == "all":  # -a
        bpy.ops.render.render(animation=True)
    else:
        for frame in map(int, frames.split(",")):  # -f N -f M ...: each frame alone
            scene.frame_start = scene.frame_end = frame
            bpy.ops.render.render(animation=True)
print("WORKER DONE", frames)
"""


def animated_scene(scene):
    """64 x 48, frames 1-4: a waving floor that receives shadows, a cel ball with a hull outline moving
    across it (keyed), a shadowed sun turning and brightening (keyed), the blur, 4 samples; the view
    layer asks for Depth, Shadow and Outline."""
    render = scene.render
    render.resolution_x, render.resolution_y = 64, 48
    scene.frame_start, scene.frame_end = 1, FRAMES
    scene.shaderdemo.sampling.render_samples = 4
    scene.shaderdemo.blur.enabled = True
    scene.shaderdemo.blur.sigma = 1.0
    add_camera(scene, (0.0, -6.5, 6.5), (0.0, 0.6, 0.2))
    floor = add_plane(scene, "Water", size=8.0, color=(0.25, 0.55, 0.9, 1.0), subdivisions=31)
    floor.data.shade_smooth()
    wave = floor.shaderdemo.wave
    wave.enabled, wave.height, wave.length, wave.speed, wave.direction = True, 0.25, 2.5, 2.0, "CROSSED"
    ball = sphere(scene, "Ball", radius=0.8, segments=32, rings=16, color=(0.95, 0.45, 0.2, 1.0))
    ball.shaderdemo.shading_model = "CEL"
    outline = ball.shaderdemo.outline
    outline.enabled, outline.color, outline.width_mode, outline.width = True, (0.1, 0.0, 0.0), "PIXELS", 2.0
    key = sun(scene, "Key", (1.0, 0.95, 0.9), (0.5, -0.4, 0.8), 0.8, shadow=True)
    for frame, x, angle, energy in ((1, -1.5, -0.4, 0.8), (FRAMES, 1.5, -0.8, 1.4)):
        ball.location = (x, 0.3 * x, 1.3)
        ball.keyframe_insert("location", frame=frame)
        key.rotation_euler = (0.5, angle, 0.0)
        key.keyframe_insert("rotation_euler", frame=frame)
        key.data.energy = energy
        key.data.keyframe_insert("energy", frame=frame)
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_shadow = True
    layer.shaderdemo.use_pass_outline = True
    scene.frame_set(1)
    return ball, key


def work(blend: Path, scene_name: str, output: Path, frames: str) -> None:
    code = WORKER.format(repo=str(REPO))
    result = subprocess.run([sys.executable, "-c", code, str(blend), scene_name, str(output), frames],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0 and f"WORKER DONE {frames}" in result.stdout, \
        result.stdout[-2000:] + result.stderr[-3000:]


def test_frames_rendered_alone_in_any_order_equal_the_animations(addon, scene, tmp_path):
    ball, key = animated_scene(scene)
    multilayer_exr(scene, tmp_path / "unused")  # ZIP multilayer EXR; each worker sets its own output path
    blend = tmp_path / "farm.blend"
    actions = [ball.animation_data.action, key.animation_data.action, key.data.animation_data.action]
    try:
        bpy.data.libraries.write(str(blend), {scene}, fake_user=True)
    finally:
        bpy.data.batch_remove(actions)  # (the scene fixture removes the rest)
    work(blend, scene.name, tmp_path / "animation" / "frame_", "all")
    for index, frames in enumerate(FARM):
        work(blend, scene.name, tmp_path / f"worker{index}" / "frame_", ",".join(map(str, frames)))

    animation = {n: read_passes(tmp_path / "animation" / f"frame_{n:04d}.exr") for n in range(1, FRAMES + 1)}
    for index, frames in enumerate(FARM):
        for n in frames:
            alone = read_passes(tmp_path / f"worker{index}" / f"frame_{n:04d}.exr")
            assert set(alone) == set(animation[n]) == {("ViewLayer", p) for p in PASSES}
            for key_, pixels in alone.items():
                difference = np.abs(pixels - animation[n][key_])
                assert np.array_equal(pixels, animation[n][key_]), (n, key_, float(difference.max()),
                                                                    int((difference > 0).sum()))
    # the frames differ from each other (the wave, the ball, the sun): equal files are not one frame again
    combined = [animation[n]["ViewLayer", "Combined"] for n in range(1, FRAMES + 1)]
    assert all(np.abs(a - b).max() > 0.05 for a, b in zip(combined, combined[1:]))
    outline = [animation[n]["ViewLayer", "Outline"][..., 3] > 0.5 for n in (1, FRAMES)]
    assert outline[0].sum() > 20 and not np.array_equal(*outline)  # the outlined ball moved
    for n in range(1, FRAMES + 1):  # the ball's shadow is on the floor in every frame
        assert (animation[n]["ViewLayer", "Shadow"][..., 0] < 0.1).sum() > 10, n
    assert math.isfinite(float(np.max(animation[1]["ViewLayer", "Depth"])))
