"""The boundary: every value a frame reads from Blender is checked here, once, by a rule per field.

Values set as ID properties (scripts, drivers, old files, other add-ons) skip Blender's RNA
clamping, and RNA itself lets NaN through its setters. So the snapshot reads Blender's settings,
lights, cameras, materials and world through this module only: each number is checked for
finiteness and range by the rule of its field (RULES below), and a value outside its rule is
clamped, replaced by the property's default, skips its light, or (cameras) raises a UserError.
Each replacement is recorded once per frame as an issue naming the owner, the property and the
value; the frame stats (`warnings`, `invalid_values`) and the Last Frame panel show it. Code past
the boundary (snapshot dataclasses, effects, packing) can take every value as valid.

A field read that the table does not list is still checked, by the rule Blender declares for it
(finite, within the property's hard minimum and maximum, else its default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CLAMP = "clamp"  # a finite value outside the range: the nearest bound
DEFAULT = "default"  # the property's default (RNA's) instead
SKIP = "skip"  # the light (or object) is not drawn this frame
FAIL = "fail"  # raise UserError: the frame cannot be made (cameras)

INF = math.inf
MAX_COLOR = 1.0e4  # colour components: far over any display value, far under half-float's 65504
MAX_LIGHT_POWER = 1.0e15  # W (spot/point) or strength (sun); packing saturates light values at 1e6
MAX_DISTANCE = 1.0e9  # distances and sizes in scene units
MAX_BIAS = 1.0e3  # shadow-map texels
MIN_WAVELENGTH = 0.01  # object units: the property's minimum too (shorter waves are noise on any mesh)
MAX_WAVE = 1.0e4  # height (object units) and speed (waves per second)
MAX_SPECULAR = 1.0e4
MAX_SHUTTER = 1.0e4  # frames a shutter may stay open


@dataclass(frozen=True)
class Rule:
    """How one field is checked: a finite value in [low, high] passes (low/high None: Blender's hard
    limits of the property; a tuple: per component); out of range -> `out_of_range`; NaN or Inf ->
    `not_finite`. Enum values must be one of the items, else the default (booleans always pass)."""

    low: float | tuple | None = None
    high: float | tuple | None = None
    out_of_range: str = CLAMP
    not_finite: str = DEFAULT


def number(low=None, high=None, out_of_range=CLAMP, not_finite=DEFAULT) -> Rule:
    return Rule(low, high, out_of_range, not_finite)


ANY = Rule()  # enums, booleans, or a number within Blender's own hard limits
LIGHT_VALUE = number(0.0, MAX_COLOR, CLAMP, SKIP)

# The rule table: every field the snapshot reads, by the kind of thing it is read from.
RULES: dict[str, dict[str, Rule]] = {
    "scene": {  # Scene.shaderdemo (each effect's group: its Settings.rules, effects/<name>/settings.py)
        "ambient_color": number(0.0, MAX_COLOR),
        "saturate": ANY,
        "use_background_override": ANY,
        "background_color": number(0.0, (MAX_COLOR, MAX_COLOR, MAX_COLOR, 1.0)),
        "target_format": ANY,
    },
    "render": {  # Scene.render
        "film_transparent": ANY,
        "fps": ANY,
        "fps_base": number(1.0e-5, 1.0e6, DEFAULT),
    },
    "time": {  # Scene
        "frame_current": ANY,
        "frame_subframe": number(0.0, 1.0, DEFAULT),
    },
    "world": {
        "color": number(0.0, MAX_COLOR),
    },
    "mist": {  # World.mist_settings, for the Mist pass
        "start": number(0.0, MAX_DISTANCE),
        "depth": number(0.0, MAX_DISTANCE),
        "falloff": ANY,
    },
    "object": {  # Object.shaderdemo
        "shading_model": ANY,
    },
    "material": {
        "diffuse_color": number(0.0, (MAX_COLOR, MAX_COLOR, MAX_COLOR, 1.0)),
        "use_backface_culling": ANY,  # Settings > Backface Culling > Camera
        "use_backface_culling_shadow": ANY,  # > Shadow
        "use_transparency_overlap": ANY,  # Show Backface (Blended)
        "use_transparent_shadow": ANY,  # Transparent Shadows
    },
    "light": {  # Light datablock (Blender's own properties)
        "type": ANY,
        "color": LIGHT_VALUE,
        "energy": number(-MAX_LIGHT_POWER, MAX_LIGHT_POWER, CLAMP, SKIP),
        "use_shadow": ANY,
        "spot_size": number(None, None, CLAMP, SKIP),  # Blender's 1 .. 180 degrees
        "spot_blend": number(0.0, 1.0),
        "shadow_soft_size": number(0.0, MAX_DISTANCE),
        "use_custom_distance": ANY,
        "cutoff_distance": number(0.0, MAX_DISTANCE),
        "exposure": number(-32.0, 32.0), "angle": number(0.0, math.pi),  # Temperature: lights.py's rules
        "diffuse_factor": number(0.0, MAX_COLOR), "specular_factor": number(0.0, MAX_COLOR),
        "shape": ANY, "size": number(0.0, MAX_DISTANCE), "size_y": number(0.0, MAX_DISTANCE),  # area lights
        "spread": number(0.0, math.pi),  # an area light's (only warned about: scene/area_lights.py)
        "shadow_filter_radius": ANY,  # only warned about (lights.py: not_drawn), checked for every light
    },
    "camera": {  # a camera that breaks one of these cannot make an image: UserError
        "type": ANY,
        "lens": number(1.0, 1.0e6, FAIL, FAIL),
        "sensor_width": number(1.0, 1.0e6, FAIL, FAIL),
        "sensor_height": number(1.0, 1.0e6, FAIL, FAIL),
        "clip_start": number(1.0e-6, MAX_DISTANCE, FAIL, FAIL),
        "clip_end": number(1.0e-6, MAX_DISTANCE, FAIL, FAIL),
        "ortho_scale": number(1.0e-6, MAX_DISTANCE, FAIL, FAIL),
        "shift_x": number(-1.0e3, 1.0e3, FAIL, FAIL),
        "shift_y": number(-1.0e3, 1.0e3, FAIL, FAIL),
    },
    "camera_render": {  # Scene.render, for the projection
        "pixel_aspect_x": number(None, None, FAIL, FAIL),
        "pixel_aspect_y": number(None, None, FAIL, FAIL),
    },
    "camera_dof": {  # Camera.dof (scene/camera.py: the thin lens); a bad value: its default, with a warning
        "use_dof": ANY, "focus_distance": number(0.0, MAX_DISTANCE), "aperture_fstop": number(0.0, MAX_DISTANCE),
        "aperture_blades": ANY, "aperture_rotation": ANY, "aperture_ratio": number(0.01, 1.0e3),
    },
    "motion_blur": {  # Scene.render (scene/motion.py); the shutter in frames
        "use_motion_blur": ANY, "motion_blur_shutter": number(0.0, MAX_SHUTTER), "motion_blur_position": ANY,
    },
    "object_motion": {  # Object.cycles, Cycles' per-object motion blur (scene/motion.py)
        "use_motion_blur": ANY, "motion_steps": ANY,
    },
}
# The camera fields each projection type uses (the others are not read).
CAMERA_FIELDS = {"PERSP": ("lens", "sensor_width", "sensor_height"), "ORTHO": ("ortho_scale",),
                 "PANO": ("lens", "sensor_width", "sensor_height")}
CAMERA_COMMON = ("clip_start", "clip_end", "shift_x", "shift_y")


class UserError(ValueError):
    """A problem the user can fix (no camera, bad size, ...); shown as a message, not a traceback."""


@dataclass(frozen=True)
class _Field:
    """What Blender declares about one property (cached per struct type and name)."""

    kind: str  # FLOAT, INT, BOOLEAN, ENUM, other
    default: object
    low: float
    high: float
    items: tuple
    length: int  # 0 for a scalar


_FIELDS: dict[tuple[str, str], _Field | None] = {}


def _field(struct, name: str, identifier: str | None = None) -> _Field | None:
    key = (identifier or struct.bl_rna.identifier, name)
    if key not in _FIELDS:
        prop = struct.bl_rna.properties.get(name)
        if prop is None:
            _FIELDS[key] = None
        else:
            kind = prop.type if prop.type in {"FLOAT", "INT", "BOOLEAN", "ENUM"} else "other"
            length = getattr(prop, "array_length", 0) if kind in {"FLOAT", "INT", "BOOLEAN"} else 0
            if kind == "ENUM":
                default, low, high, items = prop.default, -INF, INF, tuple(i.identifier for i in prop.enum_items)
            elif kind in {"FLOAT", "INT"}:
                default = tuple(prop.default_array) if length else prop.default
                low, high, items = float(prop.hard_min), float(prop.hard_max), ()
            else:
                default, low, high, items = getattr(prop, "default", None), -INF, INF, ()
            _FIELDS[key] = _Field(kind, default, low, high, items, length)
    return _FIELDS[key]


def _format(value) -> str:
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_format(v) for v in value) + ")"
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


class Skip(Exception):
    """A value whose rule skips its owner (a light): the owner is not drawn this frame."""


class Report:
    """The issues found while reading one frame; `warnings` is the snapshot's list of warnings."""

    def __init__(self, warnings: list | None = None) -> None:
        self.warnings: list[str] = warnings if warnings is not None else []
        self.issues: list[dict] = []
        self._seen: set[tuple[str, str]] = set()
        self._cache: dict[tuple, object] = {}

    def add(self, owner: str, name: str, value, problem: str, outcome: str, used=None) -> None:
        if (owner, name) in self._seen:
            return
        self._seen.add((owner, name))
        self.issues.append({"owner": owner, "property": name, "value": _format(value), "problem": problem,
                            "used": None if used is None else _format(used), "outcome": outcome})
        self.warnings.append(f"{owner}: {name} = {_format(value)} {problem}: {outcome}")

    def extend(self, other: "Report") -> None:
        """Add another report's issues (a camera read before the frame's report existed)."""
        for issue in other.issues:
            if (issue["owner"], issue["property"]) not in self._seen:
                self._seen.add((issue["owner"], issue["property"]))
                self.issues.append(issue)
                self.warnings.append(f"{issue['owner']}: {issue['property']} = {issue['value']} {issue['problem']}: "
                                     f"{issue['outcome']}")

    def cached(self, key: tuple, make):
        """One check per thing per frame (instances share their original's settings)."""
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]


