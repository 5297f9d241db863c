"""A Principled BSDF's Metallic, Roughness, Specular IOR Level and Alpha read from an Image Texture (or a
colour attribute) through the chains users (and the glTF importer) build: a channel of the image (Separate
Color / Separate XYZ, the colour's luminance, its alpha), then Invert, Math, Map Range, Clamp, ColorRamp
and a float Mix with constants. The chain is a tuple of ops, evaluated here in float64 (the reference) and tabulated once per
material over the channel's [0, 1] (TABLE_SIZE samples), which effects/principled_maps reads on the GPU
after one lookup of the image: any chain costs one table fetch pair a pixel, and NaN-making math never
reaches a shader (it is replaced here, as the socket's value is clamped, before the table is uploaded).

A chain of constants alone (a Math of a Value) is read as the constant it makes."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .node_links import Unsupported, constant_value, source_socket

TABLE_SIZE = 256  # samples of a chain over [0, 1]: an 8-bit image's texel values fall on them exactly
LUMINANCE = (0.2126, 0.7152, 0.0722, 0.0)  # Blender's colour-to-float (Rec.709 luminance)
ALPHA = (0.0, 0.0, 0.0, 1.0)
AVERAGE = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0)  # an Attribute's Factor, and a vector into a float
CHANNELS = tuple(tuple(1.0 if i == c else 0.0 for i in range(4)) for c in range(3))
MAPPED = ("Metallic", "Roughness", "Specular IOR Level", "Alpha")  # the table's rows, in GLSL order
MAX_STOPS = 64
MISSING_TEXEL = (1.0, 0.0, 1.0, 1.0)  # EEVEE's colour of an Image Texture without an image


@dataclass(frozen=True)
class Chain:
    """A float: `constant` (no source), or the image node's texel (or the colour attribute's value) dotted
    with `weights`, then `ops` in order."""

    image_node: object = None
    weights: tuple = LUMINANCE
    constant: float = 0.0
    ops: tuple = ()
    missing: str = ""  # the Image Texture without an image whose magenta the constant is (named)
    attribute: str | None = None  # the colour attribute read ('' the mesh's default) instead of an image
    attribute_node: object = None  # the node reading it (named in warnings)

    def then(self, op: tuple) -> "Chain":
        return replace(self, ops=(*self.ops, op))

    @property
    def source(self) -> tuple | None:
        """('IMAGE', node), ('ATTRIBUTE', name) or None (a constant)."""
        if self.image_node is not None:
            return "IMAGE", self.image_node
        return None if self.attribute is None else ("ATTRIBUTE", self.attribute)

    def evaluate(self, x) -> np.ndarray:
        """float64 value of the chain for channel values x (ignored for a constant chain)."""
        value = np.asarray(x if self.source is not None else self.constant, np.float64)
        with np.errstate(all="ignore"):
            for op in self.ops:
                value = OPS[op[0]](value, *op[1:])
        return value


@dataclass(frozen=True)
class PrincipledMaps:
    """The Principled inputs read from one image (or one colour attribute: `attribute`, image_node None):
    (input name, Chain) each, in MAPPED order."""

    image_node: object
    inputs: tuple
    attribute: str | None = None

    @property
    def image(self):
        return None if self.image_node is None else self.image_node.image

    def table(self, ior: float) -> np.ndarray:
        """(len(MAPPED), 1 + TABLE_SIZE, 4) float32: per row the channel weights, then the input's value
        at each of TABLE_SIZE channel values in [0, 1] (Specular IOR Level as the dielectric F0 it makes
        at this IOR); rows of inputs not mapped are zeros."""
        out = np.zeros((len(MAPPED), 1 + TABLE_SIZE, 4), np.float32)
        x = np.linspace(0.0, 1.0, TABLE_SIZE)
        for name, chain in self.inputs:
            row = MAPPED.index(name)
            out[row, 0] = chain.weights
            out[row, 1:, 0] = socket_value(name, chain.evaluate(x), ior)
        return out

    def value_range(self, name: str, ior: float) -> tuple[float, float] | None:
        """(lowest, highest) of input `name`'s table row (Specular IOR Level's as the dielectric F0 it makes),
        None when it is not mapped."""
        if not self.reads(name):
            return None
        row = self.table(ior)[MAPPED.index(name), 1:, 0]
        return float(row.min()), float(row.max())

    def reads(self, name: str) -> bool:
        return any(n == name for n, _ in self.inputs)

    def mask(self) -> int:
        return sum(1 << MAPPED.index(name) for name, _ in self.inputs)


def socket_value(name: str, value, ior: float) -> np.ndarray:
    """A chain's values as the Principled takes them: metallic, roughness and alpha clamped to [0, 1] (as
    EEVEE), Specular IOR Level to [0, 1e6] then made the dielectric F0 at `ior`; NaN the socket's default."""
    value = np.asarray(value, np.float64)
    if name == "Specular IOR Level":
        level = np.clip(np.nan_to_num(value, nan=0.5, posinf=1e6, neginf=0.0), 0.0, 1e6)
        ratio = (ior - 1.0) / (ior + 1.0)
        return np.minimum(ratio * ratio * 2.0 * level, 1.0)
    fallback = {"Roughness": 0.5, "Alpha": 1.0}.get(name, 0.0)
    return np.clip(np.nan_to_num(value, nan=fallback, posinf=1.0, neginf=0.0), 0.0, 1.0)


