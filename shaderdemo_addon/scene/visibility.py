"""What the camera does with each object of a view layer: draws it, holds it out, or does not see it.

- Holdout (Object > Visibility > Holdout, `Object.is_holdout`, or a collection's Holdout in this view
  layer, `LayerCollection.holdout`): drawn as a hole, alpha 0 and rgb 0 (premultiplied), hiding
  what is behind it (effects/holdout).
- Hidden from the camera (Ray Visibility > Camera off, `Object.visible_camera`; or a collection's
  Indirect Only, `LayerCollection.indirect_only`): not drawn, but still casts shadows. Indirect Only
  means "seen only through other objects' light"; for a rasteriser whose only indirect effect is
  shadow maps, that is a shadow caster the camera does not see.
- Ray Visibility > Shadow off (`Object.visible_shadow`): casts no shadow.
An instance takes the instancer's holdout and camera visibility as well as its own.
"""

from __future__ import annotations

DRAW, HOLDOUT, HIDDEN = "DRAW", "HOLDOUT", "HIDDEN"


class LayerVisibility:
    """The view layer's holdout and indirect-only collections, walked once per frame."""

    def __init__(self, view_layer) -> None:
        self.holdout: set[int] = set()
        self.indirect: set[int] = set()
        if view_layer is not None:
            self._walk(view_layer.layer_collection, False, False)

    def _walk(self, layer_collection, holdout: bool, indirect: bool) -> None:
        for child in layer_collection.children:
            if child.exclude:
                continue
            child_holdout, child_indirect = holdout or child.holdout, indirect or child.indirect_only
            if child_holdout or child_indirect:
                uids = {ob.original.session_uid for ob in child.collection.objects}
                (self.holdout if child_holdout else self.indirect).update(uids)
            self._walk(child, child_holdout, child_indirect)

    def camera(self, original, instance) -> str:
        """DRAW, HOLDOUT or HIDDEN for an object (its original) met as `instance`."""
        owners = [original]
        if instance.is_instance and instance.parent is not None:
            owners.append(instance.parent.original)
        if any(getattr(o, "is_holdout", False) or o.session_uid in self.holdout for o in owners):
            return HOLDOUT
        if any(not getattr(o, "visible_camera", True) or o.session_uid in self.indirect for o in owners):
            return HIDDEN
        return DRAW


def casts_shadow(original) -> bool:
    return bool(getattr(original, "visible_shadow", True))
