"""Saved files keep working: tests/data/settings_v1.blend, saved by Blender 4.2 with version 1's flat
settings (tests/data/make_settings_v1.py), loads with the same settings, keyframes and driver on
version 2's paths and renders the image it rendered then, through render_image, F12 and an
animation render, one after another."""

from __future__ import annotations

import json

import bpy
import numpy as np
from helpers.renders import load_exr, render_to_exr
from helpers.paths import DATA

from shaderdemo_addon.blender import versioning


def value_at(group, path: str):
    """The value of a version-2 path (`blur.sigma`) or an own field on a .shaderdemo group."""
    for part in path.split("."):
        group = getattr(group, part)
    return group


def same(a, b) -> bool:
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float):
        return abs(a - b) <= 1e-6
    return a == b


def curve_paths(owner) -> set[str]:
    from shaderdemo_addon.core import compat

    animation = owner.animation_data
    paths = {c.data_path for c in animation.drivers}
    if animation.action is not None:
        paths |= {c.data_path for c in compat.action_fcurves(animation.action, animation)}
    return paths


def test_a_version_1_file_loads_with_its_settings_keyframes_and_image(addon, tmp_path):
    record = json.loads((DATA / "settings_v1.json").read_text())
    bpy.ops.wm.open_mainfile(filepath=str(DATA / "settings_v1.blend"))
    try:
        scene = bpy.data.scenes["Settings v1"]
        scene.frame_set(record["frame"])
        owners = [(versioning.RENAMED_V2["Scene"], scene, record["scene"]["Settings v1"])]
        owners += [(versioning.RENAMED_V2["Object"], bpy.data.objects[n], v) for n, v in record["objects"].items()]
        owners += [(versioning.RENAMED_V2["Light"], bpy.data.lights[n], v) for n, v in record["lights"].items()]
        checked = 0
        for renamed, owner, saved in owners:
            group = owner.shaderdemo
            assert not set(renamed) & set(group.keys()), "version-1 names left behind"
            assert group[versioning.VERSION_KEY] == versioning.VERSION
            for old, value in saved.items():
                now = value_at(group, renamed.get(old, old))
                now = list(now) if hasattr(now, "__len__") and not isinstance(now, str) else now
                assert same(value, now), (owner.name, old, value, now)
                checked += 1
        assert checked == sum(len(v) for v in record["scene"].values()) + sum(
            len(v) for v in record["objects"].values()) + sum(len(v) for v in record["lights"].values())
        assert checked >= 56  # every setting of version 1, each away from its default
        assert "shaderdemo.blur.sigma" in curve_paths(scene)  # keyframed: 3.0 at frame 5, between 1 and 5
        assert "shaderdemo.wave.height" in curve_paths(bpy.data.objects["Ball"])
        assert "shaderdemo.outline.width" in curve_paths(bpy.data.objects["Ball"])  # the driver
        variable = bpy.data.objects["Ball"].animation_data.drivers[0].driver.variables[0]
        assert variable.targets[0].data_path == "shaderdemo.blur.sigma"
        scene.frame_set(9)  # the keyframes still animate the moved settings
        assert abs(scene.shaderdemo.blur.sigma - 5.0) < 1e-6
        assert abs(bpy.data.objects["Ball"].shaderdemo.outline.width - 0.05) < 1e-6  # the driver: sigma x 0.01
        scene.frame_set(record["frame"])
        scene.shaderdemo.sampling.render_samples = 1  # version 1 drew one sample (new files default to 8)
        image = addon.render_image(scene, 64, 64)
        expected = np.load(DATA / "settings_v1.npy")
        assert np.abs(image - expected).max() <= 1e-6, np.abs(image - expected).max()
        f12 = render_to_exr(scene, tmp_path / "f12.exr", as_active=True)  # the file's own 64 x 64
        assert np.abs(f12 - expected).max() <= 1e-6
        scene.render.filepath = str(tmp_path / "frame_")
        scene.frame_start, scene.frame_end, scene.frame_step = 1, 9, 4  # frames 1, 5, 9
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(animation=True)
        frames = {n: load_exr(tmp_path / f"frame_{n:04d}.exr") for n in (1, 5, 9)}
        assert np.abs(frames[5] - expected).max() <= 1e-6
        for n in (1, 9):  # the animation moves; each of its frames is what a script renders at that frame
            assert np.abs(frames[n] - expected).max() > 0.01, n
            scene.frame_set(n)
            assert abs(scene.shaderdemo.blur.sigma - {1: 1.0, 9: 5.0}[n]) < 1e-6  # its keyframes, moved
            assert np.abs(addon.render_image(scene, 64, 64) - frames[n]).max() <= 1e-6, n
        scene.frame_set(record["frame"])
        assert versioning.migrate_file()["owners"] == 0  # once done, a second load does nothing
    finally:
        bpy.ops.wm.read_homefile(use_factory_startup=True)  # the file the process started with (test_light_units)
