"""Every render path draws the truth, and static work is done once.

F12 (`bpy.ops.render.render`), animation renders, `render_image` and the viewport share one
cache (meshes, GPU buffers, tessellation, hull normals, shadow maps). Each test crosses paths
and changes, and compares against a cold render of the same path (caches dropped), which is
what the scene really looks like; stats say what work was done.
"""

from __future__ import annotations

import bmesh
import bpy
import numpy as np
import pytest
from helpers.scenes import cube, link, ortho_camera, sphere, sun
from helpers.renders import load_exr, render_to_exr
from helpers.viewport import Viewport
from helpers.paths import REPO, TESTS

from shaderdemo_addon.blender.demos import set_material_color
from shaderdemo_addon.render.renderer import get_renderer

SIZE = 48
STATIC_WORK = ("extracted", "uploaded", "tessellated")


def f12(scene, tmp_path, name="f12") -> np.ndarray:
    """F12 of `scene` as the active scene, saved as 32-bit EXR and read back (row 0 at the top)."""
    return render_to_exr(scene, tmp_path / f"{name}.exr", as_active=True)


def render_animation(addon, scene, tmp_path) -> list[dict]:
    """`bpy.ops.render.render(animation=True)` to 32-bit EXRs frame_NNNN.exr; each frame's stats."""
    scene.render.filepath = str(tmp_path / "frame_")
    scene.render.image_settings.file_format, scene.render.image_settings.color_depth = "OPEN_EXR", "32"
    frames = []
    bpy.app.handlers.render_post.append(record := lambda *_: frames.append(addon.last_frame_stats()))
    try:
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(animation=True)
    finally:
        bpy.app.handlers.render_post.remove(record)
    return frames


def cold_render(addon, scene, **kwargs) -> np.ndarray:
    """The truth: the same path with every cache of scene data, and the pooled targets, dropped first."""
    get_renderer().forget_scene_data()
    get_renderer().pool.clear()
    return addon.render_image(scene, **kwargs)


def did_no_static_work(stats) -> bool:
    return all(stats[k] == [] for k in STATIC_WORK) and not any(m["rendered"] for m in stats["shadow_maps"])


