"""Light linking as Blender defines it (Object > Light Linking, on the light object): its Receivers
collection says which objects the light lights, its Blockers collection which objects cast its shadow.

Blender's rule (its depsgraph builds it; EEVEE and Cycles read it; benchmarks/eevee_light_properties.py
measured EEVEE on every case tests/effects/test_light_linking.py holds):

- each object the collection reaches has a state, INCLUDE or EXCLUDE: the state of its own entry in
  the collection, or of the first-level child collection it is reached through (everything under a child
  takes the child's state); an object reached more than once takes the last: the child collections in
  their order, then the collection's own objects;
- an included object is linked, an excluded one is not, and an object the collection does not reach
  is linked unless some object is included;
- no collection, or one that reaches no object: every object is linked.

An object is known by its original's `session_uid`: an instance by the object it instances, as Blender
does. Shader Demo applies the receivers' side in the surface shaders (each drawn object's block holds
the frame's lights that light it: `receiver_masks`, glsl/lib/lighting_lib.glsl) and the blockers' side
in the shadow depth passes (effects/shadows: a light's map is drawn from its blockers only).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

ALL = -1  # every bit set: a mask of an object no light is unlinked from


@dataclass(frozen=True)
class LinkSet:
    """What one light's receiver or blocker collection links, by original objects' session_uid."""

    collection: str
    included: frozenset
    excluded: frozenset

    def links(self, uid: int) -> bool:
        if uid in self.excluded:
            return False
        return not self.included or uid in self.included


def link_set(light_object, side: str) -> LinkSet | None:
    """The light object's 'receiver' or 'blocker' LinkSet; None when it links every object (no
    collection, or one that reaches no object)."""
    linking = getattr(light_object.original, "light_linking", None)
    collection = getattr(linking, f"{side}_collection", None) if linking is not None else None
    if collection is None:
        return None
    states = {}
    # collection_children and collection_objects run beside children and objects (their light_linking)
    for child, entry in zip(collection.children, collection.collection_children):
        state = entry.light_linking.link_state
        states.update((ob.session_uid, state) for ob in child.all_objects)
    for ob, entry in zip(collection.objects, collection.collection_objects):
        states[ob.session_uid] = entry.light_linking.link_state
    if not states:
        return None
    return LinkSet(collection.name, frozenset(uid for uid, s in states.items() if s == "INCLUDE"),
                   frozenset(uid for uid, s in states.items() if s == "EXCLUDE"))


def light_mask(uid: int, lights) -> int:
    """Bit i set where lights[i] lights the object `uid` (its receivers link it)."""
    mask = ALL
    for index, light in enumerate(lights):
        if light.receivers is not None and not light.receivers.links(uid):
            mask &= ~(1 << index)
    return mask


def receiver_masks(objects, suns, local_lights) -> list:
    """`objects` (DrawObjects) with their `light_masks`: (the suns, the spot, point and area lights, the area
    lights alone) that light each, bit i for the frame's light i of each list (area light j: bit j of the
    third); the objects themselves when no light has receivers."""
    if not any(light.receivers is not None for light in (*suns, *local_lights)):
        return objects
    areas = [light for light in local_lights if light.kind == "AREA"]
    return [replace(ob, light_masks=(light_mask(ob.uid, suns), light_mask(ob.uid, local_lights),
                                     light_mask(ob.uid, areas))) for ob in objects]