# --- Blender's node math (its GLSL: safe division, power, logarithm, square root), float64 ---------------

def _safe_divide(a, b):
    return np.where(b != 0.0, a / np.where(b != 0.0, b, 1.0), 0.0)


def _compatible_pow(x, y):
    x, y = np.broadcast_arrays(np.asarray(x, np.float64), np.asarray(y, np.float64))
    odd = np.fmod(-y, 2.0) != 0.0
    with np.errstate(all="ignore"):  # 0 to a negative power: inf, replaced by 0 below (as Blender's GLSL)
        magnitude = np.abs(x) ** y
    negative = np.where(odd, -1.0, 1.0) * magnitude
    return np.where(y == 0.0, 1.0, np.where(x < 0.0, negative, np.where(x == 0.0, 0.0, magnitude)))


def _power(a, b):
    fraction = np.fmod(np.abs(b), 1.0)
    whole = (fraction > 0.999) | (fraction < 0.001)
    negative = np.where(whole, _compatible_pow(a, np.floor(b + 0.5)), 0.0)
    return np.where(a >= 0.0, _compatible_pow(a, b), negative)


def _positive(a):
    return np.where(a > 0.0, a, 1.0)


MATH = {
    "ADD": lambda a, b, c: a + b, "SUBTRACT": lambda a, b, c: a - b, "MULTIPLY": lambda a, b, c: a * b,
    "DIVIDE": lambda a, b, c: _safe_divide(a, b), "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "POWER": lambda a, b, c: _power(a, b),
    "LOGARITHM": lambda a, b, c: np.where((a > 0.0) & (b > 0.0), np.log2(_positive(a)) / np.log2(_positive(b)), 0.0),
    "SQRT": lambda a, b, c: np.where(a > 0.0, np.sqrt(_positive(a)), 0.0),
    "INVERSE_SQRT": lambda a, b, c: np.where(a > 0.0, 1.0 / np.sqrt(_positive(a)), 0.0),
    "ABSOLUTE": lambda a, b, c: np.abs(a), "EXPONENT": lambda a, b, c: np.exp(a),
    "MINIMUM": lambda a, b, c: np.minimum(a, b), "MAXIMUM": lambda a, b, c: np.maximum(a, b),
    "LESS_THAN": lambda a, b, c: (a < b).astype(np.float64), "GREATER_THAN": lambda a, b, c: (a > b).astype(np.float64),
    "SIGN": lambda a, b, c: np.sign(a), "ROUND": lambda a, b, c: np.floor(a + 0.5), "FLOOR": lambda a, b, c: np.floor(a),
    "CEIL": lambda a, b, c: np.ceil(a), "FRACT": lambda a, b, c: a - np.floor(a),
    "MODULO": lambda a, b, c: np.where(b != 0.0, np.fmod(a, np.where(b != 0.0, b, 1.0)), 0.0),
}