_BOUNDS: dict[tuple, tuple] = {}


def check_value(struct, name: str, rule: Rule | None, owner: str, report: Report | None, subject: str = "",
                identifier: str | None = None, label: str | None = None):
    """The value of `struct.name` that passes `rule` (None: Blender's own limits). Records what was
    replaced; raises Skip for a SKIP rule and UserError for a FAIL rule."""
    info = _field(struct, name, identifier)
    raw = getattr(struct, name)
    label = label or name  # the name reported: an effect's field with its group ("blur.sigma")
    if info is None or info.kind in {"BOOLEAN", "other"}:
        return tuple(raw) if info is not None and info.length else raw
    rule = rule or ANY
    if info.kind != "ENUM":  # the common case first: every component within its bounds (NaN never is)
        bounds = _BOUNDS.get((info, rule))
        if bounds is None:
            count = info.length or 1
            single = info.kind == "FLOAT"  # Blender keeps it as a float32: so are the rule's bounds
            bounds = _BOUNDS[(info, rule)] = (_per_component(rule.low, info.low, count, single),
                                               _per_component(rule.high, info.high, count, single))
        if info.length:
            raw = tuple(raw)
            if all(low <= v <= high for v, low, high in zip(raw, *bounds)):
                return raw
        elif bounds[0][0] <= raw <= bounds[1][0]:
            return raw
    if info.kind == "ENUM":
        if raw in info.items:
            return raw
        stored = struct.get(name) if hasattr(struct, "get") else None  # the ID property behind it
        shown = stored if isinstance(stored, (int, float, str)) else raw
        _replace(report, owner, label, shown, f"is not one of {', '.join(info.items)}", DEFAULT,
                 info.default, subject)
        return info.default
    values = [float(v) for v in raw] if info.length else [float(raw)]
    lows, highs = bounds
    defaults = list(info.default) if info.length else [info.default]
    result, problem, action = [], None, None
    for value, low, high, default in zip(values, lows, highs, defaults):
        if not math.isfinite(value):
            problem, action = "is not a finite number", rule.not_finite
            result.append(default)
        elif value < low or value > high:
            if problem is None:
                problem, action = f"is outside [{_format(min(lows))}, {_format(max(highs))}]", rule.out_of_range
            result.append(min(max(value, low), high) if rule.out_of_range == CLAMP else default)
        else:
            result.append(value)
    if problem is None:
        return tuple(raw) if info.length else raw
    if info.kind == "INT":
        result = [int(v) for v in result]
    used = tuple(result) if info.length else result[0]
    _replace(report, owner, label, tuple(raw) if info.length else raw, problem, action, used, subject)
    return used


