"""Instanced draws (draw/instancing.py): Geometry Nodes instances of one mesh drawn by one draw per
material and run give the image the per-object draws give, bit for bit (Combined, Normal and IndexOB
of an F12 through bpy.ops.render.render; the viewport's image), in every pass that draws surfaces (lit, cel, outline hulls,
the shadow map, the render passes), while the stats show the draws that did not run."""

from __future__ import annotations

import numpy as np
import pytest

from helpers.exr import layer_passes
from helpers.instance_cases import GRID, instanced_scene
from helpers.renders import f12, multilayer_exr

from shaderdemo_addon.draw import instancing


@pytest.fixture
def instances(scene):
    scene.render.resolution_x, scene.render.resolution_y = 128, 128
    scene.shaderdemo.sampling.render_samples = 2  # the object blocks packed again for the second sample
    instanced_scene(scene)
    view_layer = scene.view_layers[0]
    view_layer.use_pass_object_index = True
    view_layer.use_pass_normal = True
    return scene


def render(scene, path, enabled: bool) -> tuple[dict, dict]:
    """F12 into a multilayer EXR with instanced draws on or off: (passes, stats)."""
    from shaderdemo_addon.render.renderer import get_renderer, last_frame_stats

    get_renderer().effect_caches["shadows"].clear()  # the map drawn by each, not kept from the other
    instancing.ENABLED = enabled
    try:
        multilayer_exr(scene, path)
        f12(scene, scene.view_layers[0], write_still=True)
    finally:
        instancing.ENABLED = True
    return layer_passes(path, scene.view_layers[0].name), last_frame_stats()


def test_instanced_draws_equal_per_object_draws(instances, tmp_path):
    per_object, alone = render(instances, tmp_path / "per_object.exr", enabled=False)
    instanced, stats = render(instances, tmp_path / "instanced.exr", enabled=True)
    assert set(per_object) == set(instanced) >= {"Combined", "Normal", "IndexOB"}
    for name, pixels in per_object.items():
        assert np.array_equal(instanced[name], pixels), name  # bit-identical
    combined = per_object["Combined"]
    assert np.unique(combined[..., :3].reshape(-1, 3), axis=0).shape[0] > 50  # not an empty frame
    assert set(np.unique(per_object["IndexOB"][..., 0])) >= {0.0, 3.0, 7.0}  # the spheres' and the boxes'
    assert stats["objects"] == alone["objects"] == GRID * GRID + 8 + 1
    assert stats["triangles"] == alone["triangles"]
    # what ran per object before runs as a few draws: the spheres' two materials, the boxes', the floor
    assert alone["instanced_draws"] == 0 and alone["instanced_objects"] == 0
    assert stats["instanced_objects"] > GRID * GRID
    assert stats["draw_calls"] * 4 < alone["draw_calls"]
    for name in ("lit_objects", "outline_hulls"):
        assert stats["pass_draw_calls"][name] * 4 < alone["pass_draw_calls"][name], name
    assert stats["pass_draw_calls"]["cel_objects"] < alone["pass_draw_calls"]["cel_objects"] == 8  # the boxes
    shadow = next(name for name in stats["pass_draw_calls"] if name.startswith("shadow_depth"))
    assert stats["pass_draw_calls"][shadow] * 4 < alone["pass_draw_calls"][shadow]
    render_pass = next(name for name in stats["pass_draw_calls"] if name.startswith("render_pass_surface"))
    assert stats["pass_instanced"][render_pass][1] > GRID * GRID


def test_runs_split_where_a_draw_differs(instances):
    """The mirrored instance, the lights' reach (another variant: its own group) and the chunk boundaries
    cut the runs; every object is drawn once."""
    from helpers.principled_cases import snapshot_of

    from shaderdemo_addon.draw.frame_data import object_chunk_size

    snapshot = snapshot_of(instances, 128, 128)
    runs = instancing.runs(snapshot.objects, key=lambda o: id(o.materials))
    assert sorted(o.index for run in runs for o in run) == [o.index for o in snapshot.objects]
    chunk = object_chunk_size()
    for run in runs:
        assert len({o.index // chunk for o in run}) == 1
        assert len({id(o.entry) for o in run}) == 1
        assert len(set(instancing.mirrored_flags(run).tolist())) == 1
    assert any(len(run) == 1 and run[0].mirrored for run in runs)
    assert len({o.light_masks[1] for o in snapshot.objects}) > 1  # the spot's reach: light lists differ
    assert len({o.light_masks[0] for o in snapshot.objects}) > 1  # the linked sun: the boxes' alone


def test_the_viewport_draws_instances_alike(instances, addon):
    """The viewport path (render_image(viewport=True): the viewport's depsgraph and samples) too."""
    from shaderdemo_addon.render.renderer import get_renderer, last_frame_stats

    images, stats = [], []
    for enabled in (False, True):
        get_renderer().effect_caches["shadows"].clear()
        instancing.ENABLED = enabled
        try:
            images.append(addon.render_image(instances, 96, 96, viewport=True))
        finally:
            instancing.ENABLED = True
        stats.append(last_frame_stats())
    assert np.array_equal(images[0], images[1])
    assert stats[0]["instanced_objects"] == 0 < stats[1]["instanced_objects"]
    assert stats[1]["pass_draw_calls"]["lit_objects"] * 4 < stats[0]["pass_draw_calls"]["lit_objects"]


def test_a_warning_of_an_instanced_mesh_is_said_once(instances, addon):
    """The spheres' red material reads a colour attribute their mesh does not have: the warning naming it
    is said once in the stats, not once for each of the GRID x GRID instances (each draws the colour alone)."""
    ico = next(ob for ob in instances.objects if ob.type == "MESH" and ob.hide_render and ob.pass_index == 3)
    red = ico.data.materials[0]
    red.use_nodes = True
    attribute = red.node_tree.nodes.new("ShaderNodeVertexColor")
    attribute.layer_name = "Missing"
    principled = next(n for n in red.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    red.node_tree.links.new(attribute.outputs["Color"], principled.inputs["Base Color"])
    addon.render_image(instances, 64, 64)
    warnings = addon.last_frame_stats()["warnings"]
    named = [w for w in warnings if "'Missing'" in w]
    assert len(named) == 1, named[:3]
    assert len(warnings) == len(set(warnings))
