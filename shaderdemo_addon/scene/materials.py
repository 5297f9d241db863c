"""What a material shows: its base colour and the image feeding it (the one Blender object the
snapshot keeps: the renderer uploads it)."""

from __future__ import annotations

from dataclasses import dataclass

from . import boundary

DEFAULT_BASE_COLOR = (0.8, 0.8, 0.8, 1.0)  # Blender's default material colour


@dataclass(frozen=True)
class MaterialLook:
    base_color: tuple  # RGBA, linear
    image: object | None  # bpy.types.Image feeding Base Color, or None


def material_look(material, report: boundary.Report | None = None) -> MaterialLook:
    """Viewport display colour x the image of an Image Texture feeding a Base Color input."""
    if material is None:
        return MaterialLook(DEFAULT_BASE_COLOR, None)
    image = None
    tree = material.node_tree
    if tree is not None:
        for node in tree.nodes:
            socket = node.inputs.get("Base Color") if hasattr(node, "inputs") else None
            if socket is None or not socket.is_linked:
                continue
            source = socket.links[0].from_node
            if source.type == "TEX_IMAGE" and source.image is not None:
                image = source.image
                break
    return MaterialLook(boundary.material_color(material, report or boundary.Report()), image)