def _per_component(value, fallback: float, count: int, single: bool = False) -> list[float]:
    """The bound of each component: the rule's (rounded to float32 when the property is one, so a
    property's own minimum of 0.01, stored as 0.0099999998, is within a rule of 0.01) or Blender's."""
    if value is None:
        return [fallback] * count
    values = [float(v) for v in value][:count] if isinstance(value, tuple) else [float(value)] * count
    return [float(np.float32(v)) if single and math.isfinite(v) else v for v in values]


def _replace(report, owner, name, value, problem, action, used, subject) -> None:
    if action == FAIL:
        raise UserError(f"{owner}: {name} = {_format(value)} {problem}: the camera cannot make an image")
    if action == SKIP:
        outcome = f"the {subject or 'owner'} is not used"
    elif action == DEFAULT:
        outcome = f"{_format(used)} (the default) used"
    else:
        outcome = f"{_format(used)} used"
    if report is not None:
        report.add(owner, name, value, problem, outcome, None if action == SKIP else used)
    if action == SKIP:
        raise Skip(f"{owner}: {name}")


class Checked:
    """A struct's values after the boundary: the table's fields checked eagerly, any other field
    checked on first read by Blender's own limits. Attribute names are the struct's."""

    def __init__(self, struct, kind: str | dict, owner: str, report: Report | None, subject: str = "",
                 fields=None, prefix: str = "") -> None:
        self._struct, self._owner, self._report, self._subject = struct, owner, report, subject
        rules = RULES[kind] if isinstance(kind, str) else kind
        identifier = struct.bl_rna.identifier
        for name in (fields if fields is not None else rules):
            if _field(struct, name, identifier) is not None:
                setattr(self, name, check_value(struct, name, rules.get(name), owner, report, subject, identifier,
                                                prefix + name))

    def __getattr__(self, name: str):  # a field outside the table: Blender's own limits
        if name.startswith("_"):
            raise AttributeError(name)
        value = check_value(self._struct, name, None, self._owner, self._report, self._subject)
        setattr(self, name, value)
        return value


