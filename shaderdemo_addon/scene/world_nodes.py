"""What a World's node tree gives as light, read once a frame into a `WorldSource` the world effect
(effects/world) turns into maps: an Environment Texture's image with the Mapping Blender applies to
its vector (read here, exactly: every texel of the map), or, for any other tree (the Sky Texture and
whatever else Cycles renders), a bake of the World by Cycles (scene/world_bake.py). A uniform World
is none of this: it stays the one colour light_units.world_color reads.

The source's `key` is what its maps are made from (the image's identity and state, the tree's values),
so a cached map is rebuilt exactly when the World or its image changes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .light_units import _source_node, _uses_nodes
from .world_maps import MISSING_IMAGE

IMAGE, BAKE = "IMAGE", "BAKE"
DEFAULT_SUN_THRESHOLD = 10.0  # EEVEE's World > Sun > Threshold default (4.2+)
COORDINATE_OUTPUTS = {"Generated", "Object"}  # a World's view direction (Object: without an object)
MAX_STRENGTH = 1.0e6  # a Background's Strength socket's own limit


@dataclass(frozen=True, eq=False)
class WorldSource:
    kind: str  # IMAGE (an Environment Texture read here) or BAKE (Cycles renders the World)
    world_name: str
    key: tuple  # what the maps are made from: equal keys, equal maps
    sun_threshold: float  # EEVEE's: radiance above it becomes a sun (0: none)
    world: object = None  # the original bpy World (BAKE)
    image: object = None  # the bpy Image (IMAGE; None: missing, drawn magenta)
    linear: np.ndarray | None = None  # IMAGE: image direction = normalize(linear @ d + offset)
    offset: np.ndarray | None = None
    strength: float = 1.0  # the Background's (IMAGE)
    notes: tuple = ()  # warnings: what of the World is drawn differently
    sun_shadow: bool = False  # EEVEE's World > Sun > Shadow: ours lights without one (warned)


def _output_surface(tree):
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_WORLD" and getattr(n, "target", "ALL") in {"ALL", "EEVEE"}]
    output = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    return None if output is None else _source_node(output.inputs["Surface"])


def _euler_matrix(rotation) -> np.ndarray:
    """Blender's euler_to_mat3 of an XYZ Euler: Rz Ry Rx."""
    x, y, z = (float(a) for a in rotation)
    cx, sx, cy, sy, cz, sz = np.cos(x), np.sin(x), np.cos(y), np.sin(y), np.cos(z), np.sin(z)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _safe_inverse(scale) -> np.ndarray:
    scale = np.asarray(scale, dtype=np.float64)
    return np.divide(1.0, scale, out=np.zeros(3), where=scale != 0.0)


def mapping_affine(vector_type: str, location, rotation, scale) -> tuple[np.ndarray, np.ndarray]:
    """(linear, offset) of a Mapping node on a direction, as Blender's mapping applies it."""
    rotate = _euler_matrix(rotation)
    location, scale = np.asarray(location, dtype=np.float64), np.asarray(scale, dtype=np.float64)
    if vector_type == "POINT":
        return rotate @ np.diag(scale), location
    if vector_type == "TEXTURE":
        linear = np.diag(_safe_inverse(scale)) @ rotate.T
        return linear, -linear @ location
    if vector_type == "NORMAL":
        return rotate @ np.diag(_safe_inverse(scale)), np.zeros(3)
    return rotate @ np.diag(scale), np.zeros(3)  # VECTOR


def _environment_vector(node, owner: str):
    """(linear, offset, notes): what the Environment Texture's vector applies to the view direction;
    None when it is not one we read (something other than Texture Coordinate -> Mapping). A Mapping
    value that is not finite is not used (the identity), said in the notes."""
    source = _source_node(node.inputs["Vector"])
    linear, offset, notes = np.eye(3), np.zeros(3), ()
    if source is None:
        return linear, offset, notes
    if source.type == "MAPPING":
        names = ("Location", "Rotation", "Scale")
        sockets = [_input(source, name) for name in names]  # a Vector or Normal Mapping has no Location
        if any(socket is not None and _source_node(socket) is not None for socket in sockets):
            return None
        values = [np.array(socket.default_value[:3] if socket is not None else default, dtype=np.float64)
                  for socket, default in zip(sockets, ((0.0,) * 3, (0.0,) * 3, (1.0,) * 3))]
        bad = [f"{name} = {tuple(v.tolist())}" for name, v in zip(names, values) if not np.all(np.isfinite(v))]
        if bad:
            notes = (f"{owner}: Mapping '{source.name}' {', '.join(bad)} is not finite: the Mapping is not used",)
        else:
            linear, offset = mapping_affine(source.vector_type, *values)
        source = _source_node(_input(source, "Vector"))
        if source is None:
            return linear, offset, notes
    if source.type != "TEX_COORD" or getattr(source, "object", None) is not None:
        return None
    return (linear, offset, notes) if _used_output(source) in COORDINATE_OUTPUTS else None


def _input(node, identifier: str):
    """A node's input socket by identifier, None when the node (its type, its mode) has none or does
    not use it (a Vector Mapping's Location)."""
    return next((s for s in node.inputs if s.identifier == identifier and getattr(s, "enabled", True)), None)


def _used_output(node) -> str | None:
    names = [o.name for o in node.outputs if o.is_linked]
    return names[0] if len(names) == 1 else None


