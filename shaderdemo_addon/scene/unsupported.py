"""What of a scene Shader Demo does not draw, named in the frame's warnings (or its `skipped` list) so
no image is silently wrong: Freestyle, a view layer's samples,
world volumes, particle hair, volumes, Grease Pencil, light probes (what a light says that is not drawn is named by scene/lights.py: not_drawn).
docs/manual.md's "Every scene feature" table lists what each feature becomes; the materials' own (Principled layers, normal inputs, volumes) are named by
scene/materials.py. Every value is read through the boundary (its Blender limits)."""

from __future__ import annotations

from . import boundary

GREASE_PENCIL = "Grease Pencil objects are not drawn"
NOT_DRAWN_TYPES = {"GREASEPENCIL": GREASE_PENCIL, "GPENCIL": GREASE_PENCIL}
LIGHT_PROBES = "light probes are not used (there is no indirect light: the World's colour is the ambient)"


def _value(struct, name: str, owner: str, report: boundary.Report, default=None):
    """struct.name through the boundary (Blender's own limits); `default` where the version has none."""
    if struct is None or struct.bl_rna.properties.get(name) is None:
        return default
    return boundary.check_value(struct, name, None, owner, report)


def frame_notes(scene, view_layer, purpose: str, report: boundary.Report) -> list[str]:
    """The frame's camera, render and view layer settings that are not drawn, one line each."""
    notes = []
    render = scene.render
    scene_owner, layer_owner = f"scene '{scene.name}'", f"view layer '{view_layer.name}'"
    if _value(render, "use_freestyle", scene_owner, report, False) and \
            _value(view_layer, "use_freestyle", layer_owner, report, True):
        notes.append(f"{scene_owner}: Freestyle lines are not drawn (the Outline effect draws lines of its own)")
    samples = _value(view_layer, "samples", layer_owner, report, 0)
    if purpose == "RENDER" and samples:
        notes.append(f"{layer_owner}: its Samples override ({samples}) is not read: Shader Demo's Sampling > "
                     "Render is used")
    world = layer_world(scene, view_layer)
    if world is not None and world_volume(world):
        notes.append(f"world '{world.name}': its Volume (world fog) is not drawn")
    return notes


def layer_world(scene, view_layer):
    """The World a view layer renders: its World Override, else the scene's."""
    override = getattr(view_layer, "world_override", None)
    return override if override is not None else scene.world


def world_volume(world) -> bool:
    tree = world.node_tree
    if tree is None:
        return False
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_WORLD" and n.target in {"ALL", "EEVEE"}]
    output = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    volume = output.inputs.get("Volume") if output is not None else None
    return volume is not None and volume.is_linked and not volume.links[0].is_muted


def volume_note(ob, original) -> str:
    """The warning for a volume (a Volume object, or Geometry Nodes' Mesh to Volume), naming its materials."""
    names = [slot.material.name for slot in ob.material_slots if slot.material is not None]
    materials = f" (material {', '.join(repr(n) for n in names)})" if names else ""
    return f"object '{original.name}': its volume{materials} is not drawn (volumes are not drawn)"


def hair_notes(ob, view_layer) -> list[dict]:
    """skipped entries for the particle hair of mesh object `ob` (its Particle Systems of type Hair,
    shown in renders), when the view layer renders hair (Filter > Strands, `use_strand`)."""
    if not getattr(view_layer, "use_strand", True):
        return []
    out = []
    modifiers = {m.particle_system.name: m for m in ob.modifiers if m.type == "PARTICLE_SYSTEM"}
    for system in ob.particle_systems:
        modifier = modifiers.get(system.name)
        if system.settings.type == "HAIR" and system.settings.render_type == "PATH" and (
                modifier is None or modifier.show_render):
            out.append({"object": ob.original.name,
                        "reason": f"particle system '{system.name}' (hair, {len(system.particles)} strands) is not "
                                  "drawn"})
    return out
