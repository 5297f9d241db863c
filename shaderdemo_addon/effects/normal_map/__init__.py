"""Normal maps and bump: the shading normal of a material whose shader's Normal input is a Normal Map
(tangent, object or world space, from an Image Texture) or a Bump of an Image Texture's height, as
Blender's GLSL nodes give it (scene/normal_inputs.py reads the nodes).

No pass of its own: it fills the surface families' normal slot with normal_map_lib.glsl's
normal_map_normal, and the vertex-outputs slot with the world-space tangent (normal_map_vert.glsl), for
the objects with such a material only; each material's inputs are push constants (`normal_input`) and
its image a sampler, set per material draw. A tangent-space map reads the mesh's MikkTSpace tangents
(scene/tangents.py), uploaded only with the batches of the materials that use them.
"""

from __future__ import annotations

import numpy as np

from ...draw.composition import FillerInputs, SlotFiller
from ...scene.materials import EXTENSIONS
from ..lit.material_uniforms import set_if_read
from ...scene.normal_inputs import BUMP, NORMAL_SPACES

NORMAL_KINDS = {**{space: code for code, space in enumerate(NORMAL_SPACES)}, BUMP: 5}  # normal_map_lib.glsl
NO_NORMAL_INPUT = -1.0
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])  # Blender's colour-to-float (normal_map_lib.glsl)

OBJECT_DATA = (("VEC4", "normal_map_object"),)  # x: -1 for a mirrored object (the bitangent's sign), else 1


def drawn_normal(look):
    """The material's SurfaceNormal when it changes the normal (None: no Normal input, or strength 0)."""
    normal = look.normal
    return normal if normal is not None and normal.strength > 0.0 else None


def has_normal_input(ob) -> bool:
    return any(drawn_normal(look) is not None for look in ob.materials)


def object_data(ob) -> np.ndarray:
    return np.array([-1.0 if ob.mirrored else 1.0, 0.0, 0.0, 0.0])


def normal_code(normal) -> int:
    """normal_input.w: the kind, DirectX, height from alpha, the image's extension and closest bits."""
    node = normal.image_node
    kind = NORMAL_KINDS[BUMP if normal.kind == BUMP else normal.space]
    extension = EXTENSIONS.index(node.extension) if node.extension in EXTENSIONS else 0
    return (kind | int(normal.directx) << 3 | int(normal.height_from_alpha) << 4 | extension << 5
            | int(node.interpolation == "Closest") << 7)


def set_normal_input(shader, look, resources) -> None:
    """One material's normal_input and image (a white texel and NO_NORMAL_INPUT without one); nothing for
    a draw whose outputs need no normal (an Unlit surface's colour, the index passes: the compiler dropped
    them)."""
    normal = drawn_normal(look)
    texture = resources.image_textures.get(normal.image.name) if normal is not None else None
    if normal is None or texture is None:
        values, texture = (0.0, 0.0, 1.0, NO_NORMAL_INPUT), resources.white_texture
    else:
        values = (normal.strength, normal.distance, normal.filter_width, float(normal_code(normal)))
    if set_if_read(shader.uniform_float, "normal_input", values):
        shader.uniform_sampler("normal_map_texture", texture)


SLOT_FILLERS = (
    SlotFiller("vertex_outputs", "normal_map_tangent_out", "normal_map_vert.glsl", has_normal_input,
               inputs=FillerInputs(vertex_inputs=(("VEC4", "tan"),), varyings=(("VEC4", "v_tangent"),))),
    SlotFiller("normal", "normal_map_normal", "normal_map_lib.glsl", has_normal_input,
               inputs=FillerInputs(push_constants=(("VEC4", "normal_input"),), samplers=("normal_map_texture",),
                                   varyings=(("VEC4", "v_tangent"),)),
               set_material=set_normal_input),
)


def prepare_objects(objects, frame) -> list:
    """Name what a normal input cannot be drawn with: an image read through another UV map than the
    mesh's render one (ours reads that one), a tessellated mesh (its new corners have no tangents)."""
    for ob in objects:
        arrays = ob.entry.arrays
        for look in dict.fromkeys(ob.materials):
            normal = drawn_normal(look)
            if normal is None:
                continue
            named = {look.normal_uv_map, normal.uv_map if normal.needs_tangents else ""} - {"", arrays.uv_map}
            for uv in sorted(named):
                frame.warnings.append(f"object '{ob.name}': material '{look.name}' reads its normal through the UV "
                                      f"map '{uv}': the render UV map '{arrays.uv_map}' is drawn")
            if normal.needs_tangents and normal.uv_map not in arrays.corner_tangents:
                frame.warnings.append(f"object '{ob.name}': material '{look.name}': its tangent-space Normal Map is "
                                      "not drawn on the tessellated mesh (no tangents): the mesh's normals are drawn")
    return objects


def tangent_normal_reference(normals, tangents, color, strength: float = 1.0, mirrored: bool = False,
                             directx: bool = False) -> np.ndarray:
    """float64 mirror of mapped_normal() in tangent space, for front faces: unit shading normals (..., 3),
    world tangents (..., 4) (xyz, bitangent sign) and the image's colour (..., 3)."""
    n = np.asarray(normals, np.float64)
    t4 = np.asarray(tangents, np.float64)
    c = np.asarray(color, np.float64)
    v = 2.0 * c - 1.0
    if directx:
        v[..., 1] = -v[..., 1]
    b = t4[..., 3:4] * np.cross(n, t4[..., :3]) * (-1.0 if mirrored else 1.0)
    mapped = _unit(v[..., 0:1] * t4[..., :3] + v[..., 1:2] * b + v[..., 2:3] * n, n)
    return _unit(n + (mapped - n) * max(strength, 0.0), n)


def bump_normal_reference(normal, dpdx, dpdy, height, height_x, height_y, distance: float, strength: float,
                          filter_width: float) -> np.ndarray:
    """float64 mirror of bump_normal() for one front-facing pixel: its unit normal, the world position's
    screen derivatives and the height there and `filter_width` of a pixel away in x and y."""
    n = np.asarray(normal, np.float64)
    dpdx, dpdy = np.asarray(dpdx, np.float64), np.asarray(dpdy, np.float64)
    rx, ry = np.cross(dpdy, n), np.cross(n, dpdx)
    det = float(np.dot(dpdx, rx))
    slope = (np.array([height_x, height_y], np.float64) - height) / max(filter_width, 1e-3)
    gradient = slope[0] * rx + slope[1] * ry
    bumped = _unit(abs(det) * n - distance * np.sign(det) * gradient, n)
    return _unit(n + (bumped - n) * min(max(strength, 0.0), 1.0), n)


def _unit(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    ok = np.isfinite(length) & (length > 1e-30)
    return np.where(ok, v / np.where(ok, length, 1.0), fallback)
