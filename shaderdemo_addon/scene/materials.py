"""What a material shows, read from its node tree (scene/material_nodes.py) once per frame: the base
colour (a constant, or a constant x an Image Texture or a colour attribute), alpha and how it is
drawn (opaque, clipped, dithered, blended), and emission. The images are the one Blender object the
snapshot keeps: the renderer uploads them."""

from __future__ import annotations

import warnings as python_warnings
from dataclasses import dataclass, replace

import numpy as np

from . import boundary
from .material_nodes import Unsupported, shade, source_socket
from .principled import DEFAULT_SURFACE, Bsdf

DEFAULT_BASE_COLOR = (0.8, 0.8, 0.8, 1.0)  # Blender's default material colour
EXTENSIONS = ("REPEAT", "EXTEND", "CLIP", "MIRROR")  # Image Texture > Extension, in GLSL code order
BLEND_MODES = ("OPAQUE", "CLIP", "HASHED", "BLEND")  # how alpha is drawn, in GLSL code order


@dataclass(frozen=True)
class MaterialLook:
    base_color: tuple  # RGBA, linear: the colour (x the image or attribute when there is one) and alpha
    image: object | None = None  # bpy.types.Image of the base colour and/or the alpha, or None
    image_color: bool = False  # the image's colour is the base colour (x base_color)
    extension: str = "REPEAT"  # the Image Texture's Extension
    closest: bool = False  # the Image Texture's Interpolation is Closest
    alpha_from_image: bool = False  # alpha = base_color alpha x the image's alpha
    color_attribute: str | None = None  # the colour attribute whose value is the base colour ('' = default)
    emission: tuple = (0.0, 0.0, 0.0)  # linear RGB added after lighting (colour x strength)
    blend: str = "OPAQUE"  # one of BLEND_MODES
    alpha_threshold: float = 0.5  # CLIP: drawn where alpha >= this
    source: str = "Viewport Display"  # what it was read from, for the material panel
    uv_map: str = ""  # the UV map the Image Texture names ('' = the active one)
    pass_index: int = 0  # Material > Settings > Pass Index (the IndexMA pass)
    drawn: bool = True  # False: nothing of it is drawn (its Material Output has only a Volume)
    backface_culling: bool = False  # Settings > Backface Culling > Camera: back faces not drawn
    shadow_backface_culling: bool = False  # > Shadow: back faces (seen from the light) cast no shadow
    show_backface: bool = True  # Show Backface (Blended): off, only the object's nearest surface blends
    transparent_shadow: bool = True  # Transparent Shadows (EEVEE's, not drawn: the whole surface casts)
    unread: tuple = ()  # what of it is not drawn (each named in the frame's warnings)
    name: str = ""  # the material's name ('' for the default look)
    normal: object = None  # a normal_inputs.SurfaceNormal: its shader's Normal input (effects/normal_map)
    normal_uv_map: str = ""  # the UV map the normal's Image Texture names ('' = the active one)
    bsdf: Bsdf | None = None  # its Principled BSDF's specular (drawn in the Blender light units); None: diffuse
    maps_uv_map: str = ""  # the UV map the image of its Principled inputs (bsdf.maps) names ('' = the active one)

    @property
    def batch_attribute(self) -> str | None:
        """The colour attribute its batches carry ('' the default; None: none): the base colour's, else the
        Principled inputs' (effects/principled_maps)."""
        if self.color_attribute is not None or self.bsdf is None or self.bsdf.maps is None:
            return self.color_attribute
        return self.bsdf.maps.attribute

    @property
    def alpha_mapped(self) -> bool:
        """Its alpha comes from the Principled inputs' image or attribute (effects/principled_maps)."""
        return self.bsdf is not None and self.bsdf.maps is not None and self.bsdf.maps.reads("Alpha")

    @property
    def blended(self) -> bool:
        return self.blend == "BLEND"

    @property
    def tangent_uv_map(self) -> str | None:
        """The UV map whose tangents its batches carry ('' the render one), None when it needs none."""
        return self.normal.uv_map if self.normal is not None and self.normal.needs_tangents else None

    @property
    def images(self) -> tuple:
        """The images its shaders read: the base colour's (or alpha's), the normal input's and the Principled
        inputs' (effects/principled_maps)."""
        normal_image = None if self.normal is None else self.normal.image
        maps_image = None if self.bsdf is None or self.bsdf.maps is None else self.bsdf.maps.image
        return tuple(image for image in (self.image, normal_image, maps_image) if image is not None)


DEFAULT_LOOK = MaterialLook(DEFAULT_BASE_COLOR, bsdf=DEFAULT_SURFACE)  # EEVEE's default surface


