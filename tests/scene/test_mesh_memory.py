"""A drawn mesh is not kept twice: once its GPU buffers exist and nothing of the frame reads its CPU
arrays, they are dropped (the stats' mesh_cpu_bytes: its triangle lists alone); an effect switched on
later that reads them (the outline hull, tessellation, the wireframe) has the mesh read again
(`restored`) and draws what a fresh cache draws."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.scenes import ortho_camera, sphere, sun

from shaderdemo_addon.render.renderer import get_renderer

SIZE = 64


def switch_on(scene, ob, what: str) -> None:
    if what == "outline":
        ob.shaderdemo.outline.enabled = True
    elif what == "tessellation":
        ob.shaderdemo.tessellation.enabled = True
        ob.shaderdemo.tessellation.edge_factor = ob.shaderdemo.tessellation.inside_factor = 2.0
        ob.shaderdemo.tessellation.surface = "PN"  # rounder: a different image
    else:
        scene.shaderdemo.wireframe.enabled = True


@pytest.mark.parametrize("what", ["outline", "tessellation", "wireframe"])
def test_drawn_meshes_drop_their_cpu_arrays_and_read_them_again_when_needed(addon, scene, what):
    ortho_camera(scene, 3.0)
    sun(scene, "Key", (1, 1, 1), (0.4, 0.3, 1.0))
    ob = sphere(scene, "Ball", radius=1.0, segments=32, rings=16)
    ob.shaderdemo.shading_model = "CEL"
    get_renderer().meshes.clear()  # no other test's meshes in the stats' sum
    before = addon.render_image(scene, SIZE, SIZE)
    stats = addon.last_frame_stats()
    triangles = 2 * 32 * 14 + 2 * 32  # a UV sphere's quads as two triangles, its caps' triangles
    assert stats["mesh_cpu_bytes"] == triangles * 3 * 4  # its triangle lists (int32 corners) alone
    switch_on(scene, ob, what)
    restored = addon.render_image(scene, SIZE, SIZE)
    stats = addon.last_frame_stats()
    assert stats["restored"] == ["Ball"] and stats["extracted"] == []
    again = addon.render_image(scene, SIZE, SIZE)  # drawn from what the restored frame made
    assert addon.last_frame_stats()["restored"] == [] or what == "tessellation"
    get_renderer().meshes.clear()
    fresh = addon.render_image(scene, SIZE, SIZE)
    assert addon.last_frame_stats()["extracted"] == ["Ball"]
    assert np.array_equal(restored, fresh) and np.array_equal(again, fresh)
    assert np.abs(fresh - before).max() > 0.1  # what was switched on is drawn