def gn_instances(scene, radii=(1.1, 0.35), xs=(-0.9, 1.2), subdivisions=2):
    """A Geometry Nodes object that outputs only instances: one ico sphere per radius."""
    host = link(scene, "Instancer", bpy.data.meshes.new("Instancer"))
    tree = bpy.data.node_groups.new("Instances", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    join = tree.nodes.new("GeometryNodeJoinGeometry")
    for radius, x in zip(radii, xs):
        ico = tree.nodes.new("GeometryNodeMeshIcoSphere")
        ico.inputs["Radius"].default_value = radius
        ico.inputs["Subdivisions"].default_value = subdivisions
        point = tree.nodes.new("GeometryNodePoints")
        point.inputs["Position"].default_value = (x, 0.0, 0.0)
        instance = tree.nodes.new("GeometryNodeInstanceOnPoints")
        tree.links.new(point.outputs[0], instance.inputs["Points"])
        tree.links.new(ico.outputs["Mesh"], instance.inputs["Instance"])
        tree.links.new(instance.outputs[0], join.inputs[0])
    tree.links.new(join.outputs[0], tree.nodes.new("NodeGroupOutput").inputs[0])
    host.modifiers.new("Instances", "NODES").node_group = tree
    return host, tree


def user_scene(scene):
    """A bit of everything a user's scene holds: a subdivided cube (viewport level 0, render 3)
    with a hull outline, a shape-key-animated sphere, Geometry Nodes instances, a plain prop,
    a waving grid that casts no shadow, and a shadow-casting sun."""
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    ortho_camera(scene, 6.0)
    boxed = cube(scene, name="Subdivided", size=1.2)
    boxed.location = (-1.6, 1.6, 0.5)
    modifier = boxed.modifiers.new("Subdivision", "SUBSURF")
    modifier.levels, modifier.render_levels = 0, 3
    boxed.shaderdemo.outline.enabled, boxed.shaderdemo.outline.width = True, 0.05
    morph = sphere(scene, name="Morph", radius=0.7, segments=16, rings=8)
    morph.location = (1.6, 1.6, 0.5)
    morph.shape_key_add(name="Basis")
    key = morph.shape_key_add(name="Stretch")
    key.data.foreach_set("co", [c * f for v in key.data for c, f in zip(v.co, (1.8, 1.0, 1.0))])
    key.value = 0.0
    key.keyframe_insert("value", frame=1)
    key.value = 1.0
    key.keyframe_insert("value", frame=5)
    key.value = 0.0  # the original holds frame 1's value: a non-active scene's animation is not flushed back
    host, _tree = gn_instances(scene)
    host.location = (0.0, -1.6, 0.0)
    prop = cube(scene, name="Prop", size=0.6)
    prop.location = (0.0, 0.6, 1.0)
    water = grid(scene)
    water.location = (0.0, 0.0, -1.0)
    water.shaderdemo.wave.enabled, water.shaderdemo.wave.height, water.shaderdemo.shadows.cast = True, 0.3, False
    sun(scene, "Key", (1.0, 0.95, 0.9), (0.3, 0.2, 1.0), 0.9, shadow=True)
    scene.shaderdemo.shadows.resolution = "512"
    scene.frame_set(1)
    return scene


def grid(scene):
    return link(scene, "Water", _grid_mesh())


def _grid_mesh():
    mesh = bpy.data.meshes.new("Water")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=24, y_segments=24, size=3.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def _ico_radius(scene, index, radius):
    tree = scene.objects["Instancer"].modifiers["Instances"].node_group
    ico = [n for n in tree.nodes if n.bl_idname == "GeometryNodeMeshIcoSphere"][index]
    ico.inputs["Radius"].default_value = radius


CHANGES = {
    "visibility": lambda s: setattr(s.objects["Prop"], "hide_render", True),
    "material": lambda s: set_material_color(s.objects["Prop"].active_material, (0.1, 0.9, 0.2, 1.0)),
    "transform": lambda s: setattr(s.objects["Prop"], "location", (0.4, 0.2, 1.0)),
    "modifier_levels": lambda s: setattr(s.objects["Subdivided"].modifiers["Subdivision"], "render_levels", 1),
    "shape_key_animation": lambda s: s.frame_set(5),
    "gn_instances": lambda s: _ico_radius(s, 1, 0.6),
    "object_setting": lambda s: setattr(s.objects["Subdivided"].shaderdemo.outline, "color", (1.0, 0.0, 1.0)),
    "frame_without_animated_geometry": lambda s: (s.objects["Morph"].data.shape_keys.animation_data_clear(),
                                                  s.frame_set(3)),
}


def _viewport_then_f12(addon, scene, tmp_path):
    viewport = Viewport(scene, SIZE, SIZE)
    viewport.draw()
    viewport.free()


TRANSITIONS = {
    "render_image->F12": (lambda addon, s, p: addon.render_image(s), lambda addon, s, p: f12(s, p, "after")),
    "F12->render_image": (lambda addon, s, p: f12(s, p, "before"), lambda addon, s, p: addon.render_image(s)),
    "viewport->F12": (_viewport_then_f12, lambda addon, s, p: f12(s, p, "after")),
    "F12->F12": (lambda addon, s, p: f12(s, p, "before"), lambda addon, s, p: f12(s, p, "after")),
}


@pytest.mark.parametrize("change", CHANGES)
@pytest.mark.parametrize("transition", TRANSITIONS)
def test_no_path_is_stale_after_a_change(addon, scene, tmp_path, transition, change):
    user_scene(scene)
    first, second = TRANSITIONS[transition]
    before = addon.render_image(scene)
    first(addon, scene, tmp_path)
    CHANGES[change](scene)
    after = second(addon, scene, tmp_path)
    truth = cold_render(addon, scene)
    assert np.abs(after - truth).max() <= 1e-6
    assert np.abs(truth - before).max() > 0.05  # the change shows
    if transition.endswith("F12"):
        assert np.abs(addon.render_image(scene) - after).max() <= 1e-6  # and render_image agrees
    scene.frame_set(1)


def test_render_image_renders_what_f12_renders(addon, scene, tmp_path):
    ortho_camera(scene, 6.0)
    hidden = bpy.data.collections.new("NotRendered")
    scene.collection.children.link(hidden)
    hidden.hide_render = True
    ghost = sphere(scene, name="InHiddenCollection", radius=0.8, segments=16, rings=8)
    scene.collection.objects.unlink(ghost)
    hidden.objects.link(ghost)
    shy = cube(scene, name="ViewportHidden", size=1.0)
    shy.location.x = 1.8
    shy.hide_viewport = True  # still rendered by F12
    boxed = cube(scene, name="Subdivided", size=1.5)
    boxed.location.x = -1.8
    modifier = boxed.modifiers.new("Subdivision", "SUBSURF")
    modifier.levels, modifier.render_levels = 0, 3
    sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0))
    image = addon.render_image(scene)
    stats_image = addon.last_frame_stats()
    full = f12(scene, tmp_path)
    stats_f12 = addon.last_frame_stats()
    assert np.abs(image - full).max() <= 1e-6
    assert stats_image["triangles"] == stats_f12["triangles"] == 12 + 6 * 4**3 * 2
    assert stats_image["objects"] == stats_f12["objects"] == 2
    viewport = addon.render_image(scene, viewport=True)  # the viewport's view, asked for explicitly
    assert addon.last_frame_stats()["objects"] == 2 and addon.last_frame_stats()["triangles"] == 12 + 224
    assert np.abs(viewport - image).max() > 0.1
    bpy.data.objects.remove(ghost)
    bpy.data.collections.remove(hidden)


