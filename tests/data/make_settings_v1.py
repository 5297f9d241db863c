"""Make tests/data/settings_v1.blend: a file saved with the flat settings of Shader Demo 0.1.0
(`Scene.shaderdemo.blur_sigma`, ... before the settings were grouped per effect), with every
setting away from its default, keyframes and a driver on them, and what it renders.

This script ran once, with the add-on at commit 433151e (Blender 4.2.23, so that 4.2, 4.5 and
5.0 all open the file); it is kept as the record of how the fixture was made, and only runs
against that commit's property paths:

    .venv-4.2.23/bin/python tests/data/make_settings_v1.py     # then .venv-4.5.17 and .venv: compare

It writes, under 4.2, settings_v1.blend and settings_v1.json (every setting's value by its old
path at frame 5, the keyframed and driven paths), and settings_v1.npy (the 64x64 image rendered
at frame 5; 4.5.17 and 5.0.1 render the 4.2 file to the same image, largest difference 0.0).
settings_v1.npy was rendered again (4.2.23, the same steps as render_saved_file) when the hull
outline got its mitre limit and depth offset (its Ball is outlined): the file is unchanged.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import shaderdemo_addon  # noqa: E402

FRAME = 5
KEEP = {"inspect_stage": "FINAL", "inspect_shadow_map": 1, "triangle_budget": 5_000_000}


def away_from_default(group) -> None:
    """Every property of a settings group set to a value that is not its default (within range)."""
    for prop in group.bl_rna.properties:
        name = prop.identifier
        if name in ("rna_type", "name") or prop.is_readonly:
            continue
        if name in KEEP:
            setattr(group, name, KEEP[name])
        elif prop.type == "BOOLEAN":
            setattr(group, name, not prop.default)
        elif prop.type == "ENUM":
            items = [item.identifier for item in prop.enum_items]
            setattr(group, name, next(i for i in reversed(items) if i != prop.default))
        elif prop.type == "INT":
            setattr(group, name, min(prop.hard_max, max(prop.hard_min, prop.default + 1)))
        elif prop.type == "FLOAT":
            size = prop.array_length
            default = list(prop.default_array) if size else [prop.default]
            top = min(prop.soft_max, prop.hard_max)
            value = [min(top, max(prop.hard_min, 0.6 * d + 0.15 * top + 0.01 * (i + 1))) for i, d in enumerate(default)]
            setattr(group, name, value if size else value[0])


def values(group) -> dict:
    out = {}
    for prop in group.bl_rna.properties:
        name = prop.identifier
        if name in ("rna_type", "name"):
            continue
        value = getattr(group, name)
        out[name] = list(value) if hasattr(value, "__len__") and not isinstance(value, str) else value
    return out


def render_saved_file() -> None:
    """4.5 and 5.0: what today's add-on renders from the file 4.2 saved."""
    bpy.ops.wm.open_mainfile(filepath=str(HERE / "settings_v1.blend"))
    scene = bpy.data.scenes["Settings v1"]
    scene.frame_set(FRAME)
    save_image(scene)


def save_image(scene) -> None:
    """4.2 saves the image; 4.5 and 5.0 say how far theirs is from it (0.0 on llvmpipe)."""
    image = shaderdemo_addon.render_image(scene, 64, 64).astype(np.float32)
    path = HERE / "settings_v1.npy"
    if bpy.app.version[:2] == (4, 2):
        np.save(path, image)
    else:
        print("settings_v1: largest difference from 4.2's image", float(np.abs(image - np.load(path)).max()))
    print("settings_v1:", bpy.app.version_string, "passes", shaderdemo_addon.last_frame_stats()["passes"])


def main() -> None:
    shaderdemo_addon.register()
    shaderdemo_addon.blender.gpu_context.ensure()
    if bpy.app.version[:2] != (4, 2):
        render_saved_file()
        return
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.name = "Settings v1"
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x = scene.render.resolution_y = 64
    scene.render.resolution_percentage = 100
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    floor = bpy.context.object
    floor.name = "Floor"
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, location=(0.0, 0.0, 1.0))
    ball = bpy.context.object
    ball.name = "Ball"
    bpy.ops.object.light_add(type="SUN", rotation=(0.6, 0.2, 0.4))
    sun = bpy.context.object
    bpy.ops.object.light_add(type="SPOT", location=(2.0, -2.0, 4.0), rotation=(0.5, 0.0, 0.8))
    spot = bpy.context.object
    spot.data.energy = 300.0
    bpy.ops.object.camera_add(location=(6.0, -6.0, 5.0), rotation=(0.95, 0.0, 0.785))
    scene.camera = bpy.context.object

    away_from_default(scene.shaderdemo)
    scene.shaderdemo.saturate = True
    for ob in (floor, ball):
        away_from_default(ob.shaderdemo)
    floor.shaderdemo.shading_model = "LIT"
    floor.shaderdemo.use_outline = False
    floor.shaderdemo.use_tessellation = False
    ball.shaderdemo.shading_model = "CEL"
    ball.shaderdemo.outline_mode = "HULL"
    ball.shaderdemo.cast_shadows = floor.shaderdemo.receive_shadows = True
    for light in (sun.data, spot.data):
        away_from_default(light.shaderdemo)

    # Keyframes on a scene, an object and a light setting; a driver on an object setting.
    scene.shaderdemo.blur_sigma = 1.0
    scene.shaderdemo.keyframe_insert("blur_sigma", frame=1)
    scene.shaderdemo.blur_sigma = 5.0
    scene.shaderdemo.keyframe_insert("blur_sigma", frame=9)
    ball.shaderdemo.wave_height = 0.1
    ball.shaderdemo.keyframe_insert("wave_height", frame=1)
    ball.shaderdemo.wave_height = 0.5
    ball.shaderdemo.keyframe_insert("wave_height", frame=9)
    spot.data.shaderdemo.keyframe_insert("specular_strength", frame=1)
    driver = ball.shaderdemo.driver_add("outline_width").driver
    driver.type = "SCRIPTED"
    var = driver.variables.new()
    var.name = "sigma"
    var.targets[0].id_type = "SCENE"
    var.targets[0].id = scene
    var.targets[0].data_path = "shaderdemo.blur_sigma"
    driver.expression = "sigma * 0.01"
    scene.frame_set(FRAME)

    record = {
        "frame": FRAME,
        "scene": {"Settings v1": values(scene.shaderdemo)},
        "objects": {ob.name: values(ob.shaderdemo) for ob in (floor, ball)},
        "lights": {light.name: values(light.shaderdemo) for light in (sun.data, spot.data)},
        "keyframed": {"scene": ["shaderdemo.blur_sigma"], "Ball": ["shaderdemo.wave_height"],
                      spot.data.name: ["shaderdemo.specular_strength"]},
        "driven": {"Ball": ["shaderdemo.outline_width"]},
        "driver_variable_path": "shaderdemo.blur_sigma",
    }
    (HERE / "settings_v1.json").write_text(json.dumps(record, indent=1) + "\n")
    bpy.ops.wm.save_as_mainfile(filepath=str(HERE / "settings_v1.blend"), compress=True)
    save_image(scene)


if __name__ == "__main__":
    main()
