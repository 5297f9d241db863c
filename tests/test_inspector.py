"""Pass inspector: every stage the frame produced can be shown, and looks unlike the final image."""

from __future__ import annotations

import bmesh
import numpy as np
from scene_helpers import cube, mesh_object, ortho_camera, sun


def busy_scene(scene):
    ortho_camera(scene, 6.0)
    mesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=3.0),
                color=(1, 1, 1, 1), smooth=False)
    box = cube(scene, size=1.0)
    box.location = (0.0, 0.0, 0.5)
    sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 0.8, shadow=True)
    scene.shaderdemo.use_blur = True
    scene.shaderdemo.blur_strength = 0.5  # at full mix the final image is the vertical pass upscaled


def test_every_listed_stage_is_shown_and_differs_from_the_final_image(addon, scene):
    busy_scene(scene)
    final = addon.render_image(scene, 64, 64)
    stages = addon.last_frame_stats()["stages"]
    assert stages == ["FINAL", "SCENE_DEPTH", "SHADOW_MAP", "BLUR_DOWNSCALE", "BLUR_HORIZONTAL", "BLUR_VERTICAL"]
    for stage in stages[1:] + ["NORMALS"]:
        scene.shaderdemo.inspect_stage = stage
        shown = addon.render_image(scene, 64, 64)
        stats = addon.last_frame_stats()
        assert stats["passes"][-1] == "inspect" and stage in stats["stages"], stage
        assert np.abs(shown - final).max() > 0.01, stage
        assert np.isfinite(shown).all()
    scene.shaderdemo.inspect_stage = "SHADOW_MAP"
    shadow_view = addon.render_image(scene, 64, 64)
    assert shadow_view[..., 0].std() > 0.01  # the caster stands out of the map


def test_a_stage_the_frame_did_not_produce_falls_back_to_the_final_image(addon, scene):
    busy_scene(scene)
    scene.shaderdemo.use_blur = False
    final = addon.render_image(scene, 32, 32)
    assert "BLUR_HORIZONTAL" not in addon.last_frame_stats()["stages"]
    scene.shaderdemo.inspect_stage = "BLUR_HORIZONTAL"
    shown = addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert "inspect" not in stats["passes"] and any("inspector" in w for w in stats["warnings"])
    assert np.array_equal(shown, final)