def _math(x, operation, position, constants, clamp):
    args = list(constants)
    args[position] = x
    value = MATH[operation](*(np.asarray(a, np.float64) for a in args))
    return np.clip(value, 0.0, 1.0) if clamp else value


def _map_range(x, kind, from_min, from_max, to_min, to_max, steps, clamp):
    span = from_max - from_min
    factor = (x - from_min) / span if span != 0.0 else np.zeros_like(x)
    if kind == "STEPPED":
        factor = np.floor(factor * (steps + 1.0)) / steps if steps > 0.0 else np.zeros_like(x)
    value = to_min + factor * (to_max - to_min) if span != 0.0 else np.zeros_like(x)
    return np.clip(value, min(to_min, to_max), max(to_min, to_max)) if clamp else value


def _ramp(x, interpolation, stops, channel):
    """A ColorRamp (RGB, Constant or Linear) at x: `channel` 'ALPHA' or the colour's luminance."""
    positions = np.array([s[0] for s in stops])
    values = np.array([s[4] if channel == "ALPHA" else float(np.dot(s[1:4], LUMINANCE[:3])) for s in stops])
    x = np.nan_to_num(np.asarray(x, np.float64), nan=0.0)
    if interpolation == "CONSTANT":
        index = np.clip(np.searchsorted(positions, x, side="right") - 1, 0, len(stops) - 1)
        return values[index]
    return np.interp(x, positions, values)


def _clamp(x, low, high, swap):
    if swap and low > high:
        low, high = high, low
    return np.minimum(np.maximum(x, low), high)


OPS = {
    "MATH": _math,
    "MAP_RANGE": _map_range,
    "CLAMP": _clamp,
    "MIX": lambda x, other, factor, x_is_a: (1.0 - factor) * (x if x_is_a else other) + factor * (other if x_is_a else x),
    "INVERT": lambda x, factor: (1.0 - factor) * x + factor * (1.0 - x),
    "RAMP": _ramp,
}


# --- reading the chain from the node tree -----------------------------------------------------------------

def read_chain(socket) -> Chain | None:
    """The Chain feeding a float input (None: nothing linked); Unsupported for a node or use not read."""
    found = source_socket(socket)
    if found is None:
        return None
    return _float_chain(*found)


def _float_input(socket) -> Chain:
    found = source_socket(socket)
    return Chain(constant=float(socket.default_value)) if found is None else _float_chain(*found)


def _float_chain(node, output) -> Chain:
    kind = node.type
    if kind == "VALUE":
        return Chain(constant=float(node.outputs[0].default_value))
    if kind == "TEX_IMAGE":
        return _image(node, ALPHA if output.identifier == "Alpha" else LUMINANCE)
    if kind in {"VERTEX_COLOR", "ATTRIBUTE"}:
        weights = {"Alpha": ALPHA, "Fac": AVERAGE, "Vector": AVERAGE}.get(output.identifier, LUMINANCE)
        return _attribute(node, weights)
    if kind in {"SEPARATE_COLOR", "SEPRGB", "SEPXYZ"}:
        if kind == "SEPARATE_COLOR" and node.mode != "RGB":
            raise Unsupported(node, f"separates {node.mode} (its RGB mode is read)")
        index = [o.identifier for o in node.outputs].index(output.identifier)
        return _color_channel(node.inputs[0], index)
    if kind == "MATH":
        return _math_chain(node)
    if kind == "MAP_RANGE":
        if node.data_type != "FLOAT" or node.interpolation_type not in {"LINEAR", "STEPPED"}:
            raise Unsupported(node, f"maps a {node.data_type.lower()} by {node.interpolation_type.lower()} "
                                    "(a float's linear or stepped range is read)")
        inputs = {s.identifier: s for s in node.inputs}
        constants = [constant_value(inputs[n]) for n in ("From Min", "From Max", "To Min", "To Max", "Steps")]
        return _float_input(inputs["Value"]).then(("MAP_RANGE", node.interpolation_type, *constants,
                                                   bool(node.clamp)))
    if kind == "CLAMP":
        low, high = constant_value(node.inputs["Min"]), constant_value(node.inputs["Max"])
        return _float_input(node.inputs["Value"]).then(("CLAMP", low, high, node.clamp_type == "RANGE"))
    if kind == "MIX" and node.data_type == "FLOAT":
        return _mix_chain(node)
    if kind == "VALTORGB":
        return _ramp_chain(node, output)
    if kind == "INVERT":
        return _color_node_channel(node, output, None)
    raise Unsupported(node, "feeds a Principled input (an Image Texture through Separate Color, Math, Map Range, "
                            "Clamp, ColorRamp, Invert or a float Mix is read)")