def test_equal_topology_instances_keep_their_own_size(addon, scene):
    ortho_camera(scene, 6.0)
    scene.render.resolution_x, scene.render.resolution_y = 96, 96
    gn_instances(scene, radii=(1.1, 0.35), xs=(-1.2, 1.5))
    sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    image = addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert stats["objects"] == 2 and stats["skipped"] == []  # the empty host is no note
    covered = np.abs(image[..., :3] - [0.1, 0.2, 0.3]).max(axis=-1) > 1e-3
    pixel = 6.0 / 96
    left, right = covered[:, :48].sum() * pixel**2, covered[:, 48:].sum() * pixel**2
    # An ico sphere of 2 subdivisions covers ~0.93 of its circle's area (ortho, from above).
    assert left == pytest.approx(0.93 * np.pi * 1.1**2, rel=0.06)
    assert right == pytest.approx(0.93 * np.pi * 0.35**2, rel=0.12)
    again = addon.render_image(scene)
    assert np.array_equal(again, image) and did_no_static_work(addon.last_frame_stats())


@pytest.mark.parametrize("persistent_data", [False, True])
def test_second_f12_of_an_unchanged_scene_does_no_static_work(addon, scene, tmp_path, persistent_data):
    user_scene(scene)
    scene.render.use_persistent_data = persistent_data  # Blender's own render-data reuse: ours needs neither
    scene.objects["Prop"].shaderdemo.tessellation.enabled = True
    first = f12(scene, tmp_path, "first")
    stats = addon.last_frame_stats()
    assert stats["extracted"] and any(m["rendered"] for m in stats["shadow_maps"])
    second = f12(scene, tmp_path, "second")
    assert did_no_static_work(addon.last_frame_stats())
    assert np.array_equal(first, second)
    addon.render_image(scene)  # and render_image after F12 reuses it all
    assert did_no_static_work(addon.last_frame_stats())
    scene.objects["Prop"].location.x += 0.5  # and an edit still shows
    assert np.abs(f12(scene, tmp_path, "moved") - cold_render(addon, scene)).max() <= 1e-6


def test_an_outlined_mesh_keeps_no_welding_once_its_hull_is_uploaded(addon, scene, tmp_path):
    """Memory: the hull's welded groups and unit normals (20 bytes a corner) go once its buffer is
    made (benchmarks/bench_frame_overhead.py); the next frames draw the same image from the buffers,
    and turning tessellation on afterwards welds again and matches a cold render."""
    from shaderdemo_addon.effects.outline.hull import DERIVED_KEY

    user_scene(scene)
    first = f12(scene, tmp_path, "first")
    entries = [e for e in get_renderer().meshes._entries.values() if DERIVED_KEY in e.derived]
    assert entries and all(e.arrays._weld is None for e in entries)
    assert np.array_equal(f12(scene, tmp_path, "second"), first)
    assert did_no_static_work(addon.last_frame_stats())
    scene.objects["Subdivided"].shaderdemo.tessellation.enabled = True  # smooth normals: welds again
    assert np.abs(f12(scene, tmp_path, "tessellated") - cold_render(addon, scene)).max() <= 1e-6


