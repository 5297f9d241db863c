"""Saved files keep working: settings saved by an older Shader Demo are moved to where this one
keeps them when a file loads (a versioned load_post step, as Blender's own versioning does).

Version 1 (0.1.0) kept every setting flat on `Scene/Object/Light.shaderdemo`; version 2 groups
them per effect (`Scene.shaderdemo.blur_sigma` is `Scene.shaderdemo.blur.sigma`). The values
move as stored (an enum's index, a colour's floats), keyframes and drivers follow their paths,
and the owner's `settings_version` says it was done.
"""

from __future__ import annotations

import bpy
from bpy.app.handlers import persistent

from ..core import compat

VERSION = 2
VERSION_KEY = "settings_version"  # an ID property on each .shaderdemo group, absent before version 2

# Version 1 name -> version 2 path, per owner type.
RENAMED_V2 = {
    "Scene": {
        "show_wireframe": "wireframe.enabled", "wireframe_color": "wireframe.color",
        "wave_clock": "wave.clock",
        "use_blur": "blur.enabled", "blur_downscale": "blur.downscale", "blur_taps": "blur.taps",
        "blur_sigma": "blur.sigma", "blur_linear_sampling": "blur.linear_sampling", "blur_strength": "blur.strength",
        "triangle_budget": "tessellation.triangle_budget",
        "shadow_resolution": "shadows.resolution", "shadow_filter": "shadows.filter",
        "shadow_cascade_count": "shadows.cascade_count", "shadow_cascade_lambda": "shadows.cascade_lambda",
        "shadow_cascade_blend": "shadows.cascade_blend", "shadow_max_distance": "shadows.max_distance",
        "shadow_bias_constant": "shadows.bias_constant", "shadow_bias_slope": "shadows.bias_slope",
        "shadow_normal_offset": "shadows.normal_offset",
        "inspect_stage": "inspector.stage", "inspect_shadow_map": "inspector.shadow_map",
        "show_widgets": "widgets.enabled", "widgets_in_render": "widgets.in_render",
    },
    "Object": {
        "cel_band_count": "cel.band_count", "cel_thresholds": "cel.thresholds", "cel_factors": "cel.factors",
        "cel_soft_edges": "cel.soft_edges",
        "cast_shadows": "shadows.cast", "receive_shadows": "shadows.receive",
        "use_outline": "outline.enabled", "outline_color": "outline.color", "outline_width": "outline.width",
        "outline_width_mode": "outline.width_mode", "outline_mode": "outline.mode",
        "use_tessellation": "tessellation.enabled", "tess_edge_factor": "tessellation.edge_factor",
        "tess_inside_factor": "tessellation.inside_factor", "tess_partitioning": "tessellation.partitioning",
        "tess_surface": "tessellation.surface",
        "use_wave": "wave.enabled", "wave_height": "wave.height", "wave_length": "wave.length",
        "wave_speed": "wave.speed", "wave_direction": "wave.direction",
    },
    "Light": {
        "shadow_resolution": "shadows.resolution",
        "falloff": "local_lights.falloff", "use_specular": "local_lights.use_specular",
        "specular_strength": "local_lights.specular_strength", "specular_hardness": "local_lights.specular_hardness",
    },
}


def owners():
    """(owner type, collection) of every ID that has .shaderdemo settings."""
    return (("Scene", bpy.data.scenes), ("Object", bpy.data.objects), ("Light", bpy.data.lights))


def needs_migration(group, renamed: dict[str, str]) -> bool:
    """Whether the owner's settings are older than VERSION: its stamp says so, or (no stamp) it
    holds version-1 names; settings with neither were made by this version."""
    version = group.get(VERSION_KEY)
    if version is not None:
        return int(version) < VERSION
    return any(name in renamed for name in group.keys())


def migrate_group(group, renamed: dict[str, str]) -> list[str]:
    """Move version-1 values (ID properties, stored as saved) to their version-2 paths."""
    moved = []
    for old, new in renamed.items():
        if old not in group.keys():
            continue
        value = group[old]
        effect, field = new.split(".")
        getattr(group, effect)[field] = value.to_list() if hasattr(value, "to_list") else value
        del group[old]
        moved.append(old)
    return moved


def migrate_animation(owner, renamed: dict[str, str]) -> int:
    """Keyframes and drivers of `owner` on version-1 paths follow their settings; returns how many."""
    paths = {f"shaderdemo.{old}": f"shaderdemo.{new}" for old, new in renamed.items()}
    count = 0
    animation = getattr(owner, "animation_data", None)
    if animation is None:
        return 0
    curves = list(animation.drivers)
    if animation.action is not None:
        curves += compat.action_fcurves(animation.action, animation)
    for curve in curves:
        if curve.data_path in paths:
            curve.data_path = paths[curve.data_path]
            count += 1
    return count


TARGET_OWNERS = {"SCENE": "Scene", "OBJECT": "Object", "LIGHT": "Light"}  # a driver target's id_type
DRIVEN_DATA = ("scenes", "objects", "lights", "materials", "meshes", "worlds", "cameras", "node_groups",
               "shape_keys", "curves", "textures")  # bpy.data collections whose IDs can carry drivers


def migrate_driver_variables(renamed_by_type: dict[str, dict[str, str]]) -> int:
    """Driver variables, on the IDs that can carry drivers, that read a version-1 path of one of ours."""
    count = 0
    for collection in (getattr(bpy.data, name) for name in DRIVEN_DATA):
        for owner in collection:
            animation = getattr(owner, "animation_data", None)
            for curve in (animation.drivers if animation is not None else ()):
                for variable in curve.driver.variables:
                    for target in variable.targets:
                        renamed = renamed_by_type.get(TARGET_OWNERS.get(target.id_type), {})
                        new = renamed.get(target.data_path.removeprefix("shaderdemo."))
                        if target.data_path.startswith("shaderdemo.") and new is not None:
                            target.data_path = f"shaderdemo.{new}"
                            count += 1
    return count


def migrate_file() -> dict:
    """Bring every owner's settings to VERSION; returns what was done (for tests and the console)."""
    report = {"owners": 0, "values": 0, "curves": 0, "driver_variables": 0}
    for type_name, collection in owners():
        renamed = RENAMED_V2[type_name]
        for owner in collection:
            group = owner.shaderdemo
            if not needs_migration(group, renamed):
                continue
            report["values"] += len(migrate_group(group, renamed))
            report["curves"] += migrate_animation(owner, renamed)
            group[VERSION_KEY] = VERSION
            report["owners"] += 1
    if report["owners"]:
        report["driver_variables"] = migrate_driver_variables(RENAMED_V2)
        print(f"Shader Demo: settings of {report['owners']} scenes, objects and lights saved by an older "
              f"version moved to this version's ({report['values']} values, {report['curves']} keyframed or "
              f"driven, {report['driver_variables']} driver variables)")
    return report


@persistent
def on_load_post(*_args) -> None:
    migrate_file()


def register() -> None:
    bpy.app.handlers.load_post.append(on_load_post)


def unregister() -> None:
    if on_load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load_post)
