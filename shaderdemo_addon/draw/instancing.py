"""One draw for many instances of one mesh: objects that share a mesh entry and everything a draw sets
(shader, materials, culling, push constants) are drawn by one GPUBatch.draw_instanced per batch, each
instance reading its own ObjectData (transforms, light lists and links, pass indices, effects' members)
from the frame's object chunks by gl_InstanceID (frame_data.glsl: object_data, frame_data.py:
ObjectBlocks). A run is objects in consecutive slots of one chunk; any other object is a run of one,
drawn as before. The passes cut their object lists into runs (`runs`) and draw each with `draw`.
"""

from __future__ import annotations

import numpy as np

from .frame_data import object_chunk_size

ENABLED = True  # False: every object drawn alone (the per-object path the instanced one must equal)


def mirrored_flags(objects) -> np.ndarray:
    """Whether each object's model has a negative scale (its winding reversed), for all at once."""
    if not objects:
        return np.zeros(0, bool)
    return np.linalg.det(np.array([o.model[:3, :3] for o in objects], dtype=np.float64)) < 0.0


def runs(objects, key=None) -> list[list]:
    """`objects`, in their order, cut into runs that one instanced draw can draw: the same mesh entry,
    the same mirroring (the culling side) and the same `key(ob)` (what else the pass sets per draw: the
    materials, the outline's settings), in consecutive slots of one object chunk."""
    if not objects:
        return []
    chunk = object_chunk_size()
    keys = [(id(ob.entry), flip, key(ob) if key is not None else None)
            for ob, flip in zip(objects, mirrored_flags(objects).tolist())]
    out, run = [], [objects[0]]
    for previous, ob, before, this in zip(objects, objects[1:], keys, keys[1:]):
        if ENABLED and this == before and ob.index == previous.index + 1 and ob.index % chunk:
            run.append(ob)
        else:
            out.append(run)
            run = [ob]
    out.append(run)
    return out


def bind(ctx, shader, run) -> None:
    """Make the run's first object the draw's first instance (its chunk bound)."""
    ctx.resources.object_ubos.bind(shader, run[0].index)


def draw(ctx, shader, batch, run, triangles: int) -> None:
    """Draw `batch` once per object of the bound run (bind): one draw either way."""
    if len(run) == 1:
        batch.draw(shader)
    else:
        batch.draw_instanced(shader, instance_start=0, instance_count=len(run))
    ctx.count_draw(triangles * len(run), instances=len(run))