def test_animation_frames_whose_only_motion_is_a_wave_do_no_static_work(addon, scene, tmp_path):
    user_scene(scene)
    scene.objects["Morph"].data.shape_keys.animation_data_clear()
    scene.frame_start, scene.frame_end = 1, 4
    frames = render_animation(addon, scene, tmp_path)
    assert len(frames) == 4 and all(f["waves"] == 1 for f in frames)
    assert all(did_no_static_work(f) for f in frames[1:])
    images = [load_exr(tmp_path / f"frame_{n:04d}.exr") for n in range(1, 5)]
    assert np.abs(images[3] - images[0]).max() > 0.05  # the wave moved
    scene.frame_set(4)
    assert np.abs(cold_render(addon, scene) - images[3]).max() <= 1e-6
    scene.frame_set(1)


def test_animated_geometry_is_extracted_per_frame_and_nothing_else(addon, scene, tmp_path):
    user_scene(scene)
    scene.frame_start, scene.frame_end = 1, 3
    frames = render_animation(addon, scene, tmp_path)
    assert [f["extracted"] for f in frames[1:]] == [["Morph"], ["Morph"]]
    for n in (2, 3):
        scene.frame_set(n)
        assert np.abs(cold_render(addon, scene) - load_exr(tmp_path / f"frame_{n:04d}.exr")).max() <= 1e-6
    scene.frame_set(1)


def test_settings_that_are_not_geometry_keep_the_cache(addon, scene):
    user_scene(scene)
    boxed = scene.objects["Subdivided"]
    boxed.shaderdemo.tessellation.enabled = True
    addon.render_image(scene)
    for change in (lambda: setattr(boxed.shaderdemo.outline, "color", (0.9, 0.1, 0.1)),
                   lambda: setattr(boxed.shaderdemo.outline, "width", 0.08),
                   lambda: setattr(boxed.shaderdemo, "shading_model", "CEL"),
                   lambda: setattr(boxed.shaderdemo.shadows, "receive", False),
                   lambda: setattr(scene.shaderdemo, "ambient_color", (0.3, 0.3, 0.3))):
        change()
        addon.render_image(scene)
        stats = addon.last_frame_stats()
        assert all(stats[k] == [] for k in STATIC_WORK), stats
    boxed.shaderdemo.tessellation.edge_factor = 2.0  # our own subdivision: re-tessellated, not re-extracted
    addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert stats["extracted"] == [] and stats["tessellated"] == ["Subdivided"]


def test_alternating_scenes_keep_both_caches(addon, scene, tmp_path):
    user_scene(scene)
    other = bpy.data.scenes.new("other_scene")
    other.render.engine = "SHADERDEMO"
    try:
        user_scene(other)
        for _round in range(2):
            rounds = []
            for s in (scene, other):
                f12(s, tmp_path, s.name)
                rounds.append(addon.last_frame_stats())
        assert all(did_no_static_work(stats) for stats in rounds)
    finally:
        objects = list(other.objects)
        bpy.data.batch_remove(objects)
        bpy.data.scenes.remove(other)


def test_unused_entries_are_freed(addon, scene):
    user_scene(scene)
    addon.render_image(scene)
    prop = scene.objects["Prop"]
    bpy.data.objects.remove(prop)
    addon.render_image(scene)
    assert "Prop" in addon.last_frame_stats()["freed"]  # a deleted object goes at once
    cache = get_renderer().meshes
    shadows = get_renderer().effect_caches["shadows"]
    kept = (cache.keep_frames, cache.keep_seconds, shadows.keep_frames, shadows.keep_seconds)
    other = bpy.data.scenes.new("other_scene")
    try:
        cache.keep_frames = cache.keep_seconds = shadows.keep_frames = shadows.keep_seconds = 0
        ortho_camera(other)
        addon.render_image(other, 8, 8)  # a scene left alone is freed after a while
        freed = addon.last_frame_stats()["freed"]
        assert "Subdivided" in freed and "shadow map of Key" in freed
        assert addon.last_frame_stats()["cached"] == {"meshes": 0, "shadow_maps": 0, "world_maps": 0,
                                                      "principled_map_tables": 0}
    finally:
        cache.keep_frames, cache.keep_seconds, shadows.keep_frames, shadows.keep_seconds = kept
        bpy.data.batch_remove(list(other.objects))
        bpy.data.scenes.remove(other)


