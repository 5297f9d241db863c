"""The effect contract (docs/architecture.md, "The effect contract"): what an effect declares so
that the settings, the panels, the boundary, the snapshot, the renderer and the shader list take
it from the registry (effects/__init__.py: EFFECTS) instead of being edited for each effect.

An effect is a folder `effects/<name>/`: its module (`__init__.py`: its shaders, passes and
float64 reference), its GLSL, its `settings.py` (PropertyGroups, boundary rules, panels), and one
line in the registry.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, make_dataclass
from types import ModuleType
from typing import Callable

import bpy

def tag_owner(self, _context) -> None:
    """Custom properties do not tag the depsgraph by themselves: do it, so evaluated copies
    (what the renderer reads, animation included) and the viewport see the change.

    No setting of ours changes Blender's geometry (tessellation, hulls and waves are ours and
    keyed by their settings), so an object is tagged as a transform update. Blender still
    reports a geometry update of the object and its mesh for the RNA set itself (measured on
    5.0.1); the mesh cache settles that by fingerprint, without re-extracting (mesh_cache.py)."""
    owner = self.id_data
    if isinstance(owner, bpy.types.Object):
        owner.update_tag(refresh={"OBJECT"})
    else:
        owner.update_tag()


@dataclass(frozen=True)
class Settings:
    """An effect's settings on one kind of owner: saved with the .blend, checked at the boundary,
    copied into a frozen record for the frame, drawn in a sub-panel of their own."""

    group: type  # the PropertyGroup (registered by blender/properties.py as <owner>.shaderdemo.<name>)
    rules: dict = field(default_factory=dict)  # field -> boundary Rule; fields not listed: Blender's limits
    toggle: str | None = None  # the on/off field drawn in the panel's header
    poll: Callable | None = None  # poll(context, owner) -> bool: whether its panel shows for this owner
    draw: Callable | None = None  # draw(layout, settings, context): a panel body of its own (else draw_body's)
    record: type = None  # the frozen dataclass the snapshot carries (made from the group's fields)

    def __post_init__(self) -> None:
        names = [name for name in self.group.__annotations__]
        object.__setattr__(self, "record", make_dataclass(self.group.__name__.replace("Settings", "Values"),
                                                          names, frozen=True))

    def draw_body(self, layout, settings, context) -> None:
        """The panel's body (N-panel and Properties editor): the effect's own draw, or every field in
        the group's order, greyed out while the toggle is off (the toggle is in the header)."""
        if self.draw is not None:
            self.draw(layout, settings, context)
            return
        layout.active = self.toggle is None or getattr(settings, self.toggle)
        for name in self.group.__annotations__:
            if name != self.toggle:
                layout.prop(settings, name)

    def freeze(self, checked) -> object:
        """The frozen record of checked values (the boundary's `Checked`): plain Python, no bpy."""
        return self.record(**{f.name: getattr(checked, f.name) for f in fields(self.record)})


# The hooks an effect's module may define (every one optional; docs/architecture.md, "The effect
# contract"). The renderer and the snapshot call them in registry order; none imports the registry.
HOOKS = {
    "SHADERS": "dict: shader name -> create-info builder (compiled on first use)",
    "TARGETS": "dict: target name -> TargetSpec its passes write (declared in every frame graph)",
    "frame_values": "frame_values(record) -> what snapshot.values.<name> holds (default: the frozen record)",
    "prepare_objects": "prepare_objects(objects, frame) -> objects: change the drawn objects before the "
                       "snapshot freezes (the wave's uniforms, tessellated meshes); frame: snapshot.ObjectFrame",
    "Cache": "a class kept by the renderer across frames (begin_frame, end_frame, clear, __len__, "
             "freed_this_frame), handed to plan()",
    "plan": "plan(snapshot, plan, cache): fill the frame plan before any pass is added (the shadow maps, "
            "lit's extra outputs another effect reads: plan.surface_outputs)",
    "passes": "passes(snapshot, plan, graph) -> [RenderPass]: only what the frame needs",
    "OBJECT_DATA": "tuple of (GLSL type, name) or (type, name, array length), VEC4 or MAT4: the effect's members "
                   "of every object's uniform block (ObjectData), after the frame's own (draw/composition.py)",
    "object_data": "object_data(ob) -> the floats of its OBJECT_DATA members for one drawn object (zeros when "
                   "it does not apply), packed once a frame",
    "SLOT_FILLERS": "tuple of draw.composition.SlotFiller: GLSL functions the surface families and object "
                    "shaders call in a named slot (vertex, normal, lit_terms, after_lighting) for the objects "
                    "that use them",
    "state_at": "state_at(ob, seconds) -> dict | None: an object's `state` entries at another time of the "
                "frame's shutter (motion blur: the wave's phase at each sample's time), None when its state does "
                "not follow the clock",
    "mesh_arrays_needed": "mesh_arrays_needed(entry, values, frame_values) -> bool: whether drawing an object "
                          "(its values) this frame reads its cached mesh's per-corner CPU arrays (kept, or read "
                          "again, while one does; dropped once drawn otherwise: scene/mesh_cache.py)",
    "frame_stats": "frame_stats(snapshot, plan) -> dict: keys the effect adds to the frame's stats (the wave's "
                   "`waves`)",
    "after_frame": "after_frame(snapshot, interactive): after a frame was drawn (the wave's redraw clock)",
    "stop": "stop(): when the renderer stops (unregister)",
}


@dataclass(frozen=True)
class Effect:
    """One effect: its name (the settings' property name and the panels' ids), its label, its module
    (`module`: the HOOKS it defines; an effect drawn inside other passes, as the wave, defines no
    passes) and its settings per owner."""

    name: str
    label: str
    module: ModuleType | None = None
    settings: dict[str, Settings] = field(default_factory=dict)  # owner ("Scene", "Object", "Light") -> Settings

    def hook(self, name: str):
        """The module's hook `name` (HOOKS), None when it has none."""
        assert name in HOOKS, name
        return getattr(self.module, name, None)

    @property
    def shaders(self) -> dict:
        return self.hook("SHADERS") or {}

    @property
    def targets(self) -> dict:
        return self.hook("TARGETS") or {}

    def frame_values(self, record):
        derive = self.hook("frame_values")
        return derive(record) if derive is not None else record

    def passes(self, snapshot, plan, graph) -> list:
        passes = self.hook("passes")
        return passes(snapshot, plan, graph) if passes is not None else []
