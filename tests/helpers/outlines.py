"""Meshes and measures for the outline tests and the outline study: a flat-shaded Suzanne, a
crease-rich CAD-like block (bevelled, with a pocket and a groove), a cube and a smooth sphere;
and the quality of an outline against the exact distance to the silhouette of the same render
without it (shaderdemo_addon.effects.edge_outline.silhouette_distance)."""

from __future__ import annotations

import bmesh
import numpy as np
from mathutils import Vector

from shaderdemo_addon.blender.demos import add_mesh
from shaderdemo_addon.effects.edge_outline import silhouette_distance

MAGENTA = np.array([1.0, 0.0, 1.0])
BLUE_BACKGROUND = (0.0, 0.0, 1.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)


def _cad_block(bm) -> None:
    """A 1.6 x 1.0 x 0.7 block, every edge bevelled (2 segments: many creases), a pocket sunk into
    its top and a groove along its front: concave, flat-shaded, crease-rich."""
    geom = bmesh.ops.create_cube(bm, size=1.0)
    bmesh.ops.scale(bm, vec=Vector((1.6, 1.0, 0.7)), verts=geom["verts"])
    bmesh.ops.bevel(bm, geom=list(bm.edges), offset=0.08, segments=2, affect="EDGES", profile=0.5)
    bm.faces.ensure_lookup_table()
    top = max(bm.faces, key=lambda f: (f.normal.z, f.calc_area()))
    front = max(bm.faces, key=lambda f: (-f.normal.y, f.calc_area()))
    for face, depth in ((top, 0.25), (front, 0.15)):
        inset = bmesh.ops.inset_region(bm, faces=[face], thickness=0.18, depth=0.0)
        bmesh.ops.translate(bm, vec=-face.normal * depth, verts=list(face.verts))
        del inset


def _suzanne(bm) -> None:
    bmesh.ops.create_monkey(bm)  # the mesh of bpy.ops.mesh.primitive_monkey_add


MESHES = {
    "suzanne": lambda scene: add_mesh(scene, "Suzanne", _suzanne, WHITE, smooth=False),
    "cad_block": lambda scene: add_mesh(scene, "CadBlock", _cad_block, WHITE, smooth=False),
    "cube": lambda scene: add_mesh(scene, "Cube", lambda bm: bmesh.ops.create_cube(bm, size=1.2), WHITE),
    "sphere": lambda scene: add_mesh(scene, "Sphere", lambda bm: bmesh.ops.create_uvsphere(
        bm, u_segments=48, v_segments=24, radius=0.8), WHITE, smooth=True),
}
ANGLES = ((0.3, 0.2, 0.1), (1.2, 0.1, 2.6), (-0.4, 0.9, -0.8))


def background_mask(image) -> np.ndarray:
    return np.all(np.abs(image[..., :3] - BLUE_BACKGROUND[:3]) < 1e-3, axis=-1)


def outline_mask(image) -> np.ndarray:
    return np.all(np.abs(image[..., :3] - MAGENTA) < 2e-2, axis=-1)


def inspector_far(ob, camera) -> float:
    """The inspector's depth scale (effects/inspector: the farthest bound corner from the eye)."""
    corners = np.array([ob.matrix_world @ Vector(c) for c in ob.bound_box])
    return float(np.linalg.norm(corners - np.array(camera.matrix_world.translation), axis=1).max())


def depth_steps(depth_grey, far: float, pixel: float) -> np.ndarray:
    """Pixels beside a real depth step (a self-occluding contour) in the inspector's scene depth
    (grey = 1 - distance / far; 0 = nothing): 4-neighbours on the surface whose distances differ by
    more than 0.05 world units and 6 pixels' width (a face at 80 degrees steps ~6 pixels' width)."""
    surface = depth_grey > 0.0
    distance = (1.0 - depth_grey.astype(np.float64)) * far
    steps = np.zeros(depth_grey.shape, bool)
    threshold = max(0.05, 6.0 * pixel)
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(0, -1), slice(1, None)
        jump = surface[tuple(a)] & surface[tuple(b)] & (np.abs(distance[tuple(a)] - distance[tuple(b)]) > threshold)
        steps[tuple(a)] |= jump
        steps[tuple(b)] |= jump
    return steps


def outline_quality(plain, outlined, steps, width_px: float) -> dict:
    """Counts against the exact distance to the silhouette of `plain`: outline pixels farther than
    width + 2 px (`far`), outline pixels inside the silhouette more than 1.5 px from a depth step
    (`inside`) and more than width + 1.5 px from one (`inside_off_contour`: not the outline a
    self-occluding contour draws over the surface behind it, which is as wide as asked), the share of the 2-px ring around the silhouette covered (`ring`, 1 = closed)."""
    silhouette = ~background_mask(plain)
    outline = outline_mask(outlined)
    distance = silhouette_distance(silhouette)
    to_step = silhouette_distance(steps) if steps.any() else np.full(steps.shape, np.inf)
    ring = ~silhouette & (distance <= 2.0)
    inside = outline & silhouette
    return {"far": int((outline & ~silhouette & (distance > width_px + 2.0)).sum()),
            "inside": int((inside & (to_step > 1.5)).sum()),
            "inside_off_contour": int((inside & (to_step > width_px + 1.5)).sum()),
            "ring": float(outline[ring].mean()) if ring.any() else 1.0,
            "width_error": float(np.abs(distance[outline & ~silhouette].max() - width_px)) if outline.any() else 0.0}
