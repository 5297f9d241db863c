"""The mesh cache: which extracted mesh (scene/mesh_read.py) an object draws, and how long it is kept.

Identity and invalidation (docs/architecture.md: The pipeline):
- An entry is keyed by `MeshSource.key`: (depsgraph mode, or "ANY" when the object's
  mesh cannot differ between viewport and render; the original object; the index of the
  geometry among that object's distinct evaluated meshes this frame: 0 for an object's own
  mesh, 1, 2, ... for each Geometry Nodes instance geometry it generates, in the depsgraph's
  deterministic order).
- It is valid while no geometry *edit* of the IDs it depends on was reported (depsgraph
  updates: `mark_edited`) and, for geometry that changes with time, while the frame is the
  one it was extracted at. Time dependence is learned from frame changes (`frame_changed`):
  what a frame change reports as a geometry update is time-dependent; everything else in
  that scene is not, so static meshes are reused at every frame.
- Entries unused for a while (a deleted object, a scene no longer rendered) are freed.

Only identity, invalidation and lifetime live here: what layers above make from an entry (its GPU
buffers: draw/mesh_buffers.py; an effect's data: effects/outline/hull.py) hangs off it and goes
with it.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..core.cache_lifetime import ExpiresUnusedEntries
from .mesh_read import MeshArrays, arrays_from_raw, bounds_of, read_mesh, read_triangles

_versions = itertools.count(1)


@dataclass
class CacheEntry:
    signature: tuple  # edit generations of the IDs it depends on, and its shape counts
    arrays: MeshArrays
    fingerprint: bytes = b""  # RawMesh.fingerprint of what it was made from
    buffers: object = None  # its GPU buffers, made when first drawn (draw/mesh_buffers.py): scene/ uploads nothing
    derived: dict = field(default_factory=dict)  # what effects make from this mesh, under a key each picks
    # (effects/outline/hull.py). A re-extracted mesh is a new entry: no stale buffers or derived data.
    tessellated: dict = field(default_factory=dict)  # settings -> CacheEntry of the subdivided mesh
    version: int = field(default_factory=lambda: next(_versions))  # unique per extraction: what shadow keys use
    frame: tuple = ()  # (frame, subframe) it was extracted at
    scene: int = 0  # session_uid of the scene it was extracted for
    epoch: int = 0  # that scene's frame-change count at extraction
    name: str = ""
    last_used: tuple = (0, 0.0)  # ExpiresUnusedEntries.use_stamp()


@dataclass(frozen=True)
class MeshSource:
    """Which evaluated mesh an object instance draws, and what its content depends on."""

    key: tuple  # (mode or "ANY", original object session_uid, geometry index)
    depends_on: tuple  # session_uids (object, its data) whose geometry edits invalidate the mesh
    frame: tuple  # (frame, subframe) of the depsgraph
    scene: int  # session_uid of the depsgraph's scene
    name: str  # for statistics
    shape: tuple = ()  # mesh_sources.shape_signature: topology counts, a guard besides the edit generations


def tessellated_arrays(arrays: MeshArrays, settings: tuple) -> MeshArrays:
    """The subdivided mesh as drawable arrays (its own corners; every triangle edge for the wireframe)."""
    from .tessellation import tessellate

    result = tessellate(arrays, *settings)
    by_material = {int(m): result.triangles[start:end] for m, start, end in result.material_ranges}
    edges = np.take(result.triangles, [0, 1, 1, 2, 2, 0], axis=1).reshape(-1, 2)
    positions = result.positions
    return MeshArrays(
        corner_positions=positions, corner_normals=result.normals, corner_uvs=result.uvs,
        triangles_by_material=by_material, vertex_positions=positions, edges=edges,
        dropped_triangles=0, dropped_edges=0, bounds=bounds_of(positions),
        corner_vertices=np.arange(len(positions)),
    )


class MeshCache(ExpiresUnusedEntries):
    """Extracted arrays keyed by MeshSource.key (see the module docstring).

    session_uid, unlike a name, is never reused within a session: a new object that
    takes a deleted object's name does not inherit its cached mesh. Unused entries go after a
    while (ExpiresUnusedEntries), an entry of a deleted object at once.
    """

    def __init__(self) -> None:
        super().__init__()
        self._entries: dict[tuple, CacheEntry] = {}
        self._edit_generation: dict[int, int] = {}
        self._time_dependent: dict[int, set[int]] = {}  # scene -> ids a frame change updates
        self._frame_epoch: dict[int, int] = {}  # scene -> frame changes seen
        self.extracted_this_frame: list[str] = []
        self.uploaded_this_frame: list[str] = []  # entries whose GPU buffers were made (draw/mesh_buffers.py)
        self.tessellated_this_frame: list[str] = []
        self.verified_this_frame: list[str] = []
        self.restored_this_frame: list[str] = []  # slim entries whose arrays were read again (drop_drawn_arrays)
        # (entry, object values) -> whether drawing it reads its CPU arrays: set each frame by the snapshot
        # from the effects' mesh_arrays_needed hooks
        self.arrays_needed: Callable = lambda entry, values: False
        self._drawn_with: dict[int, tuple] = {}  # id(entry) -> (entry, the values of the objects drawing it)

    def mark_edited(self, id_uid: int) -> None:
        """A depsgraph reported a geometry edit of this object or mesh (not a frame change)."""
        self._edit_generation[id_uid] = self._edit_generation.get(id_uid, 0) + 1

    def frame_changed(self, scene_uid: int, updated_uids) -> None:
        """A frame change of an existing depsgraph updated these IDs' geometry: they are the
        scene's time-dependent geometry; all its other meshes are the same at every frame."""
        self._frame_epoch[scene_uid] = self._frame_epoch.get(scene_uid, 0) + 1
        self._time_dependent[scene_uid] = set(updated_uids)

    def begin_frame(self) -> None:
        super().begin_frame()
        self.tessellated_this_frame = []
        self.extracted_this_frame = []
        self.uploaded_this_frame = []
        self.verified_this_frame = []
        self.restored_this_frame = []
        self._drawn_with = {}

    def _valid(self, entry: CacheEntry, source: MeshSource, signature: tuple) -> bool:
        if entry.signature != signature:
            return False
        if entry.frame == source.frame:
            return True
        # Another frame: reusable if a frame change of this scene was seen since the
        # extraction and did not report this geometry as changing with time.
        time_dependent = self._time_dependent.get(source.scene, ())
        return (entry.scene == source.scene and self._frame_epoch.get(source.scene, 0) > entry.epoch
                and not any(uid in time_dependent for uid in source.depends_on))

    def arrays_for(self, source: MeshSource, object_eval, values=None) -> CacheEntry | None:
        """Cached or freshly extracted arrays for an evaluated mesh-like object (None: no mesh), drawn with
        the object's `values`: a slim entry (drop_drawn_arrays) that they need the arrays of is read again.

        An entry in doubt (an edit was reported, or another frame of time-dependent geometry)
        is compared by fingerprint first: Blender reports a geometry update for every property
        change of an object, ours included, and most of those change nothing."""
        signature = (tuple(self._edit_generation.get(uid, 0) for uid in source.depends_on), source.shape)
        entry = self._entries.get(source.key)
        if entry is None or not self._valid(entry, source, signature):
            mesh = object_eval.to_mesh()
            if mesh is None:
                return None
            try:
                raw = read_mesh(mesh, triangles=False)
                fingerprint = raw.fingerprint()
                if entry is not None and entry.fingerprint == fingerprint:
                    self.verified_this_frame.append(source.name)
                else:
                    read_triangles(mesh, raw)
                    entry = CacheEntry(signature=signature, arrays=arrays_from_raw(raw), fingerprint=fingerprint,
                                       name=source.name)
                    self._entries[source.key] = entry
                    self.extracted_this_frame.append(source.name)
            finally:
                object_eval.to_mesh_clear()
            entry.signature, entry.frame, entry.scene = signature, source.frame, source.scene
            entry.epoch = self._frame_epoch.get(source.scene, 0)
        if not entry.arrays.resident and self.arrays_needed(entry, values):
            self._read_again(entry, object_eval)
        self._drawn_with.setdefault(id(entry), (entry, []))[1].append(values)
        entry.last_used = self.use_stamp()
        return entry

    def _read_again(self, entry: CacheEntry, object_eval) -> None:
        """The slim entry's arrays, read again from the same (unchanged) mesh; its buffers and derived data kept."""
        mesh = object_eval.to_mesh()
        try:
            arrays = arrays_from_raw(read_mesh(mesh))
        finally:
            object_eval.to_mesh_clear()
        arrays.corner_tangents, arrays.corner_colors = entry.arrays.corner_tangents, entry.arrays.corner_colors
        entry.arrays = arrays
        self.restored_this_frame.append(entry.name)

    def drop_drawn_arrays(self) -> int:
        """After a frame: drop the CPU arrays of the meshes it drew whose GPU buffers exist and that nothing
        drawing them reads (arrays_needed), so a mesh is not in memory twice. How many it dropped."""
        dropped = 0
        for entry, values in self._drawn_with.values():
            if entry.buffers is not None and entry.arrays.resident and \
                    not any(self.arrays_needed(entry, v) for v in values):
                entry.arrays.drop_resident()
                dropped += 1
        return dropped

    @property
    def resident_bytes(self) -> int:
        """The bytes of the cached meshes' CPU arrays (tessellated ones included)."""
        entries = [*self._entries.values(), *(t for e in self._entries.values() for t in e.tessellated.values())]
        return sum(e.arrays.resident_bytes for e in entries)

    def tessellated(self, entry: CacheEntry, settings: tuple, name: str) -> CacheEntry:
        """The entry's mesh subdivided with `settings` (edge, inside, partitioning, surface):
        re-used while neither the mesh nor the settings change; only the latest is kept."""
        result = entry.tessellated.get(settings)
        if result is None:
            result = CacheEntry(signature=entry.signature + (settings,), arrays=tessellated_arrays(entry.arrays, settings),
                                name=name)
            entry.tessellated = {settings: result}
            self.tessellated_this_frame.append(name)
        return result

    def end_frame(self, live_object_uids) -> None:
        """Free entries unused for `keep_frames` frames and `keep_seconds`, and at once those
        whose object was deleted (`live_object_uids()`: the session_uids that still exist)."""
        unused = [k for k, e in self._entries.items() if not self.used_this_frame(e.last_used)]
        if not unused:
            return
        live = live_object_uids()
        now = time.monotonic()
        for key in unused:
            entry = self._entries[key]
            if key[1] not in live or self.unused_long_enough(entry.last_used, now):
                del self._entries[key]
                self.freed_this_frame.append(entry.name)

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        self._entries.clear()
        self._edit_generation.clear()
        self._time_dependent.clear()
        self._frame_epoch.clear()

