"""What effects add to the shaders of every drawn object, from the registry: their fields in the
object uniform block (ObjectData, glsl/lib/frame_data.glsl) and their slot fillers (the surface
families' named slots, glsl/lib/surface_slots.glsl and vertex_slot.glsl).

An effect declares `OBJECT_DATA` (its fields) with `object_data(ob)` (their values for one drawn
object), and `SLOT_FILLERS` (a SlotFiller per slot it fills: a GLSL function in a file of its own);
the registry (effects/__init__.py) composes them once, in registry order (`use`). The families (lit,
cel) call the slots and know no filler; a shader variant includes the fillers its objects use
(`fillers_of`) and defines each slot's calls (`slot_defines`), made from the typed list, never
parsed back out of defines.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

# slot -> the call made for each filler's function `{}` (its arguments are the slot function's:
# surface_slots.glsl, vertex_slot.glsl), in registry order
SLOT_CALLS = {
    "vertex": "{}(position, normal);",  # void f(inout vec3 position, inout vec3 normal): object space
    "vertex_outputs": "{}();",  # void f(): a surface's vertex stage writes the filler's own varyings
    "normal": "{}(s);",  # void f(inout SurfacePoint s): the shading normal
    # bool f(SurfacePoint s, vec3 terms, out vec3 light, out vec3 color): a model in place of the family's
    "shading": "if ({}(s, terms, light, color)) {{ return true; }}",
    # void f(SurfacePoint s, inout vec4 params, inout vec4 tint): a Principled's inputs at the point (its maps)
    "principled_inputs": "{}(s, params, tint);",
    "lit_terms": "terms += {}(s);",  # vec3 f(SurfacePoint s): added to the lit colour, as the specular is
    "after_lighting": "{}(s, color);",  # void f(SurfacePoint s, inout vec3 color): before the emission
}
VERTEX_SLOTS = ("vertex",)  # what every object stage calls (surface, hull, edges, shadow casters)
SURFACE_VERTEX_SLOTS = ("vertex", "vertex_outputs")  # what a surface variant's vertex stage calls
FLOATS = {"VEC4": 4, "MAT4": 16}  # ObjectData members are vec4 or mat4 (or arrays of them): std140 needs no padding
OBJECT_HEADER_FLOATS = 16 + 16 + 16 + 4  # model, normal_matrix, model_view_projection, pass_data


@dataclass(frozen=True)
class FillerInputs:
    """What a surface variant declares for a filler beyond the object block: per-material push constants
    ((type, name)) and samplers (names), vertex attributes ((type, name): a second vertex buffer of the
    batches that carry them, draw/mesh_buffers.py), varyings ((type, name), smooth) and lookup tables."""

    push_constants: tuple = ()
    samplers: tuple = ()
    vertex_inputs: tuple = ()
    varyings: tuple = ()
    # (name, make) per FLOAT_2D lookup table it reads, the same for every material: make() -> (h, w, 4)
    # float32, uploaded once by the renderer and bound with the shader (a Principled's split-sum table)
    tables: tuple = ()


@dataclass(frozen=True)
class SlotFiller:
    """One effect's part of a slot: `function` (defined in the GLSL file `glsl`) called there for
    objects `used_by(ob)` says need it (a DrawObject: its settings, its prepared state). A filler of a
    material's inputs also declares `inputs` and sets them per material: `set_material(shader, look,
    resources)` before each of the object's material draws."""

    slot: str
    function: str
    glsl: str
    used_by: Callable[[object], bool]
    effect: str = ""  # the effect's name, set by the registry
    inputs: FillerInputs = FillerInputs()
    set_material: Callable | None = None

    def __post_init__(self) -> None:
        if self.slot not in SLOT_CALLS:
            raise ValueError(f"no surface slot {self.slot!r}: one of {', '.join(SLOT_CALLS)}")


@dataclass(frozen=True)
class ObjectField:
    """A member an effect adds to ObjectData: GLSL type (VEC4 or MAT4), name, array length (1: none)."""

    effect: str
    type: str
    name: str
    count: int = 1

    @property
    def floats(self) -> int:
        return FLOATS[self.type] * self.count

    @property
    def declaration(self) -> str:
        return f"{self.type.lower()} {self.name}{f'[{self.count}]' if self.count > 1 else ''};"


@dataclass(frozen=True)
class Composition:
    """The registry's object fields (with each effect's `object_data` packer) and slot fillers."""

    fields: tuple[ObjectField, ...] = ()
    packers: tuple[tuple[str, Callable, int], ...] = ()  # (effect, object_data(ob), floats)
    fillers: tuple[SlotFiller, ...] = ()

    @property
    def effect_floats(self) -> int:
        return sum(floats for _, _, floats in self.packers)

    @property
    def object_data_define(self) -> tuple[str, str]:
        """The define frame_data.glsl's ObjectData ends with: the effects' members, in order."""
        return ("OBJECT_EFFECT_DATA", " ".join(f.declaration for f in self.fields))

    def object_floats(self, ob) -> np.ndarray:
        """The effects' part of an object's ObjectData, in member order."""
        return self.block({effect: pack(ob) for effect, pack, _ in self.packers})

    def block(self, values: dict) -> np.ndarray:
        """The effects' part of an ObjectData from effect name -> its floats (zeros for the rest)."""
        parts = [np.zeros(floats) if effect not in values else np.asarray(values[effect], np.float64).ravel()
                 for effect, _, floats in self.packers]
        for (effect, _, floats), part in zip(self.packers, parts):
            if part.size != floats:
                raise ValueError(f"effect '{effect}': object_data gave {part.size} floats, its OBJECT_DATA has {floats}")
        return np.concatenate(parts) if parts else np.zeros(0)

    def vertex_state(self, ob) -> bytes:
        """What of an object's block moves its vertices (the vertex slot's effects'): a shadow map's key."""
        moving = {f.effect for f in self.fillers if f.slot in VERTEX_SLOTS}
        return b"".join(np.asarray(pack(ob), np.float32).tobytes() for effect, pack, _ in self.packers
                        if effect in moving)

    def fillers_of(self, ob, slots=tuple(SLOT_CALLS)) -> tuple[SlotFiller, ...]:
        return tuple(f for f in self.fillers if f.slot in slots and f.used_by(ob))

    def slot_fillers(self, slots) -> tuple[SlotFiller, ...]:
        return tuple(f for f in self.fillers if f.slot in slots)


_composition = Composition()


def compose(effects) -> Composition:
    """The registry's composition: each effect's OBJECT_DATA and SLOT_FILLERS, in registry order."""
    fields, packers, fillers = [], [], []
    for effect in effects:
        members = [ObjectField(effect.name, *member) for member in effect.hook("OBJECT_DATA") or ()]
        for member in members:
            if member.type not in FLOATS:
                raise ValueError(f"effect '{effect.name}': ObjectData member {member.name} is {member.type}, "
                                 "not VEC4 or MAT4")
        fields += members
        if members:
            packers.append((effect.name, effect.hook("object_data"), sum(m.floats for m in members)))
        fillers.extend(replace(f, effect=effect.name) for f in effect.hook("SLOT_FILLERS") or ())
    return Composition(tuple(fields), tuple(packers), tuple(fillers))


def use(composition: Composition) -> None:
    """Set the composition every object shader and object block is made with (the registry's)."""
    global _composition
    _composition = composition


def composition() -> Composition:
    return _composition


def slot_defines(fillers) -> list[tuple[str, str]]:
    """SLOT_<NAME> -> the calls of its fillers, for each slot that `fillers` fill."""
    calls: dict[str, list[str]] = {}
    for filler in fillers:
        calls.setdefault(filler.slot, []).append(SLOT_CALLS[filler.slot].format(filler.function))
    return [(f"SLOT_{slot.upper()}", " ".join(lines)) for slot, lines in calls.items()]


def slot_files(fillers, slots) -> tuple[str, ...]:
    """The GLSL files of the fillers of `slots`, once each, in order: a stage's prelude."""
    return tuple(dict.fromkeys(f.glsl for f in fillers if f.slot in slots))
