"""Render passes cost only when asked: an F12 whose view layer asks for no pass runs no render_pass_*
pass, makes no pass target and writes no pass; asking for one pass adds exactly that pass's GPU pass
and targets (its accumulation too, at several samples) and nothing else. Checked on the frame's
stats (`passes`, `textures`, `render_passes`), never on timings (benchmarks/bench_passes.py times them)."""

from __future__ import annotations

import bpy
import pytest
from helpers.scenes import cube, ortho_camera, sphere, sun
from helpers.renders import f12

import shaderdemo_addon as sd

SURFACES, DEPTH = "render_pass_surfaces", "render_pass_depth"


def accumulated(target: str) -> str:
    return f"samples_pass {target}"  # render/sampling.py's accumulation of a pass target


# (what the view layer asks, the pass names made, the GPU passes and the targets that it adds)
CASES = {
    "Depth": ({"use_pass_z"}, ["Depth"], {DEPTH},
              {"pass_depth_position", "pass_mist_environment", accumulated("pass_depth_position")}),
    "Mist": ({"use_pass_mist"}, ["Mist"], {DEPTH},
             {"pass_depth_position", "pass_mist_environment", accumulated("pass_mist_environment")}),
    "Normal": ({"use_pass_normal"}, ["Normal"], {SURFACES}, {"pass_normal", accumulated("pass_normal")}),
    "IndexOB": ({"use_pass_object_index"}, ["IndexOB"], {SURFACES}, {"pass_ids", accumulated("pass_ids")}),
    "Emit": ({"use_pass_emit"}, ["Emit"], {SURFACES}, {"pass_emission", accumulated("pass_emission")}),
    "Shadow": ({"use_pass_shadow"}, ["Shadow"], {SURFACES}, {"pass_shadow", accumulated("pass_shadow")}),
    "Cel Band": ({"shaderdemo.use_pass_cel_band"}, ["Cel Band"], {SURFACES}, {"pass_ids", accumulated("pass_ids")}),
    "Shadow factors": ({"shaderdemo.use_pass_shadow_factors"}, ["Shadow_Key"], {SURFACES},
                       {"pass_shadow_maps", accumulated("pass_shadow_maps")}),
    "light group": ({"group"}, ["Combined_key"], {SURFACES}, {"pass_group_0", accumulated("pass_group_0")}),
}


def user_scene(scene):
    """A lit cube and a cel sphere under a shadowed key sun (light group "key" on the light) and a fill."""
    ortho_camera(scene, 3.0)
    scene.render.resolution_x, scene.render.resolution_y = 48, 32
    scene.shaderdemo.sampling.render_samples = 2  # the passes' accumulation runs too
    cube(scene, "Box", size=1.0).location.x = -0.8
    ball = sphere(scene, "Ball", radius=0.6, segments=32, rings=16)
    ball.location.x = 0.8
    ball.shaderdemo.shading_model = "CEL"
    sun(scene, "Key", (1.0, 0.9, 0.8), (0.5, 0.5, 1.0), 1.0, shadow=True).lightgroup = "key"
    sun(scene, "Fill", (0.3, 0.4, 1.0), (-1.0, 0.0, 0.5), 0.5)


def ask(layer, flags: set) -> None:
    for flag in flags:
        if flag == "group":
            layer.lightgroups.add(name="key")
        elif flag.startswith("shaderdemo."):
            setattr(layer.shaderdemo, flag.split(".", 1)[1], True)
        else:
            setattr(layer, flag, True)


def frame(scene, layer) -> tuple[set, set, list]:
    """One F12 of `layer`: the GPU passes run, the textures named in the stats, the render passes made."""
    f12(scene, layer)
    stats = sd.last_frame_stats()
    return set(stats["passes"]), {t["name"] for t in stats["textures"]}, list(stats["render_passes"])


def test_no_pass_asked_costs_no_pass_and_no_target(addon, scene):
    user_scene(scene)
    passes, textures, made = frame(scene, scene.view_layers[0])
    assert made == [] and sd.last_frame_stats()["unsupported_passes"] == []
    assert not {p for p in passes if p.startswith("render_pass")}, passes
    assert not {t for t in textures if t.startswith("pass_") or t.startswith("samples_pass")}, textures
    assert {"cel_objects", "lit_objects"} <= passes  # the frame itself did run


@pytest.mark.parametrize("case", CASES)
def test_one_pass_asked_adds_only_its_pass_and_targets(addon, scene, case):
    flags, names, gpu_passes, targets = CASES[case]
    user_scene(scene)
    layer = scene.view_layers[0]
    frame(scene, layer)  # the first frame renders the shadow map, which the next ones reuse
    base_passes, base_textures, _ = frame(scene, layer)
    ask(layer, flags)
    passes, textures, made = frame(scene, layer)
    assert made == names
    assert passes - base_passes == gpu_passes and base_passes <= passes
    assert textures - base_textures == targets and base_textures <= textures
