"""The frame's data flows one way: the snapshot is plain, frozen data (no Blender object past it but
the images the renderer uploads), and nothing after build_snapshot changes it: what the frame
computes from it (shadow maps, inspector stages, their warnings) is the FramePlan's."""

from __future__ import annotations

import dataclasses

import bpy
import numpy as np
import pytest
from helpers.scenes import cube, ortho_camera, sphere, sun

from shaderdemo_addon.render import renderer as renderer_module
from shaderdemo_addon.scene import boundary, mesh_cache


def reachable(value, path="snapshot"):
    """(path, value) of everything the snapshot holds, through dataclasses, frozen values and
    containers; a cached mesh (mesh_cache.CacheEntry: the cache's, with its GPU buffers) is a leaf."""
    yield path, value
    if isinstance(value, mesh_cache.CacheEntry):
        return
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            yield from reachable(getattr(value, f.name), f"{path}.{f.name}")
    elif isinstance(value, boundary.OwnerValues):
        for name, item in value._values.items():
            yield from reachable(item, f"{path}.{name}")
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            yield from reachable(item, f"{path}[{index}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from reachable(item, f"{path}[{key!r}]")


@pytest.fixture
def spy(monkeypatch):
    """The snapshot each frame builds, with a copy of its lists' lengths as built."""
    built = []

    def recording_build_snapshot(*args, **kwargs):
        snapshot = real(*args, **kwargs)
        built.append((snapshot, [len(snapshot.warnings), len(snapshot.skipped), len(snapshot.objects)]))
        return snapshot

    real = renderer_module.build_snapshot
    monkeypatch.setattr(renderer_module, "build_snapshot", recording_build_snapshot)
    return built


def test_the_snapshot_is_frozen_plain_data_that_nothing_changes(addon, scene, spy):
    ortho_camera(scene)
    floor = cube(scene, "Floor", size=4.0)
    floor.scale.z = 0.05
    ball = sphere(scene, "Ball", segments=16, rings=8)
    ball.location.z = 1.0
    ball.shaderdemo.outline.enabled = True
    sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0), shadow=True)
    scene.shaderdemo.inspector.stage = "BLUR_VERTICAL"  # no blur: the inspector warns, in the plan
    image = addon.render_image(scene, 48, 48)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    assert len(stats["shadow_maps"]) == 1 and "outline_hulls" in stats["passes"]
    warning = "inspector: 'Blur: Vertical' was not produced this frame; showing the final image"
    assert warning in stats["warnings"]

    (snapshot, counts), = spy
    assert [len(snapshot.warnings), len(snapshot.skipped), len(snapshot.objects)] == counts  # as built
    assert warning not in snapshot.warnings
    seen = list(reachable(snapshot))
    assert len(seen) > 100
    blender = [(path, type(value).__name__) for path, value in seen if isinstance(value, bpy.types.bpy_struct)
               and not (isinstance(value, bpy.types.Image) and path.endswith(".image"))]
    assert blender == []
    thawed = sorted({type(value).__name__ for _, value in seen if dataclasses.is_dataclass(value)
                     and not isinstance(value, mesh_cache.CacheEntry) and not value.__dataclass_params__.frozen})
    assert thawed == []
    with pytest.raises(dataclasses.FrozenInstanceError):
        snapshot.objects[0].model = np.eye(4)
    with pytest.raises(AttributeError):
        snapshot.objects[0].values.outline = None
