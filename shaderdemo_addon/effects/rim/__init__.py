"""Rim light: a Fresnel-like band of colour along the silhouette of Lit, Unlit and Cel surfaces,
brightest where the surface turns away from the viewer (toon shading's most used term after the
outline).

No pass of its own: it fills the surface families' lit-terms slot (draw/composition.py) with
rim_lib.glsl's rim_lit_term, which adds colour x strength x t^power, t in [0, 1] how far the point is
into the outer `width` of 1 - N.V (1 at the silhouette). Its values are the object's ObjectData members
rim_color and rim_shape; only the variants drawing an object with a rim compile it.
"""

from __future__ import annotations

import numpy as np

from ...draw.composition import SlotFiller

OBJECT_DATA = (("VEC4", "rim_color"), ("VEC4", "rim_shape"))  # rgb colour, w strength; x width, y power


def has_rim(ob) -> bool:
    rim = ob.values.rim
    return rim.enabled and rim.strength > 0.0 and rim.width > 0.0


def object_data(ob) -> np.ndarray:
    """rim_color (colour, strength) and rim_shape (width, power); zeros for an object without a rim."""
    if not has_rim(ob):
        return np.zeros(8)
    rim = ob.values.rim
    return np.array([*rim.color[:3], rim.strength, rim.width, rim.power, 0.0, 0.0])


SLOT_FILLERS = (SlotFiller("lit_terms", "rim_lit_term", "rim_lib.glsl", has_rim),)


def rim_reference(normals, view_dirs, color, strength: float, width: float, power: float) -> np.ndarray:
    """float64 mirror of rim_lit_term(): (..., 3) added to the lit colour for unit normals (on the viewer's
    side) and unit directions towards the viewer."""
    normals = np.asarray(normals, dtype=np.float64)
    if width <= 0.0 or strength <= 0.0:
        return np.zeros(normals.shape)
    facing = 1.0 - np.clip(np.sum(normals * np.asarray(view_dirs, dtype=np.float64), axis=-1), 0.0, 1.0)
    t = np.clip((facing - (1.0 - width)) / width, 0.0, 1.0)
    return (t ** power)[..., None] * (np.asarray(color, dtype=np.float64)[:3] * strength)