def material_look(material, report: boundary.Report | None = None) -> MaterialLook:
    """The look of a material, read once per frame (Report.cached): its node tree's Surface, or its
    Viewport Display colour without nodes (or for a tree this reader does not know, with a warning)."""
    if material is None:
        return DEFAULT_LOOK
    report = report or boundary.Report()
    return report.cached(("material look", material.as_pointer()), lambda: _look(material, report))


def _look(material, report: boundary.Report) -> MaterialLook:
    flags = boundary.material_flags(material, report)
    look = replace(_read_look(material, report), pass_index=int(material.pass_index), name=material.name,
                   backface_culling=bool(flags.use_backface_culling),
                   shadow_backface_culling=bool(flags.use_backface_culling_shadow),
                   show_backface=bool(flags.use_transparency_overlap),
                   transparent_shadow=bool(flags.use_transparent_shadow))
    if look.unread:
        report.warnings.append(f"material '{material.name}': {'; '.join(look.unread)}")
    return look


def _uses_nodes(material) -> bool:
    with python_warnings.catch_warnings():  # Material.use_nodes is deprecated from Blender 5.0 (always on)
        python_warnings.simplefilter("ignore", DeprecationWarning)
        return bool(material.use_nodes) and material.node_tree is not None


def _unit(value: float, nan: float) -> float:
    """value within [0, 1]; NaN -> `nan` (a node's or the material's number, not checked before)."""
    return nan if value != value else min(max(float(value), 0.0), 1.0)


def _output_node(tree):
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.target in {"ALL", "EEVEE"}]
    return next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)


def _blend_mode(material) -> tuple[str, float]:
    """(mode, clip threshold) from the Render Method (Blender 4.2+): Blended blends, Dithered dithers.
    The older Blend Mode (`blend_method`, Alpha Clip) is not read: EEVEE 4.2+ does not either (its
    versioning turns an old Alpha Clip into a Math Greater Than on the alpha, which is read)."""
    return ("BLEND" if material.surface_render_method == "BLENDED" else "HASHED"), 0.5


def _read_look(material, report: boundary.Report) -> MaterialLook:
    owner = f"material '{material.name}'"
    display = boundary.material_color(material, report)
    if not _uses_nodes(material):
        return MaterialLook(tuple(display))
    tree = material.node_tree
    output = _output_node(tree)
    if output is None:
        return _fallback(material, display, report, "it has no Material Output node")
    volume, displacement = (_linked(output, name) for name in ("Volume", "Displacement"))
    unread = (VOLUME_NOT_DRAWN,) if volume else ()
    unread += (DISPLACEMENT_NOT_DRAWN,) if displacement else ()
    try:
        found = _surface_source(output)
        if found is None and volume:  # a volume alone: nothing of it is drawn (not a black box)
            return MaterialLook((0.0, 0.0, 0.0, 0.0), source="a Volume output only (not drawn)", drawn=False)
        if found is None:  # nothing connected: EEVEE renders black
            return MaterialLook((0.0, 0.0, 0.0, 1.0), source="nothing connected to the Material Output",
                                unread=unread)
        shaded = shade(found)
        surface, alpha, emission = shaded.straight()
        unread += shaded.unread
    except Unsupported as unsupported:
        return replace(_fallback(material, display, report, str(unsupported)), unread=unread)
    blend, threshold = _blend_mode(material)
    if alpha.clip is not None:  # a Math Greater Than on the alpha
        blend, threshold = "CLIP", _unit(alpha.clip, 0.5)
    base = np.zeros(3) if surface is None else surface.factor
    base = boundary.computed_color(base, owner, "base colour (from its nodes)", report)
    emission = boundary.computed_color(emission, owner, "emission (from its nodes)", report)
    alpha_factor = _unit(alpha.factor, 1.0)
    if alpha.factor != alpha.factor:
        report.add(owner, "alpha (from its nodes)", alpha.factor, "is not a finite number", "1 (opaque) used", 1.0)
    image_node = surface.source[1] if surface is not None and surface.source and surface.source[0] == "IMAGE" else None
    alpha_node = alpha.source[1] if alpha.source else None
    if alpha_node is not None and image_node is not None and alpha_node.image != image_node.image:
        return _fallback(material, display, report, f"node '{alpha_node.name}' gives the alpha of another image "
                                                    f"than the base colour's")
    texture_node = image_node or alpha_node
    if alpha_node is not None and image_node is None:
        if surface is not None and surface.source is not None:
            return _fallback(material, display, report, f"node '{alpha_node.name}' gives the alpha and an "
                                                        "attribute the colour")
    attribute = surface.source[1] if surface is not None and surface.source and surface.source[0] == "ATTRIBUTE" else None
    try:
        uv_map = _uv_map(texture_node) if texture_node is not None else ""
    except Unsupported as unsupported:
        return _fallback(material, display, report, str(unsupported))
    normal, normal_uv_map = shaded.normal, ""
    if normal is not None:
        try:
            normal_uv_map = _uv_map(normal.image_node)
        except Unsupported as unsupported:
            normal = None
            unread += (f"its 'Normal' input ({unsupported}) is not read: the mesh's normals are drawn",)
    bsdf, maps_uv_map = shaded.bsdf, ""
    if bsdf is not None and bsdf.maps is not None:
        try:
            maps_uv_map = _maps_source(bsdf.maps, attribute)
        except Unsupported as unsupported:
            bsdf = replace(bsdf, maps=None)
            unread += (f"its Principled inputs' image or attribute ({unsupported}) is not read: their own values "
                       "are drawn",)
    source = f"{found.bl_label} '{found.name}'" + (f" + image '{texture_node.image.name}'" if texture_node else "") \
        + (f" + attribute '{attribute or 'default'}'" if attribute is not None else "") \
        + (f" + {normal.kind.replace('_', ' ').lower()} '{normal.image.name}'" if normal is not None else "") \
        + (f" + maps {_maps_named(bsdf.maps)}" if bsdf is not None and bsdf.maps is not None else "")
    return MaterialLook(
        base_color=(*base.tolist(), alpha_factor),
        image=texture_node.image if texture_node is not None else None,
        image_color=image_node is not None,
        extension=texture_node.extension if texture_node is not None else "REPEAT",
        closest=texture_node is not None and texture_node.interpolation == "Closest",
        alpha_from_image=alpha_node is not None,
        color_attribute=attribute,
        emission=tuple(emission.tolist()),
        blend=blend,
        alpha_threshold=threshold,
        source=source,
        uv_map=uv_map,
        unread=unread,
        normal=normal,
        normal_uv_map=normal_uv_map,
        bsdf=bsdf,
        maps_uv_map=maps_uv_map,
    )


