"""The inspector's Render Pass stage: any render pass the frame can make, shown full-frame in the
viewport and F12 (Blender's viewport Render Pass choice). Its plan hook adds the shown pass's name
to plan.render_passes, so the effect that makes it draws it this frame (the viewport otherwise
writes none); the inspector then shows the pass's target (its PassOutput in plan.pass_outputs),
remapped: depth as grey by view distance, mist and shadow factors as grey, normals and positions
as colour, indices (object, material, cel band) as distinct false colours, colours as they are.
"""

from __future__ import annotations

from ...scene.render_passes import LIGHT_GROUP_PREFIX, SHADOW_FACTOR_PREFIX

LIGHT_GROUP, SHADOW_FACTOR = "LIGHT_GROUP", "SHADOW_FACTOR"  # the choices that need a name
# The fixed passes by the Render Pass setting's choice: (pass name, label, display mode); every
# PassFormat of scene/render_passes.py MADE and OURS has one (tests/test_npr_passes.py).
FIXED = {
    "DEPTH": ("Depth", "Depth", "PASS_DEPTH"),
    "MIST": ("Mist", "Mist", "PASS_VALUE"),
    "NORMAL": ("Normal", "Normal", "NORMALS"),
    "POSITION": ("Position", "Position", "PASS_POSITION"),
    "INDEXOB": ("IndexOB", "Object Index", "PASS_INDEX"),
    "INDEXMA": ("IndexMA", "Material Index", "PASS_INDEX"),
    "SHADOW": ("Shadow", "Shadow", "COLOR"),
    "EMIT": ("Emit", "Emission", "COLOR"),
    "ENV": ("Env", "Environment", "COLOR"),
    "OUTLINE": ("Outline", "Outline", "COLOR"),
    "CEL_BAND": ("Cel Band", "Cel Band", "PASS_INDEX"),
    "PRE_BLUR": ("Pre-Blur", "Pre-Blur", "COLOR"),
}
ITEMS = [(key, label, f"The {name} render pass") for key, (name, label, _) in FIXED.items()] + [
    (LIGHT_GROUP, "Light Group", "Combined_<group>: the light of the view layer's light group named in Light Group"),
    (SHADOW_FACTOR, "Shadow Factor", "Shadow_<light>: the shadow factor of the Map-th shadow-casting light")]


def shown_pass_name(snapshot, plan) -> str | None:
    """The name of the render pass the Render Pass stage shows, None when there is none to show (no
    such light group, no shadow map)."""
    inspector = snapshot.values.inspector
    if inspector.render_pass in FIXED:
        return FIXED[inspector.render_pass][0]
    if inspector.render_pass == LIGHT_GROUP:
        group = inspector.light_group
        return LIGHT_GROUP_PREFIX + group if group in snapshot.values.passes.light_groups else None
    if not plan.shadow_maps:
        return None
    index = min(max(inspector.shadow_map - 1, 0), len(plan.shadow_maps) - 1)
    return SHADOW_FACTOR_PREFIX + plan.shadow_maps[index].source.name


def ask_shown_pass(snapshot, plan) -> None:
    """Plan hook part: the shown pass joins the passes asked this frame (or a warning says why not)."""
    name = shown_pass_name(snapshot, plan)
    if name is not None:
        plan.render_passes.add(name)


def shown_output(snapshot, plan):
    """The PassOutput of the shown pass this frame, None when no effect made it."""
    name = shown_pass_name(snapshot, plan)
    return next((o for o in plan.pass_outputs if o.name == name), None)


def display(snapshot, plan) -> tuple[str, int]:
    """(display mode, component): the mode of inspect_frag.glsl and which component of the target it
    shows (0..3; -1 every one, -2 the colour opaque)."""
    inspector = snapshot.values.inspector
    mode = FIXED[inspector.render_pass][2] if inspector.render_pass in FIXED else (
        "COLOR" if inspector.render_pass == LIGHT_GROUP else "PASS_VALUE")
    output = shown_output(snapshot, plan)
    components = output.components if output is not None else (0, 1, 2, 3)
    if len(components) == 1:
        return mode, components[0]
    return mode, -1 if len(components) == 4 else -2