# One function per kind of thing read -------------------------------------------------------------

def scene_settings(scene, report: Report) -> Checked:
    return report.cached(("scene", scene.as_pointer()),
                         lambda: Checked(scene.shaderdemo, "scene", f"scene '{scene.name}'", report))


def render_settings(scene, report: Report) -> Checked:
    return report.cached(("render", scene.as_pointer()),
                         lambda: Checked(scene.render, "render", f"scene '{scene.name}' render", report))


def mist_settings(world, report: Report) -> Checked:
    return report.cached(("mist", world.as_pointer()),
                         lambda: Checked(world.mist_settings, "mist", f"world '{world.name}' mist", report))


def world_color(world, report: Report) -> tuple:
    return check_value(world, "color", RULES["world"]["color"], f"world '{world.name}'", report)


def computed_color(rgb, owner: str, name: str, report: Report) -> np.ndarray:
    """A colour made from Blender's values rather than read as one (a World's Background colour x
    strength): each component finite and within [0, MAX_COLOR], else clamped (NaN: 0), reported."""
    rgb = np.asarray(rgb, dtype=np.float64)
    if np.all((rgb >= 0.0) & (rgb <= MAX_COLOR)):
        return rgb
    fixed = np.clip(np.nan_to_num(rgb, nan=0.0, posinf=MAX_COLOR, neginf=0.0), 0.0, MAX_COLOR)
    report.add(owner, name, tuple(rgb.tolist()), f"is not a colour within [0, {MAX_COLOR:g}]", "clamped",
               used=tuple(fixed.tolist()))
    return fixed