def _fingerprint(tree) -> tuple:
    """The tree's values: every node's settings and unlinked inputs, and its links (a BAKE's key)."""
    nodes = []
    for node in sorted(tree.nodes, key=lambda n: n.name):
        props = []
        for prop in node.bl_rna.properties:
            if prop.is_readonly or prop.identifier in {"location", "width", "height", "select", "color", "label",
                                                       "show_options", "show_preview", "hide", "use_custom_color",
                                                       "location_absolute", "show_texture", "parent"}:
                continue
            value = getattr(node, prop.identifier, None)
            props.append((prop.identifier, _plain(value)))
        inputs = tuple((s.identifier, _plain(getattr(s, "default_value", None))) for s in node.inputs if not s.is_linked)
        nodes.append((node.name, node.bl_idname, tuple(props), inputs))
    links = tuple(sorted((l.from_node.name, l.from_socket.identifier, l.to_node.name, l.to_socket.identifier,
                          l.is_muted) for l in tree.links))
    return tuple(nodes), links


def _plain(value):
    if isinstance(value, (int, float, str, bool, type(None))):
        return value
    if hasattr(value, "filepath") and hasattr(value, "pixels"):  # an Image
        return ("image", *image_state(value))
    if hasattr(value, "bl_rna"):  # another ID or struct
        return ("id", getattr(value, "name", ""))
    try:
        return tuple(_plain(v) for v in value)
    except TypeError:
        return repr(value)


def image_state(image) -> tuple:
    """An image's identity and state: a new file, size, colour space or source changes it (a repaint
    or reload is an Image update, which drops the maps made from it: effects/world WorldCache)."""
    return (image.name, image.filepath_raw, image.source, tuple(image.size), image.colorspace_settings.name)


def world_source(world) -> WorldSource | None:
    """The World's light when it is not one uniform colour (None: uniform, or no World)."""
    if world is None or not _uses_nodes(world) or world.node_tree is None:
        return None
    source = _output_surface(world.node_tree)
    if source is None:
        return None
    if source.type in {"BACKGROUND", "EMISSION"}:
        color, strength = source.inputs["Color"], source.inputs["Strength"]
        if _source_node(color) is None and _source_node(strength) is None:
            return None
    owner = f"World '{world.name}'"
    threshold, notes = float(getattr(world, "sun_threshold", DEFAULT_SUN_THRESHOLD)), ()
    if not (np.isfinite(threshold) and threshold >= 0.0):
        notes = (f"{owner}: sun_threshold = {threshold} is not a number >= 0: {DEFAULT_SUN_THRESHOLD:g} (the "
                 "default) used",)
        threshold = DEFAULT_SUN_THRESHOLD
    shadow = bool(getattr(world, "use_sun_shadow", False))
    image_source = _image_source(world, source, threshold, owner)
    if image_source is not None:
        return replace(image_source, sun_shadow=shadow, notes=notes + image_source.notes)
    original = getattr(world, "original", world)
    if any(n.type == "LIGHT_PATH" for n in world.node_tree.nodes):
        notes += (f"{owner} uses a Light Path node: its light is baked as the camera sees the World",)
    return WorldSource(BAKE, world.name, (BAKE, world.name, threshold,
                                          _fingerprint(world.node_tree)), threshold, world=original, notes=notes,
                       sun_shadow=shadow)


def _image_source(world, background, threshold: float, owner: str) -> WorldSource | None:
    """An Environment Texture (equirectangular) x an unlinked Strength into a Background."""
    if background.type != "BACKGROUND" or _source_node(background.inputs["Strength"]) is not None:
        return None
    node = _source_node(background.inputs["Color"])
    if node is None or node.type != "TEX_ENVIRONMENT" or node.projection != "EQUIRECTANGULAR":
        return None
    vector = _environment_vector(node, owner)
    if vector is None:
        return None
    linear, offset, notes = vector
    strength = float(background.inputs["Strength"].default_value)
    if not (np.isfinite(strength) and 0.0 <= strength <= MAX_STRENGTH):
        used = 1.0 if not np.isfinite(strength) else float(np.clip(strength, 0.0, MAX_STRENGTH))
        notes += (f"{owner}: Background Strength = {strength} is not within [0, {MAX_STRENGTH:g}]: {used:g} used",)
        strength = used
    image = getattr(node, "image", None)
    image = getattr(image, "original", image)
    image_key = image_state(image) if image is not None else ("missing",)
    key = (IMAGE, world.name, image_key, linear.tobytes(), offset.tobytes(), strength, threshold)
    return WorldSource(IMAGE, world.name, key, threshold, image=image, linear=linear, offset=offset,
                       strength=strength, notes=notes)


def srgb_to_linear(values) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    return np.where(values <= 0.04045, values / 12.92, ((np.maximum(values, 0.04045) + 0.055) / 1.055) ** 2.4)


def image_pixels(image) -> np.ndarray | None:
    """(h, w, 3) an image's pixels in linear light (rows bottom-up); None when it cannot be loaded."""
    if image is None:
        return None
    if not image.has_data and image.source == "FILE":
        try:
            image.reload()
        except RuntimeError:
            return None
    width, height = image.size
    if width == 0 or height == 0:
        return None
    flat = np.empty(width * height * image.channels, np.float32)
    image.pixels.foreach_get(flat)
    rgb = flat.reshape(height, width, image.channels)[..., :3].astype(np.float64)
    if image.channels < 3:
        rgb = np.repeat(flat.reshape(height, width, image.channels)[..., :1], 3, axis=-1).astype(np.float64)
    if not image.is_float and image.colorspace_settings.name == "sRGB":
        rgb = srgb_to_linear(rgb)
    return rgb


def missing_image_pixels() -> np.ndarray:
    """A 2 x 1 map of Blender's missing-image magenta."""
    return np.broadcast_to(np.asarray(MISSING_IMAGE, dtype=np.float64), (1, 2, 3)).copy()
