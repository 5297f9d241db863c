"""The scene holding every render pass we make, shared by the codec and main-job tests, and the passes
Blender registers for it."""

from __future__ import annotations

from helpers.scenes import cube, ortho_camera, sphere, sun

from shaderdemo_addon.blender.demos import add_plane
from shaderdemo_addon.scene import render_passes as catalogue


def every_pass_scene(scene):
    """A cel sphere with a hull outline and a lit cube with a screen outline on a floor, shadowed by a key
    sun (group "key", named with a dot as Blender names a copy: its Shadow_ pass holds one), a fill sun
    (group "fill"), Mist, the blur, 4 samples; the first view layer asks for every pass we make, a second
    one ("Second.Layer") for Normal and Position."""
    ortho_camera(scene, 4.0, location=(0.0, -6.0, 6.0), rotation=(0.785, 0.0, 0.0))
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    scene.shaderdemo.sampling.render_samples = 4
    add_plane(scene, "Floor", size=6.0, color=(0.8, 0.8, 0.75, 1.0))
    ball = sphere(scene, "Ball", radius=0.8, segments=32, rings=16, color=(0.9, 0.5, 0.2, 1.0))
    ball.location, ball.pass_index = (-0.9, 0.0, 0.8), 1
    ball.shaderdemo.shading_model = "CEL"
    box = cube(scene, "Box", size=1.0, color=(0.3, 0.6, 0.9, 1.0))
    box.location, box.rotation_euler, box.pass_index = (1.0, 0.3, 0.5), (0.3, 0.4, 0.2), 2
    for ob, mode in ((ball, "HULL"), (box, "SCREEN")):
        outline = ob.shaderdemo.outline
        outline.enabled, outline.mode, outline.color, outline.width_mode, outline.width = \
            True, mode, (0.1, 0.0, 0.2), "PIXELS", 2.0
    key = sun(scene, "Key.001", (1.0, 0.9, 0.8), (0.4, -0.5, 1.0), 1.0, shadow=True)
    fill = sun(scene, "Fill", (0.3, 0.4, 1.0), (-0.6, 0.3, 0.5), 0.4)
    key.lightgroup, fill.lightgroup = "key", "fill"
    scene.shaderdemo.blur.enabled = True
    scene.shaderdemo.blur.sigma = 1.0
    layer = scene.view_layers[0]
    for group in ("key", "fill"):
        layer.lightgroups.add(name=group)
    for flag in [*catalogue.MADE, *catalogue.OURS, catalogue.SHADOW_FACTORS]:
        setattr(layer.shaderdemo if hasattr(layer.shaderdemo, flag) else layer, flag, True)
    second = scene.view_layers.new("Second.Layer")
    second.use_pass_normal = second.use_pass_position = True
    return layer


def expected_passes(scene) -> dict[tuple[str, str], str]:
    """{(view layer, pass): channel letters} the engine registers for each rendered layer."""
    return {(layer.name, f.name): f.channels for layer in scene.view_layers if layer.use
            for f in catalogue.registered_passes(layer, scene)}