def scene_seconds(scene, report: Report) -> float:
    """Seconds at the scene's current frame, subframe included, (frame + subframe) / fps: what drives the
    waves, so a render of frame N repeats exactly."""
    render = render_settings(scene, report)
    time = Checked(scene, "time", f"scene '{scene.name}'", report)
    return (time.frame_current + time.frame_subframe) / (render.fps / render.fps_base)


class OwnerValues:
    """An owner's settings after the boundary, frozen: its own fields and each effect's record
    (`values.shading_model`, `values.outline.width`); plain Python, no bpy."""

    __slots__ = ("_values",)

    def __init__(self, values: dict) -> None:
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, name: str):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value) -> None:
        raise AttributeError(f"frame values are frozen: {name}")

    def replaced(self, **changes) -> "OwnerValues":
        """A copy with some records replaced (a hook's own rule changed a value)."""
        return OwnerValues({**self._values, **changes})

    def __repr__(self) -> str:  # its values: equal settings give equal text (the viewport's sample key)
        return f"OwnerValues({self._values!r})"


def settings_values(group, kind: str | None, owner: str, report: Report, effect_settings, subject: str = "") -> OwnerValues:
    """`group` (Scene/Object/Light.shaderdemo) checked field by field: its own fields by RULES[kind],
    each effect's group (effect_settings: (effect, Settings) pairs) by the effect's rules, frozen."""
    values = {}
    if kind is not None:
        own = Checked(group, kind, owner, report, subject)
        values.update((name, getattr(own, name)) for name in RULES[kind] if hasattr(own, name))
    for effect, settings in effect_settings:
        checked = Checked(getattr(group, effect.name), settings.rules, owner, report, subject,
                          fields=tuple(settings.group.__annotations__), prefix=f"{effect.name}.")
        values[effect.name] = settings.freeze(checked)
    return OwnerValues(values)


def object_settings(settings, owner_name: str, report: Report, effect_settings) -> OwnerValues:
    """An object's Object.shaderdemo, checked once per frame (its instances share it)."""
    return report.cached(("object", settings.as_pointer()), lambda: settings_values(
        settings, "object", f"object '{owner_name}'", report, effect_settings))


def light_values(ob, report: Report, effect_settings) -> Checked | None:
    """The light datablock of light object `ob` with its .shaderdemo, checked; None when a value
    whose rule is SKIP is bad (the light is not used this frame, with a warning)."""
    light = ob.data
    owner = f"light '{ob.name}'"

    def make():
        try:
            values = Checked(light, "light", owner, report, "light")
            values.shaderdemo = settings_values(light.shaderdemo, None, owner, report, effect_settings, "light")
        except Skip:
            return None
        return values

    return report.cached(("light", ob.as_pointer(), light.as_pointer()), make)


def material_color(material, report: Report) -> tuple:
    return report.cached(("material", material.as_pointer()), lambda: check_value(
        material, "diffuse_color", RULES["material"]["diffuse_color"], f"material '{material.name}'", report))


MATERIAL_FLAGS = ("use_backface_culling", "use_backface_culling_shadow", "use_transparency_overlap",
                  "use_transparent_shadow")


def material_flags(material, report: Report) -> Checked:
    """A material's Backface Culling (camera, shadow), Show Backface and Transparent Shadows, checked once
    per frame."""
    return report.cached(("material flags", material.as_pointer()), lambda: Checked(
        material, "material", f"material '{material.name}'", report, fields=MATERIAL_FLAGS))
