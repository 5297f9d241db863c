"""View layers as a user sets them up: each layer drawn with its own visibility into its own layer of
the Render Result (multilayer EXR from F12 and from an animation render), Single Layer and a layer's
Use honoured, render_image drawing the context's layer."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.exr import read_passes
from helpers.renders import f12, multilayer_exr
from helpers.scenes import cube, ortho_camera, sphere


def in_collection(scene, name: str, ob):
    collection = bpy.data.collections.new(name)
    scene.collection.children.link(collection)
    for owner in ob.users_collection:
        owner.objects.unlink(ob)
    collection.objects.link(ob)
    return collection


def two_layer_scene(scene):
    """Layer A: a cube on the left (the sphere's collection excluded); layer B: a sphere on the right
    (the cube's excluded); layer C: both, but not rendered (Use off). Film transparent: alpha is coverage."""
    ortho_camera(scene, 4.0)
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y = 64, 32
    left = cube(scene, "LeftCube", size=1.2)
    left.location.x = -1.0
    right = sphere(scene, "RightSphere", radius=0.6, segments=32, rings=16)
    right.location.x = 1.0
    cubes, spheres = in_collection(scene, "Cubes", left), in_collection(scene, "Spheres", right)
    layer_a = scene.view_layers[0]
    layer_a.name = "A"
    layer_b = scene.view_layers.new("B")
    layer_c = scene.view_layers.new("C")
    layer_c.use = False
    layer_a.layer_collection.children[spheres.name].exclude = True
    layer_b.layer_collection.children[cubes.name].exclude = True
    return layer_a, layer_b


@pytest.fixture(autouse=True)
def remove_collections():
    """The scene fixture removes its objects; the collections made here go too."""
    before = set(bpy.data.collections)
    yield
    bpy.data.batch_remove([c for c in bpy.data.collections if c not in before])


def coverage(image: np.ndarray) -> tuple[float, float]:
    """Share of opaque pixels in the left and right halves (row 0 at the top)."""
    half = image.shape[1] // 2
    return float((image[:, :half, 3] > 0.5).mean()), float((image[:, half:, 3] > 0.5).mean())


def test_each_view_layer_in_its_own_layer_of_a_multilayer_exr(addon, scene, tmp_path):
    layer_a, _ = two_layer_scene(scene)
    multilayer_exr(scene, tmp_path / "layers.exr")
    f12(scene, layer_a, write_still=True)
    channels = read_passes(tmp_path / "layers.exr")
    a, b = channels["A", "Combined"], channels["B", "Combined"]
    # The cube covers 1.2 of the 4-wide left half: ~0.3 x 0.6 of it; the sphere ~0.14 of the right half.
    left_a, right_a = coverage(a)
    left_b, right_b = coverage(b)
    assert left_a > 0.15 and right_a == 0.0, (left_a, right_a)
    assert left_b == 0.0 and right_b > 0.08, (left_b, right_b)
    assert not any(layer == "C" for layer, _ in channels)  # Use off: not rendered
    assert np.isclose(a[16, 16, :3], b[16, 48, :3], atol=0.5).all()  # both lit, neither black
    assert a[16, 16, :3].max() > 0.05 and b[16, 48, :3].max() > 0.05


def test_animation_render_writes_every_layer_of_every_frame(addon, scene, tmp_path):
    layer_a, _ = two_layer_scene(scene)
    multilayer_exr(scene, tmp_path / "frame_")
    scene.frame_start, scene.frame_end = 1, 2
    cube_ob = bpy.data.objects["LeftCube"]
    cube_ob.location.y = 0.0
    cube_ob.keyframe_insert("location", frame=1)
    cube_ob.location.y = 0.5
    cube_ob.keyframe_insert("location", frame=2)
    f12(scene, layer_a, animation=True)
    first, second = (read_passes(tmp_path / f"frame_{n:04d}.exr") for n in (1, 2))
    for channels in (first, second):
        assert coverage(channels["A", "Combined"])[1] == 0.0
        assert coverage(channels["B", "Combined"])[0] == 0.0
        assert coverage(channels["B", "Combined"])[1] > 0.08
    moved = np.abs(first["A", "Combined"][..., 3] - second["A", "Combined"][..., 3]).max()
    assert moved == 1.0  # the keyframed cube moved in layer A between the frames
    assert np.array_equal(first["B", "Combined"], second["B", "Combined"])


def test_single_layer_draws_only_the_context_layer(addon, scene, tmp_path):
    _, layer_b = two_layer_scene(scene)
    scene.render.use_single_layer = True
    multilayer_exr(scene, tmp_path / "single.exr")
    f12(scene, layer_b, write_still=True)
    channels = read_passes(tmp_path / "single.exr")
    if any(layer == "A" for layer, _ in channels):  # Blender keeps the layer in the file: it is empty
        assert channels["A", "Combined"][..., 3].max() == 0.0
    assert coverage(channels["B", "Combined"])[1] > 0.08


def test_render_image_draws_the_context_view_layer(addon, scene):
    _, layer_b = two_layer_scene(scene)
    with bpy.context.temp_override(scene=scene, view_layer=layer_b):
        image = addon.render_image(scene)
    left, right = coverage(image)
    assert left == 0.0 and right > 0.08, (left, right)