VOLUME_NOT_DRAWN = "its Volume output is not drawn (volumes are not drawn; its surface is)"
DISPLACEMENT_NOT_DRAWN = "its Displacement output is not drawn (neither moved nor bump-shaded)"


def _linked(output, name: str) -> bool:
    """Whether the Material Output's input `name` gets something (an unmuted link from an unmuted node)."""
    socket = output.inputs.get(name)
    try:
        return socket is not None and source_socket(socket) is not None
    except Unsupported:  # a muted node: nothing
        return False


def _surface_source(output):
    found = source_socket(output.inputs["Surface"])
    return None if found is None else found[0]


def _uv_map(node) -> str:
    """The UV map an Image Texture's Vector names: '' for the default (nothing linked, a Texture
    Coordinate's UV or a UV Map node without a name); anything else (a Mapping) is not read."""
    found = source_socket(node.inputs["Vector"])
    if found is None:
        return ""
    source, output = found
    if source.type == "UVMAP":
        return source.uv_map
    if source.type == "TEX_COORD" and output.identifier == "UV":
        return ""
    raise Unsupported(source, "feeds an Image Texture's Vector (a UV Map or Texture Coordinate UV is read)")


def _maps_named(maps) -> str:
    return f"'{maps.image.name}'" if maps.image is not None else f"attribute '{maps.attribute or 'default'}'"


def _maps_source(maps, color_attribute: str | None) -> str:
    """The UV map the Principled inputs' image names (''); Unsupported for a Mapping on it, or for a colour
    attribute other than the base colour's (a batch carries one)."""
    if maps.image_node is not None:
        return _uv_map(maps.image_node)
    if color_attribute is not None and color_attribute != maps.attribute:
        raise Unsupported(maps.inputs[0][1].attribute_node, f"reads attribute '{maps.attribute or '(default)'}' "
                                                            f"beside the base colour's '{color_attribute or '(default)'}'")
    return ""


def _fallback(material, display, report: boundary.Report, why: str) -> MaterialLook:
    report.warnings.append(f"material '{material.name}': {why} is not read; its Viewport Display colour is used")
    return MaterialLook(tuple(display), source="Viewport Display (its nodes are not read)")


def shown_color_socket(material):
    """The unlinked colour input of the shader node the material's Surface comes from (Principled Base
    Color, Diffuse or Emission Color): what the material panel edits. None for anything else."""
    if not _uses_nodes(material):
        return None
    output = _output_node(material.node_tree)
    try:
        node = _surface_source(output) if output is not None else None
    except Unsupported:
        return None
    names = {"BSDF_PRINCIPLED": "Base Color", "BSDF_DIFFUSE": "Color", "EMISSION": "Color"}
    socket = node.inputs.get(names[node.type]) if node is not None and node.type in names else None
    return socket if socket is not None and not socket.is_linked else None