@pytest.mark.parametrize("crop", [False, True])
def test_border_renders_equal_the_full_frame_inside_the_border(addon, scene, tmp_path, crop):
    user_scene(scene)
    scene.render.resolution_x, scene.render.resolution_y = 60, 40
    full = addon.render_image(scene)
    render = scene.render
    render.use_border, render.use_crop_to_border = True, crop
    render.border_min_x, render.border_max_x, render.border_min_y, render.border_max_y = 0.33, 0.9, 0.25, 0.8
    f = np.float32  # Blender's border in pixels: float32 products rounded down, rows bottom-up
    x0, x1, y0, y1 = (int(f(render.border_min_x) * f(60)), int(f(render.border_max_x) * f(60)),
                      int(f(render.border_min_y) * f(40)), int(f(render.border_max_y) * f(40)))
    assert (x0, x1, y0, y1) == (19, 54, 10, 32)
    rows = slice(40 - y1, 40 - y0)  # top-down
    bordered = f12(scene, tmp_path, "border")
    if crop:
        assert bordered.shape == (y1 - y0, x1 - x0, 4)
        assert np.abs(bordered - full[rows, x0:x1]).max() <= 1e-6
    else:
        assert bordered.shape == full.shape
        assert np.abs(bordered[rows, x0:x1] - full[rows, x0:x1]).max() <= 1e-6
        outside = np.ones(full.shape[:2], bool)
        outside[rows, x0:x1] = False
        assert np.all(bordered[outside] == 0.0)  # Blender leaves the rest empty
    # render_image still returns the whole frame, and a following F12 works (no crash, no border leak)
    assert np.abs(addon.render_image(scene) - full).max() <= 1e-6
    render.use_border = False
    assert np.abs(f12(scene, tmp_path, "after") - full).max() <= 1e-6


def test_a_failed_render_leaves_the_next_one_working(addon, scene, tmp_path):
    import gpu

    user_scene(scene)
    good = addon.render_image(scene)
    scene.render.resolution_x = gpu.capabilities.max_texture_size_get() + 16
    with pytest.raises(RuntimeError, match="exceeds this GPU's texture limit"):
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render()
    scene.render.resolution_x = SIZE
    assert np.abs(f12(scene, tmp_path) - good).max() <= 1e-6


def test_viewport_redraws_show_each_edit_and_do_only_its_work(addon, scene):
    user_scene(scene)
    scene.shaderdemo.widgets.enabled = False
    boxed, prop, morph = scene.objects["Subdivided"], scene.objects["Prop"], scene.objects["Morph"]
    viewport = Viewport(scene, SIZE, SIZE)
    previous = viewport.draw()
    assert addon.last_frame_stats()["purpose"] == "VIEWPORT"

    def edit(change, work=(), shadow=False, passes=()):
        nonlocal previous
        change()
        image = viewport.draw()
        stats = addon.last_frame_stats()
        done = {k for k in STATIC_WORK if stats[k]}
        assert done == set(work), (done, stats)
        assert any(m["rendered"] for m in stats["shadow_maps"]) == shadow, stats["shadow_maps"]
        assert all(p in stats["passes"] for p in passes), stats["passes"]
        assert np.abs(image - previous).max() > 0.02  # the redraw shows the edit
        # and it is the truth (draw_texture_2d resamples the frame at pixel centres: float rounding, ~1e-6)
        assert np.abs(image - cold_render(addon, scene, viewport=True)).max() <= 1e-5
        viewport.draw()  # warm again after the cold render
        previous = image

    props = scene.shaderdemo
    edit(lambda: setattr(props.blur, "enabled", True), passes=("blur_horizontal", "blur_vertical"))
    edit(lambda: setattr(props.blur, "enabled", False))
    edit(lambda: setattr(props.wireframe, "enabled", True), passes=("wireframe",))
    edit(lambda: setattr(props.wireframe, "enabled", False))
    edit(lambda: (setattr(prop.shaderdemo.outline, "width", 0.15), setattr(prop.shaderdemo.outline, "enabled", True)),
         passes=("outline_hulls",))
    edit(lambda: setattr(prop.shaderdemo.outline, "color", (1.0, 0.0, 1.0)))
    edit(lambda: setattr(prop.shaderdemo, "shading_model", "CEL"), passes=("cel_objects",))
    edit(lambda: (setattr(prop.shaderdemo.tessellation, "surface", "PN"), setattr(prop.shaderdemo.tessellation, "enabled", True)),
         work=("tessellated", "uploaded"), shadow=True)
    edit(lambda: setattr(prop.shaderdemo.tessellation, "edge_factor", 2.0), work=("tessellated", "uploaded"), shadow=True)
    edit(lambda: setattr(morph.shaderdemo.wave, "enabled", True), shadow=True)
    edit(lambda: setattr(boxed, "location", (-1.2, 1.2, 0.5)), shadow=True)
    edit(lambda: scene.frame_set(4), work=("extracted", "uploaded"), shadow=True)  # the shape key moves
    edit(lambda: setattr(scene.objects["Key"].data, "color", (0.2, 0.4, 1.0)))
    mesh = prop.data
    edit(lambda: (mesh.vertices.foreach_set("co", [c * 1.4 for v in mesh.vertices for c in v.co]), mesh.update()),
         work=("extracted", "tessellated", "uploaded"), shadow=True)

    other = bpy.data.scenes.new("other_scene")  # switch scene and back: nothing of ours is re-done
    try:
        other.render.engine = "SHADERDEMO"
        ortho_camera(other)
        cube(other, name="Elsewhere")
        other_view = Viewport(other, SIZE, SIZE)
        other_view.draw()
        other_view.free()
        viewport.draw()
        assert did_no_static_work(addon.last_frame_stats())
    finally:
        bpy.data.batch_remove(list(other.objects))
        bpy.data.scenes.remove(other)
    viewport.free()
    scene.frame_set(1)


