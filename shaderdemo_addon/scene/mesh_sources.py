"""Which cached mesh an object instance draws (mesh_cache.py's key): by the object, the depsgraph's
mode when viewport and render can differ, and the instance geometry's index."""

from __future__ import annotations

from .mesh_cache import MeshSource


# Modifiers whose result cannot differ between the viewport and a render when shown in both:
# an object with only these shares one cached mesh between F12 and the viewport.
MODE_INDEPENDENT_MODIFIERS = frozenset({
    "ARMATURE", "ARRAY", "BEVEL", "BOOLEAN", "CAST", "CORRECTIVE_SMOOTH", "CURVE", "DATA_TRANSFER", "DECIMATE",
    "DISPLACE", "EDGE_SPLIT", "HOOK", "LAPLACIANSMOOTH", "LATTICE", "MASK", "MESH_DEFORM", "MIRROR",
    "NORMAL_EDIT", "SCREW", "SHRINKWRAP", "SIMPLE_DEFORM", "SMOOTH", "SOLIDIFY", "SURFACE_DEFORM",
    "TRIANGULATE", "UV_PROJECT", "UV_WARP", "WARP", "WAVE", "WEIGHTED_NORMAL", "WELD", "WIREFRAME",
})


def cache_mode(original, mode: str) -> str:
    """"ANY" when the object's evaluated mesh is the same in viewport and render depsgraphs."""
    if original.type != "MESH":
        return mode  # curves and text have separate viewport and render resolutions
    for modifier in original.modifiers:
        if modifier.type not in MODE_INDEPENDENT_MODIFIERS or modifier.show_viewport != modifier.show_render:
            return mode
    return "ANY"


class MeshSources:
    """Names the evaluated meshes of one depsgraph walk (see mesh_cache's docstring)."""

    def __init__(self, depsgraph) -> None:
        scene = depsgraph.scene_eval
        self.mode = depsgraph.mode
        self.frame = (scene.frame_current, scene.frame_subframe)
        self.scene = scene.original.session_uid
        self._indices: dict[int, dict[int, int]] = {}  # object -> {evaluated mesh pointer: index}
        self._modes: dict[int, str] = {}

    def source(self, ob, original) -> MeshSource:
        uid = original.session_uid
        meshes = self._indices.setdefault(uid, {})
        data = ob.data
        index = meshes.setdefault(data.as_pointer() if data is not None else 0, len(meshes))
        mode = self._modes.get(uid)
        if mode is None:
            mode = self._modes[uid] = cache_mode(original, self.mode)
        data_uid = original.data.session_uid if original.data is not None else 0
        name = original.name if index == 0 else f"{original.name} [instance geometry {index}]"
        return MeshSource(key=(mode, uid, index), depends_on=(uid, data_uid), frame=self.frame, scene=self.scene,
                          name=name)