def _image(node, weights) -> Chain:
    if node.image is None:  # EEVEE's magenta for an Image Texture without an image
        return Chain(constant=float(np.dot(MISSING_TEXEL, weights)), missing=node.name)
    return Chain(node, tuple(float(w) for w in weights))


def _attribute(node, weights) -> Chain:
    """A Color Attribute node's, or a geometry Attribute node's, colour attribute (Blender: Fac the average)."""
    if node.type == "ATTRIBUTE" and node.attribute_type != "GEOMETRY":
        raise Unsupported(node, f"an {node.attribute_type.lower()} attribute (a geometry one is read)")
    name = node.layer_name if node.type == "VERTEX_COLOR" else node.attribute_name
    return Chain(weights=tuple(float(w) for w in weights), attribute=name, attribute_node=node)


def _color_channel(socket, channel: int | None) -> Chain:
    """Channel `channel` (None: the luminance) of the colour feeding `socket`."""
    found = source_socket(socket)
    weights = LUMINANCE if channel is None else CHANNELS[channel]
    if found is None:
        return Chain(constant=float(np.dot(tuple(socket.default_value)[:3] + (0.0,), weights)))
    return _color_node_channel(*found, channel)


def _color_node_channel(node, output, channel: int | None) -> Chain:
    weights = LUMINANCE if channel is None else CHANNELS[channel]
    if node.type == "TEX_IMAGE" and output.identifier == "Color":
        return _image(node, weights)
    if node.type in {"VERTEX_COLOR", "ATTRIBUTE"} and output.identifier in {"Color", "Vector"}:
        return _attribute(node, weights)
    if node.type == "RGB":
        return Chain(constant=float(np.dot(tuple(node.outputs[0].default_value)[:3] + (0.0,), weights)))
    if node.type == "INVERT":
        return _color_channel(node.inputs["Color"], channel).then(("INVERT", _unit(constant_value(node.inputs["Fac"]))))
    if channel is None:
        return _float_chain(node, output)  # a float into a colour socket: (x, x, x), whose luminance is x
    raise Unsupported(node, "feeds a Separate Color (an Image Texture's colour, or an Invert of it, is read)")


def _unit(value: float) -> float:
    return min(max(float(value), 0.0), 1.0)


def _math_chain(node) -> Chain:
    used = 1 if node.operation in UNARY else 3 if node.operation == "MULTIPLY_ADD" else 2
    if node.operation not in MATH:
        raise Unsupported(node, f"its operation {node.operation}")
    chains = [_float_input(s) for s in list(node.inputs)[:used]]
    linked = [i for i, c in enumerate(chains) if c.source is not None]
    if len(linked) > 1:
        raise Unsupported(node, "combines two image values (one image value and constants are read)")
    position = linked[0] if linked else 0
    constants = [float(c.evaluate(0.0)) if i != position else 0.0 for i, c in enumerate(chains)]
    constants += [0.0] * (3 - len(constants))
    return chains[position].then(("MATH", node.operation, position, tuple(constants), bool(node.use_clamp)))


