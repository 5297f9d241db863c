"""A material's node tree as the few numbers our surface shaders take: what reaches the Material
Output's Surface, evaluated on the CPU once per frame (a Principled tree reads in ~0.1 ms:
benchmarks/eevee_materials.py measures it).

A colour is `factor x source`: `factor` an RGB constant, `source` 1 (a constant colour), an
Image Texture's colour or a colour attribute; alpha likewise (`factor x` an image's alpha or 1).
Colour nodes on constants are evaluated exactly; a node this reader does not know makes the
material fall back to its Viewport Display colour, with a warning naming the material and the node.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import numpy as np

from .node_links import Unsupported, constant_value, source_socket
from .normal_inputs import surface_normal
from .principled import Bsdf, read_bsdf

MISSING_IMAGE = (1.0, 0.0, 1.0)  # what EEVEE shows for an Image Texture without an image


@dataclass(frozen=True)
class Color:
    """factor (rgb) x source: None (the constant 1), ('IMAGE', node) or ('ATTRIBUTE', name)."""

    factor: np.ndarray
    source: tuple | None = None

    @staticmethod
    def constant(rgb) -> "Color":
        return Color(np.asarray(rgb[:3], dtype=np.float64))


@dataclass(frozen=True)
class Alpha:
    """factor x source: None (1) or ('IMAGE', node) (that image's alpha); `clip`: a Math Greater Than
    of it (Blender 4.2+'s Alpha Clip, as its versioning of older files writes it) keeps it where it is
    above this threshold, as 1, and drops it elsewhere."""

    factor: float
    source: tuple | None = None
    clip: float | None = None


@dataclass(frozen=True)
class Shade:
    """What a shader node gives, premultiplied by its coverage unless `alpha` has a source: the
    diffuse surface colour (None: none, as for an emission), its coverage (1 - transparency) and the
    emitted colour. Straight (not premultiplied) when the alpha comes from an image."""

    surface: Color | None
    alpha: Alpha
    emission: np.ndarray
    unread: tuple = ()  # what of the shader is not drawn (principled_unread), named in a warning
    normal: object = None  # a normal_inputs.SurfaceNormal: what its Normal input perturbs the normal with
    bsdf: Bsdf | None = None  # a Principled BSDF's specular inputs (None: the surface is diffuse alone)

    def straight(self) -> tuple[Color | None, Alpha, np.ndarray]:
        """(surface, alpha, emission) not premultiplied: what the shader takes."""
        if self.alpha.source is not None or self.alpha.clip is not None:
            return self.surface, self.alpha, self.emission
        coverage = self.alpha.factor
        scale = 1.0 / coverage if coverage > 0.0 else 0.0
        surface = None if self.surface is None else Color(self.surface.factor * scale, self.surface.source)
        return surface, self.alpha, self.emission * scale


def _input(node, *names):
    """The input of `node` with the first of these identifiers (a Mix node's A_Color, not its
    A_Float: all are named "A") or names."""
    inputs = node.inputs
    for name in names:
        socket = inputs.get(name)
        if socket is not None and socket.identifier == name:
            return socket
    for name in names:
        for socket in inputs:
            if socket.identifier == name:
                return socket
    for name in names:
        if inputs.get(name) is not None:
            return inputs[name]
    raise Unsupported(node, f"no input {names[0]}")


def color_value(socket) -> Color:
    """The colour reaching a colour input."""
    found = source_socket(socket)
    if found is None:
        return Color.constant(socket.default_value)
    node, output = found
    kind = node.type
    if kind == "RGB":
        return Color.constant(node.outputs[0].default_value)
    if kind == "TEX_IMAGE":
        if output.identifier != "Color":
            raise Unsupported(node, "its Alpha feeds a colour")
        if node.image is None:
            return Color.constant(MISSING_IMAGE)
        return Color(np.ones(3), ("IMAGE", node))
    if kind in {"VERTEX_COLOR", "ATTRIBUTE"}:
        if kind == "ATTRIBUTE" and (node.attribute_type != "GEOMETRY" or output.identifier != "Color"):
            raise Unsupported(node, "only a geometry attribute's Color output is read")
        name = node.layer_name if kind == "VERTEX_COLOR" else node.attribute_name
        return Color(np.ones(3), ("ATTRIBUTE", name))
    if kind == "MIX" and node.data_type == "RGBA":
        return _mix(node, node.blend_type, _input(node, "Factor_Float", "Factor"), _input(node, "A_Color"),
                    _input(node, "B_Color"), node.clamp_result, getattr(node, "clamp_factor", True))
    if kind == "MIX_RGB":  # the legacy node of older files
        return _mix(node, node.blend_type, _input(node, "Fac"), _input(node, "Color1"), _input(node, "Color2"),
                    node.use_clamp, True)
    if kind == "INVERT":
        factor, color = constant_value(_input(node, "Fac")), _constant_color(node, _input(node, "Color"))
        return Color.constant((1.0 - factor) * color + factor * (1.0 - color))
    if kind == "HUE_SAT":
        return Color.constant(_hue_saturation(node))
    raise Unsupported(node)


def _constant_color(node, socket) -> np.ndarray:
    color = color_value(socket)
    if color.source is not None:
        raise Unsupported(node, "only constant colours are mixed (an image or attribute feeds it)")
    return color.factor


def _mix(node, blend: str, factor_socket, a_socket, b_socket, clamp_result: bool, clamp_factor: bool) -> Color:
    """Blender's Mix Color, exactly: Mix, Multiply, Add, Subtract, Screen, Darken, Lighten,
    Difference on constants; Multiply of an image or attribute by a constant too."""
    factor = constant_value(factor_socket)
    if clamp_factor:
        factor = min(max(factor, 0.0), 1.0)
    a, b = color_value(a_socket), color_value(b_socket)
    if blend == "MULTIPLY" and (a.source is None) != (b.source is None):  # a (1 - f + f b)
        if a.source is not None:
            return _clamped(Color(a.factor * (1.0 - factor + factor * b.factor), a.source), clamp_result, node)
        if factor == 1.0:
            return _clamped(Color(a.factor * b.factor, b.source), clamp_result, node)
        raise Unsupported(node, "multiplies a constant by an image or attribute (B) with a factor below 1")
    if a.source is not None or b.source is not None:
        if blend == "MIX" and factor == 0.0:
            return _clamped(a, clamp_result, node)
        if blend == "MIX" and factor == 1.0:
            return _clamped(b, clamp_result, node)
        raise Unsupported(node, f"{blend.lower()} of an image or attribute")
    a, b, f = a.factor, b.factor, factor
    ops = {
        "MIX": lambda: (1 - f) * a + f * b,
        "MULTIPLY": lambda: a * (1 - f + f * b),
        "ADD": lambda: a + f * b,
        "SUBTRACT": lambda: a - f * b,
        "SCREEN": lambda: 1 - (1 - f + f * (1 - b)) * (1 - a),
        "DARKEN": lambda: (1 - f) * a + f * np.minimum(a, b),
        "LIGHTEN": lambda: (1 - f) * a + f * np.maximum(a, b),
        "DIFFERENCE": lambda: (1 - f) * a + f * np.abs(a - b),
    }
    if blend not in ops:
        raise Unsupported(node, f"blend mode {blend}")
    return _clamped(Color.constant(ops[blend]()), clamp_result, node)


def _clamped(color: Color, clamp: bool, node) -> Color:
    if not clamp:
        return color
    if color.source is not None and np.any(color.factor > 1.0):
        raise Unsupported(node, "clamps an image or attribute scaled above 1")
    return Color(np.clip(color.factor, 0.0, 1.0), color.source)


def _hue_saturation(node) -> np.ndarray:
    """Blender's Hue/Saturation/Value on a constant colour (node_hue_sat in its GLSL)."""
    hue, saturation, value = (constant_value(_input(node, n)) for n in ("Hue", "Saturation", "Value"))
    factor = constant_value(_input(node, "Fac"))
    color = _constant_color(node, _input(node, "Color"))
    if not (np.all(np.isfinite(color)) and np.isfinite([hue, saturation, value, factor]).all()):
        raise Unsupported(node, "a value is not a finite number")
    h, s, v = colorsys.rgb_to_hsv(*color)
    h = (h + hue + 0.5) % 1.0
    s = min(max(s * saturation, 0.0), 1.0)
    shifted = np.array(colorsys.hsv_to_rgb(h, s, v * value))
    return np.maximum(factor * shifted + (1.0 - factor) * color, 0.0)


def alpha_value(socket) -> Alpha:
    """The alpha reaching a Principled BSDF's Alpha: a constant, or an image's Alpha (x a constant)."""
    found = source_socket(socket)
    if found is None:
        return Alpha(float(socket.default_value))
    node, output = found
    if node.type == "VALUE":
        return Alpha(float(node.outputs[0].default_value))
    if node.type == "TEX_IMAGE" and output.identifier == "Alpha" and node.image is not None:
        return Alpha(1.0, ("IMAGE", node))
    if node.type == "MATH" and node.operation in MATH:
        first = alpha_value(node.inputs[0])
        second = constant_value(node.inputs[1])
        if first.source is None and first.clip is None:
            value = MATH[node.operation](first.factor, second)
            return Alpha(min(max(value, 0.0), 1.0) if node.use_clamp else value)
        if node.operation == "GREATER_THAN" and first.clip is None:
            return Alpha(1.0, first.source, clip=second / first.factor if first.factor > 0 else np.inf)
    raise Unsupported(node, "feeds Alpha (a constant, an Image Texture's Alpha or a Math of them is read)")


MATH = {  # Blender's Math node on constants (and Greater Than of an image's alpha: Alpha Clip)
    "ADD": lambda a, b: a + b, "SUBTRACT": lambda a, b: a - b, "MULTIPLY": lambda a, b: a * b,
    "DIVIDE": lambda a, b: a / b if b != 0.0 else 0.0, "MINIMUM": min, "MAXIMUM": max,
    "GREATER_THAN": lambda a, b: float(a > b), "LESS_THAN": lambda a, b: float(a < b),
}


BLACK = np.zeros(3)


def shade(node) -> Shade:
    """What a shader node gives (Principled, Diffuse, Emission, Background, Transparent, Mix and
    Add Shader of them)."""
    kind = node.type
    if kind == "BSDF_PRINCIPLED":
        base, (alpha, alpha_map) = color_value(_input(node, "Base Color")), _principled_alpha(node)
        emission = _emission(node, "Emission Color", "Emission Strength")
        normal, normal_unread = _normal(node)
        bsdf, linked = read_bsdf(node, source_socket, alpha_map)
        if alpha_map is not None and (bsdf.maps is None or not bsdf.maps.reads("Alpha")):
            raise Unsupported(source_socket(alpha_map)[0], "feeds Alpha (a constant, an Image Texture's Alpha, a "
                                                           "Math of them, or the Principled inputs' image is read)")
        unread = principled_unread(node) + linked + normal_unread
        if alpha.source is not None or alpha.clip is not None:
            return Shade(base, alpha, emission, unread, normal, bsdf)  # straight
        a = min(max(alpha.factor, 0.0), 1.0)
        return Shade(Color(base.factor * a, base.source), Alpha(a), emission * a, unread, normal, bsdf)
    if kind == "BSDF_DIFFUSE":
        normal, unread = _normal(node)
        return Shade(color_value(_input(node, "Color")), Alpha(1.0), BLACK, unread, normal=normal)
    if kind in {"EMISSION", "BACKGROUND"}:
        return Shade(None, Alpha(1.0), _emission(node, "Color", "Strength"))
    if kind == "BSDF_TRANSPARENT":
        return Shade(None, Alpha(0.0), BLACK)
    if kind == "MIX_SHADER":
        factor = min(max(constant_value(_input(node, "Fac")), 0.0), 1.0)
        first, second = (_linked_shade(s) for s in node.inputs[1:3])
        return _combine(node, first, second, 1.0 - factor, factor)
    if kind == "ADD_SHADER":
        first, second = (_linked_shade(s) for s in node.inputs[0:2])
        return _combine(node, first, second, 1.0, 1.0)
    raise Unsupported(node)


def _principled_alpha(node) -> tuple:
    """(its Alpha, the Alpha socket when what feeds it is read with the Principled inputs' image or attribute
    instead: scene/principled_maps.py; then alpha is 1 here and the map's in the shader)."""
    socket = _input(node, "Alpha")
    try:
        return alpha_value(socket), None
    except Unsupported:
        return Alpha(1.0), socket


def _normal(node) -> tuple:
    """(its Normal input as a SurfaceNormal or None, what of it is not read): a Normal input this reader
    does not know leaves the mesh's normals and is named, the rest of the material is drawn."""
    try:
        return surface_normal(node), ()
    except Unsupported as unsupported:
        return None, (f"its 'Normal' input ({unsupported}) is not read: the mesh's normals are drawn",)


# Principled inputs whose effect is not drawn (metallic, specular and roughness are: scene/principled.py;
# transmission sees the World alone: warned where drawn), named when above 0 or linked: (input, what it does).
PRINCIPLED_LAYERS = (("Coat Weight", "coat"), ("Sheen Weight", "sheen"),
                     ("Subsurface Weight", "subsurface scattering"), ("Anisotropic", "anisotropy"))
GLASS_SEES_WORLD = ("its Principled transmission ('Transmission Weight' {}) shows the World through it, not "
                    "the objects behind (no refraction of the scene: as EEVEE draws it, Cycles refracts them)")


def principled_unread(node) -> tuple:
    """What of a Principled BSDF our surfaces do not draw, in words: its coat, sheen, subsurface and
    anisotropy when above 0 (or linked); a linked Coat Normal (its Normal is read: _normal); its
    transmission's view of the objects behind (the World alone is seen through it)."""
    out = []
    for name, what in PRINCIPLED_LAYERS:
        socket = node.inputs.get(name)
        if socket is not None and (socket.is_linked or float(socket.default_value) > 0.0):
            shown = "linked" if socket.is_linked else f"{float(socket.default_value):g}"
            out.append(f"its Principled {what} ('{name}' {shown}) is not drawn")
    transmission = node.inputs.get("Transmission Weight")
    if transmission is not None and (transmission.is_linked or float(transmission.default_value) > 0.0):
        out.append(GLASS_SEES_WORLD.format("linked" if transmission.is_linked else f"{float(transmission.default_value):g}"))
    socket = node.inputs.get("Coat Normal")
    if socket is not None and socket.is_linked:
        found = source_socket(socket) if not socket.links[0].is_muted else None
        if found is not None:
            out.append(f"its 'Coat Normal' input (node '{found[0].name}') is not read: the mesh's normals are drawn")
    return tuple(out)


def _linked_shade(socket) -> Shade:
    found = source_socket(socket)
    return Shade(None, Alpha(0.0), BLACK) if found is None else shade(found[0])  # nothing: transparent


def _emission(node, color_name: str, strength_name: str) -> np.ndarray:
    color = color_value(_input(node, color_name))
    if color.source is not None:
        raise Unsupported(node, f"an image or attribute feeds '{color_name}' (a constant is read)")
    return color.factor * constant_value(_input(node, strength_name))


def _combine(node, first: Shade, second: Shade, w1: float, w2: float) -> Shade:
    """w1 x first + w2 x second, as Blender mixes (w1 + w2 = 1) or adds (1, 1) closures, all
    premultiplied: transparency adds by weight, so coverage is 1 - sum w (1 - a); surfaces and
    emissions add by weight (exact while at most one side has an image or attribute)."""
    if any(s.alpha.source is not None or s.alpha.clip is not None or _mapped_alpha(s) for s in (first, second)):
        raise Unsupported(node, "mixes a shader whose alpha comes from an image")
    transparency = w1 * (1.0 - first.alpha.factor) + w2 * (1.0 - second.alpha.factor)
    alpha = Alpha(min(max(1.0 - transparency, 0.0), 1.0))
    emission = w1 * first.emission + w2 * second.emission
    unread = tuple(dict.fromkeys((*(first.unread if w1 > 0.0 else ()), *(second.unread if w2 > 0.0 else ()))))
    normals = list(dict.fromkeys(s.normal for s, w in ((first, w1), (second, w2)) if s.surface is not None and w > 0.0))
    normal = next((n for n in normals if n is not None), None)
    if len(normals) > 1:
        unread += (f"node '{node.name}' mixes shaders of different Normal inputs: one normal is drawn for both",)
    surfaces = [(s, w) for s, w in ((first, w1), (second, w2)) if s.surface is not None and w > 0.0]
    sides = [(s.surface, w) for s, w in surfaces]
    bsdf, why = _mixed_bsdf(node, surfaces)
    unread += why
    if not sides:
        return Shade(None, alpha, emission, unread, normal, bsdf)
    if len(sides) == 1:
        color, weight = sides[0]
        return Shade(Color(color.factor * weight, color.source), alpha, emission, unread, normal, bsdf)
    (c1, w1), (c2, w2) = sides
    if c1.source is None and c2.source is None:
        return Shade(Color.constant(w1 * c1.factor + w2 * c2.factor), alpha, emission, unread, normal, bsdf)
    if c1.source is not None and c2.source is not None or np.any((c2 if c1.source else c1).factor):
        raise Unsupported(node, "mixes two surfaces one of which has an image or attribute")
    textured, weight = (c1, w1) if c1.source is not None else (c2, w2)  # the other is black
    return Shade(Color(textured.factor * weight, textured.source), alpha, emission, unread, normal, bsdf)


def _mapped_alpha(shaded: Shade) -> bool:
    return shaded.bsdf is not None and shaded.bsdf.maps is not None and shaded.bsdf.maps.reads("Alpha")


def _mixed_bsdf(node, surfaces) -> tuple[Bsdf | None, tuple]:
    """The specular of mixed surfaces ((Shade, weight) with a surface): one Principled's; of two
    different ones (or a Principled and a diffuse), the heavier side's, named."""
    specs = [(s.bsdf, w) for s, w in surfaces]
    if len(specs) < 2 or specs[0][0] == specs[1][0]:
        return (specs[0][0] if specs else None), ()
    chosen = max(specs, key=lambda pair: pair[1])[0]
    return chosen, (f"node '{node.name}' mixes surfaces of different specular: the "
                    f"{'diffuse' if chosen is None else 'Principled'} side's (the heavier) is drawn for both",)