def test_hull_smoothing_matches_the_unique_rows_grouping(addon):
    """The sort-based welding numbers groups exactly as np.unique over rows did."""
    from shaderdemo_addon.scene.welding import coincident_groups

    rng = np.random.default_rng(3)
    points = rng.integers(-4, 5, size=(5000, 3)).astype(np.float64) * 0.25 + rng.normal(0, 1e-9, (5000, 3))
    labels = rng.integers(0, 3, 5000)
    for lab in (None, labels):
        keys = np.round(points / 0.25).astype(np.int64)
        if lab is not None:
            keys = np.column_stack([lab, keys])
        _, first_ref, group_ref = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        first, group = coincident_groups(points, 0.25, labels=lab)
        assert np.array_equal(first, first_ref) and np.array_equal(group, group_ref.reshape(-1))


def test_last_frame_panel_says_what_the_cache_did(addon, scene):
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    user_scene(scene)
    addon.render_image(scene)
    first = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats)
    addon.render_image(scene)
    second = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats)
    cached = addon.last_frame_stats()["cached"]  # earlier tests' scenes may still be held
    assert any(label.startswith("Cache: ") and "extracted" in label for label in first)
    assert f"Cache: {cached['meshes']} meshes, {cached['shadow_maps']} shadow maps; no static work" in second


FRESH_PROCESS_CONTEXTS = """
import sys
sys.path[:0] = [{repo!r}, {tests!r}]
import bpy, numpy as np
import shaderdemo_addon as sd
from helpers.scenes import cube, ortho_camera, sphere, sun
from helpers.renders import render_to_exr
from pathlib import Path
sd.register()
sd.blender.gpu_context.ensure()
scene = bpy.data.scenes.new("contexts")
scene.render.engine = "SHADERDEMO"
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 40, 30, 100
ortho_camera(scene, 3.0)
sphere(scene, segments=16, rings=8)
cube(scene, size=0.6).location = (0.8, 0.5, 1.2)
sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0))
before = sd.render_image(scene, viewport=True)  # drawn in the process's own GPU context
scene.objects["Sphere"].hide_render = True
after = render_to_exr(scene, Path({tmp!r}) / "f12.exr")  # F12 with scene=, as a script does: the render's context
sd.render.renderer.get_renderer().forget_scene_data()
truth = sd.render_image(scene)  # (the pool kept: the check above is what catches a stale frame)
print("DIFF", float(np.abs(after - truth).max()), float(np.abs(after - before).max()))
sd.unregister()
"""


def test_targets_cleared_in_another_gpu_context_are_cleared_again(tmp_path):
    """The viewport and F12 draw in different GPU contexts and share pooled targets; GPUTexture.clear
    on a texture used first in another context clears nothing there, so F12 after a viewport-context
    frame returned that frame bit for bit. A fresh process, as the first frames of a session are."""
    import subprocess
    import sys

    code = FRESH_PROCESS_CONTEXTS.format(repo=str(REPO), tests=str(TESTS), tmp=str(tmp_path))
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=240)
    diff = [line for line in result.stdout.splitlines() if line.startswith("DIFF")]
    assert result.returncode == 0 and diff, result.stdout[-2000:] + result.stderr[-2000:]
    to_truth, to_before = (float(v) for v in diff[0].split()[1:])
    assert to_truth <= 1e-6 and to_before > 0.1  # the hidden sphere is gone, not the last frame again