UNARY = {"SQRT", "INVERSE_SQRT", "ABSOLUTE", "EXPONENT", "SIGN", "ROUND", "FLOOR", "CEIL", "FRACT"}


def _mix_chain(node) -> Chain:
    inputs = {s.identifier: s for s in node.inputs}
    factor = constant_value(inputs["Factor_Float"])
    factor = _unit(factor) if node.clamp_factor else float(factor)
    a, b = _float_input(inputs["A_Float"]), _float_input(inputs["B_Float"])
    if a.source is not None and b.source is not None:
        raise Unsupported(node, "mixes two image values (one image value and a constant are read)")
    x, other, x_is_a = (b, a, False) if b.source is not None else (a, b, True)
    return x.then(("MIX", float(other.evaluate(0.0)), factor, x_is_a))


def _ramp_chain(node, output) -> Chain:
    ramp = node.color_ramp
    if ramp.color_mode != "RGB" or ramp.interpolation not in {"CONSTANT", "LINEAR"}:
        raise Unsupported(node, f"its {ramp.color_mode} {ramp.interpolation.lower()} ramp (RGB Constant or "
                                "Linear is read)")
    stops = tuple((float(e.position), *(float(c) for c in e.color)) for e in ramp.elements)[:MAX_STOPS]
    channel = "ALPHA" if output.identifier == "Alpha" else "COLOR"
    return _float_input(node.inputs[0]).then(("RAMP", ramp.interpolation, stops, channel))


def read_maps(node, sockets: dict) -> tuple[PrincipledMaps | None, dict, dict]:
    """(the maps of a Principled node's MAPPED inputs, constants read from chains of constants by input name,
    what is not read, in words, by input name). `sockets`: input name -> its socket, for the linked inputs not Value nodes.
    Inputs of a second image or attribute are not read (one source a material: one lookup)."""
    mapped, constants, unread = [], {}, {}
    first = None
    for name, socket in sockets.items():
        try:
            chain = read_chain(socket)
            if chain is None:
                continue
            if chain.source is None:
                constants[name] = float(chain.evaluate(0.0))
                if chain.missing:
                    unread[name] = (f"its Principled '{name}' reads node '{chain.missing}', which has no image: "
                                    "EEVEE's magenta (1, 0, 1) is read")
                continue
            if name not in MAPPED:
                raise Unsupported(node, f"an image or attribute into '{name}' (Metallic, Roughness, Specular "
                                        "IOR Level and Alpha are read)")
            if first is not None and not _same_source(first.source, chain.source):
                raise Unsupported(node, f"a second image or attribute (one source is read: {_named(first.source)})")
        except Unsupported as unsupported:
            unread[name] = f"its Principled '{name}' comes from {unsupported}, which is not read: its own value is drawn"
            continue
        first = first or chain
        mapped.append((name, chain))
    mapped.sort(key=lambda pair: MAPPED.index(pair[0]))
    maps = PrincipledMaps(first.image_node, tuple(mapped), first.attribute) if mapped else None
    return maps, constants, unread


def _named(source: tuple) -> str:
    return f"node '{source[1].name}'" if source[0] == "IMAGE" else f"attribute '{source[1] or '(default)'}'"


def _same_source(a: tuple, b: tuple) -> bool:
    """Two sources one lookup serves: the same attribute, or Image Texture nodes that look the same image up
    the same way."""
    if a[0] != b[0] or a[0] == "ATTRIBUTE":
        return a == b
    a, b = a[1], b[1]
    if a == b:
        return True
    same_vector = source_socket(a.inputs["Vector"]) == source_socket(b.inputs["Vector"])
    return (a.image == b.image and a.extension == b.extension and a.interpolation == b.interpolation
            and same_vector)
