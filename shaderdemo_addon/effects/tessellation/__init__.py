"""Tessellation: an object's triangles subdivided on the CPU before drawing, within the scene's
triangle budget (prepare_objects swaps in the subdivided mesh; the subdivision itself is
scene/tessellation.py, cached on the mesh's entry); no pass of its own."""

from __future__ import annotations

import math
from dataclasses import replace

from ...scene.tessellation import triangles_per_input


def prepare_objects(objects, frame) -> list:
    """Every object that asks, subdivided: a request over the budget is scaled down (factors x
    sqrt(budget / request)) with a warning."""
    wanted = [o for o in objects if o.values is not None and o.values.tessellation.enabled
              and o.entry.arrays.triangle_count]
    if not wanted:
        return objects
    budget_setting = frame.values.tessellation.triangle_budget
    plain = sum(o.entry.arrays.triangle_count for o in objects if o not in wanted)
    budget = max(budget_setting - plain, len(wanted))
    factors = {o.index: [o.values.tessellation.edge_factor, o.values.tessellation.inside_factor] for o in wanted}

    def requested() -> int:
        return sum(o.entry.arrays.triangle_count * triangles_per_input(*factors[o.index],
                                                                       o.values.tessellation.partitioning)
                   for o in wanted)

    asked = requested()
    while requested() > budget and any(max(f) > 1.0 for f in factors.values()):
        scale = max(math.sqrt(budget / requested()), 0.5) * 0.999
        for f in factors.values():
            f[0], f[1] = max(1.0, f[0] * scale), max(1.0, f[1] * scale)
    if asked > budget:
        frame.warnings.append(f"tessellation asked for {asked:,} triangles, over the budget of "
                              f"{budget_setting:,}: factors scaled down to {requested():,}")
    result = list(objects)
    for ob in wanted:
        settings = (float(factors[ob.index][0]), float(factors[ob.index][1]), ob.values.tessellation.partitioning,
                    ob.values.tessellation.surface)
        result[ob.index] = replace(ob, entry=frame.meshes.tessellated(ob.entry, settings, ob.name))
    return result


def mesh_arrays_needed(entry, values, frame_values) -> bool:
    """Tessellation subdivides the mesh's corners whenever its settings change: they stay in memory."""
    return values is not None and values.tessellation.enabled
