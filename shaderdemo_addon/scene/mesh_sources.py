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
    """Names the evaluated meshes of one depsgraph walk (see mesh_cache's docstring).

    An object's own mesh is index 0 without reading its evaluated data: `ob.data` of an evaluated
    object with a Subdivision Surface modifier builds the subdivided mesh on first access (~50 ms
    for a 60k-triangle Suzanne, every F12, whose render depsgraph is new), which a cached mesh does
    not need. An instance reads its data pointer: index 0 when it is that object's own evaluated
    mesh (a collection instance of a visible object), else 1, 2, ... in the depsgraph's order."""

    def __init__(self, depsgraph) -> None:
        scene = depsgraph.scene_eval
        self.depsgraph = depsgraph
        self.mode = depsgraph.mode
        self.frame = (scene.frame_current, scene.frame_subframe)
        self.scene = scene.original.session_uid
        self._indices: dict[int, dict[int, int]] = {}  # object -> {instance mesh pointer: index}
        self._modes: dict[int, str] = {}

    def source(self, ob, original, is_instance: bool = False) -> MeshSource:
        uid = original.session_uid
        if is_instance:
            meshes = self._indices.get(uid)
            if meshes is None:
                # a curve's own data is no mesh: its evaluated mesh, an instance, is index 0
                meshes = self._indices[uid] = {self._own_pointer(original): 0} if original.type == "MESH" else {}
            data = ob.data
            index = meshes.setdefault(data.as_pointer() if data is not None else 0, len(meshes))
            shape = shape_signature(ob.type, data)
        else:
            index = 0
            # the original's counts and its modifiers' settings (a render-only change, e.g. render_levels,
            # reaches no handler in a script): no evaluation
            shape = shape_signature(ob.type, original.data) + modifier_signature(original)
        mode = self._modes.get(uid)
        if mode is None:
            mode = self._modes[uid] = cache_mode(original, self.mode)
        data_uid = original.data.session_uid if original.data is not None else 0
        name = original.name if index == 0 else f"{original.name} [instance geometry {index}]"
        return MeshSource(key=(mode, uid, index), depends_on=(uid, data_uid), frame=self.frame, scene=self.scene,
                          name=name, shape=shape)

    def _own_pointer(self, original) -> int:
        """The object's own evaluated mesh (0: none, or not in this depsgraph)."""
        try:
            own = original.evaluated_get(self.depsgraph).data
        except (RuntimeError, ReferenceError, TypeError):
            return 0
        return own.as_pointer() if own is not None else 0


def shape_signature(kind: str, data) -> tuple:
    """Counts that change whenever topology changes (a cheap guard besides the handlers). Curves and
    text: their mesh only exists through to_mesh; the edit generations alone decide."""
    if kind != "MESH" or data is None:
        return (kind,)
    return (len(data.vertices), len(data.loops), len(data.polygons), len(data.edges))


_modifier_fields: dict[str, tuple] = {}  # modifier type -> its RNA fields of plain value or ID


def modifier_signature(original) -> tuple:
    """Every setting of the object's modifiers (RNA fields, ID pointers by session_uid, Geometry
    Nodes inputs), to tell a changed evaluated mesh from the original without evaluating it."""
    signature = []
    for modifier in getattr(original, "modifiers", ()):
        names = _modifier_fields.get(modifier.type)
        if names is None:
            names = _modifier_fields[modifier.type] = tuple(
                p.identifier for p in modifier.bl_rna.properties
                if p.type in {"BOOLEAN", "INT", "FLOAT", "ENUM", "STRING", "POINTER"} and p.identifier != "rna_type")
        values = [modifier.type]
        for name in names:
            values.append(_plain(getattr(modifier, name, None)))
        if modifier.type == "NODES":  # its inputs are ID properties
            values += [(key, _plain(modifier[key])) for key in modifier.keys()]
        signature.append(tuple(values))
    return tuple(signature)


def _plain(value):
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, set):
        return tuple(sorted(value))
    uid = getattr(value, "session_uid", None)
    if uid is not None:
        return ("ID", uid)
    try:
        return tuple(_plain(v) for v in value)
    except TypeError:
        return repr(type(value))  # a struct (e.g. a curve mapping): not compared
