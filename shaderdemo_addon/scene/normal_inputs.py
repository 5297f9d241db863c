"""A shader node's Normal input as our surfaces draw it: a Normal Map node (tangent, object or world
space) or a Bump node of an Image Texture, read from the node tree once per frame like the colour
(material_nodes.py). What is read is a SurfaceNormal, which effects/normal_map turns into the
normal slot's per-material inputs; anything else feeding a Normal is Unsupported (named in a warning,
the mesh's normals drawn).
"""

from __future__ import annotations

from dataclasses import dataclass

from .node_links import Unsupported, constant_value, source_socket

# Normal Map > Space, in GLSL code order (normal_map_lib.glsl NORMAL_SPACE_*); BLENDER_* read their
# colour as Blender's own baker writes it (y and z flipped)
NORMAL_SPACES = ("TANGENT", "OBJECT", "WORLD", "BLENDER_OBJECT", "BLENDER_WORLD")
NORMAL_MAP, BUMP = "NORMAL_MAP", "BUMP"
LEGACY_FILTER_WIDTH = 1.0  # the Bump node's Filter Width before it had the input (Blender 4.2): a pixel
FLAT_TANGENT_COLOR = (0.5, 0.5, 1.0)  # the tangent-space colour of the mesh's own normal


@dataclass(frozen=True)
class SurfaceNormal:
    """What perturbs the shading normal of a material: a Normal Map (its `image`'s colour) or a Bump (its
    `image`'s height: the colour's luminance, or its alpha). `image_node` is the Image Texture (its
    image, extension, interpolation, UV map)."""

    kind: str  # NORMAL_MAP or BUMP
    strength: float
    image_node: object
    space: str = "TANGENT"  # a Normal Map's Space
    uv_map: str = ""  # a tangent-space Normal Map's UV map ('' the mesh's active render one)
    directx: bool = False  # a Normal Map's Convention is DirectX (its green channel points down)
    distance: float = 1.0  # a Bump's Distance, negative when Invert is on
    filter_width: float = LEGACY_FILTER_WIDTH  # a Bump's Filter Width (pixels of the height's derivative)
    height_from_alpha: bool = False  # a Bump's Height is the image's Alpha, not its colour

    @property
    def image(self):
        return self.image_node.image

    @property
    def needs_tangents(self) -> bool:
        return self.kind == NORMAL_MAP and self.space == "TANGENT"


def surface_normal(node) -> SurfaceNormal | None:
    """The Normal input of a Principled or Diffuse BSDF: None when nothing (unmuted) feeds it, or what
    does changes nothing (a Normal Map of the flat colour, a Bump of a constant height)."""
    socket = node.inputs.get("Normal")
    found = source_socket(socket) if socket is not None else None
    if found is None:
        return None
    source, _ = found
    if source.type == "NORMAL_MAP":
        return _normal_map(source)
    if source.type == "BUMP":
        return _bump(source)
    raise Unsupported(source, "feeds a Normal (a Normal Map or a Bump of an Image Texture is read)")


def _finite(node, name: str, value: float, low: float, high: float) -> float:
    if value != value or value in (float("inf"), float("-inf")):
        raise Unsupported(node, f"its {name} is not a finite number")
    return min(max(value, low), high)


def _image_texture(node, socket, wanted: set[str]):
    """The Image Texture node feeding `socket` through `wanted` outputs (None: nothing feeds it)."""
    found = source_socket(socket)
    if found is None:
        return None, ""
    source, output = found
    if source.type != "TEX_IMAGE" or output.identifier not in wanted:
        raise Unsupported(source, f"feeds the {node.bl_label}'s {socket.name} (an Image Texture is read)")
    if source.image is None:
        raise Unsupported(source, f"has no image for the {node.bl_label}")
    return source, output.identifier


def _normal_map(node) -> SurfaceNormal | None:
    strength = _finite(node, "Strength", constant_value(node.inputs["Strength"]), 0.0, 1e3)
    image_node, _ = _image_texture(node, node.inputs["Color"], {"Color"})
    color = tuple(float(c) for c in node.inputs["Color"].default_value[:3])
    if node.space not in NORMAL_SPACES:
        raise Unsupported(node, f"its space {node.space}")
    if image_node is None:  # the flat colour changes nothing; another constant is a fixed normal
        if node.space == "TANGENT" and color == FLAT_TANGENT_COLOR:
            return None
        raise Unsupported(node, "has a constant Color (an Image Texture's is read)")
    return SurfaceNormal(NORMAL_MAP, strength, image_node, node.space, node.uv_map,
                         getattr(node, "convention", "OPENGL") == "DIRECTX")


def _bump(node) -> SurfaceNormal | None:
    if source_socket(node.inputs["Normal"]) is not None:
        raise Unsupported(node, "has a Normal input linked (a Bump of the mesh's normal is read)")
    height = node.inputs["Height"]
    image_node, output = _image_texture(node, height, {"Color", "Alpha"})
    if image_node is None:  # a constant height: no slope, the normal unchanged
        return None
    strength = _finite(node, "Strength", constant_value(node.inputs["Strength"]), 0.0, 1.0)
    distance = _finite(node, "Distance", constant_value(node.inputs["Distance"]), -1e3, 1e3)
    width_socket = node.inputs.get("Filter Width")
    width = LEGACY_FILTER_WIDTH if width_socket is None else constant_value(width_socket)
    width = _finite(node, "Filter Width", width, 1e-3, 1e3)
    return SurfaceNormal(BUMP, strength, image_node, distance=-distance if node.invert else distance,
                         filter_width=width, height_from_alpha=output == "Alpha")
