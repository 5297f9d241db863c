"""Differences between the supported Blender versions (4.2 LTS, 4.5 LTS, 5.0), in one place.

Everything here is keyed on `bpy.app.version`; the rest of the code calls these and never
checks a version itself. What differs (measured with the `bpy` wheels 4.2.23, 4.5.17, 5.0.1):

- EEVEE's engine id is `BLENDER_EEVEE_NEXT` in 4.2-4.5 and `BLENDER_EEVEE` from 5.0.
- The compositor: 5.0 renders `scene.compositing_node_group` (a node group whose output is a
  `NodeGroupOutput` socket; there is no Composite node); 4.x renders the scene's own
  `scene.node_tree` (after `scene.use_nodes = True`) through a `CompositorNodeComposite`.
- A colour Mix node in the compositor: 5.0 has the shader editor's Mix (`ShaderNodeMix`, data type
  RGBA, its sockets told apart by identifier); 4.x has `CompositorNodeMixRGB` (Fac, Image, Image).
  Alpha Over: 5.0 names its inputs Background, Foreground (a Straight Alpha socket, off); 4.x has
  two `Image` inputs (background first) and `use_premultiply` (off). ID Mask: 5.0 takes its index
  and anti-aliasing as sockets, 4.x as properties (`index`, `use_antialiasing`).
- The Blur node: 5.0 takes its type and size as input sockets (`Type`, `Size` in pixels);
  4.5 takes the size as a socket and the type as `filter_type`; 4.2 has both as properties
  (`filter_type`, `size_x`/`size_y`; its `Size` socket is a 0-1 factor on them).
- Where a GLSL compile error is (SHADER_LOG_ROWS; shaders.py numbers its texts to suit, and
  shader_log.py reads the log): see below.
"""

from __future__ import annotations

from typing import Callable

import bpy

VERSION: tuple[int, int, int] = tuple(bpy.app.version)  # type: ignore[assignment]

EEVEE_ENGINE = "BLENDER_EEVEE" if VERSION >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"

# How Blender's shader log says where an error is (measured on llvmpipe, whose own message reads
# `SOURCE:ROW(COLUMN): error: ...`, ROW counted from the last `#line ROW SOURCE` the driver saw):
# - "message" (5.0): Blender turns every `#line` into a `//ine` comment the driver never sees and
#   prints `:ROW:COLUMN: Error: ...`, ROW counted from the last one (as the driver would have), and
#   echoes the offending line.
# - "needle" (4.5): the driver sees `#line`; Blender prints only a row of the whole generated source:
#   ROW plus the lines before the first `#line 1 SOURCE` in it (no row when there is none), with the
#   line there. Mesa gives SOURCE 0, not the one in force, for some semantic errors (an undeclared
#   name, an unknown function), so no SOURCE number can tell our texts apart.
# - "driver" (4.2): the driver sees `#line`; Blender prints ROW as if it counted the whole generated
#   source, with that line of it (unrelated to the error).
SHADER_LOG_ROWS = "message" if VERSION >= (5, 0, 0) else "needle" if VERSION >= (4, 5, 0) else "driver"


def compositor_tree(scene, name: str) -> tuple[object, object, Callable[[], None]]:
    """A compositor node tree that `scene` renders: (tree, the input socket the final image goes
    to, a function that removes what the caller added and puts the previous set-up back).
    On 4.x a tree the scene did not use (`use_nodes` off) is emptied first."""
    if VERSION >= (5, 0, 0):
        tree = bpy.data.node_groups.new(name, "CompositorNodeTree")
        tree.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
        output = tree.nodes.new("NodeGroupOutput")
        previous = scene.compositing_node_group
        scene.compositing_node_group = tree

        def restore() -> None:
            scene.compositing_node_group = previous
            bpy.data.node_groups.remove(tree)

        return tree, output.inputs[0], restore
    previous_use_nodes = scene.use_nodes
    scene.use_nodes = True  # creates scene.node_tree (owned by the scene) on first use
    tree = scene.node_tree
    if not previous_use_nodes:
        # Nothing rendered this tree: drop what is in it (a new tree's Render Layers node would
        # render the window's scene through its own engine, e.g. 64 EEVEE samples).
        tree.nodes.clear()
    kept = {node.name for node in tree.nodes}
    # One Composite node is the output: reuse the scene's (re-linked on restore), else add one.
    composite = next((n for n in tree.nodes if n.bl_idname == "CompositorNodeComposite"), None)
    if composite is None:
        composite = tree.nodes.new("CompositorNodeComposite")
    image_input = composite.inputs["Image"]
    previous_source = image_input.links[0].from_socket if image_input.is_linked else None

    def restore() -> None:
        for node in [n for n in tree.nodes if n.name not in kept]:
            tree.nodes.remove(node)
        if previous_source is not None:
            tree.links.new(previous_source, image_input)
        scene.use_nodes = previous_use_nodes

    return tree, image_input, restore


def compositor_mix(tree, blend_type: str = "MIX") -> tuple[object, object, object, object, object]:
    """A colour Mix node (blend_type as Blender's: 'MIX', 'ADD', 'MULTIPLY', ...) added to a compositor
    tree: (node, its factor input, its A and B colour inputs, its colour output)."""
    if VERSION >= (5, 0, 0):
        node = tree.nodes.new("ShaderNodeMix")
        node.data_type, node.blend_type = "RGBA", blend_type
        socket = {s.identifier: s for s in (*node.inputs, *node.outputs)}
        return node, socket["Factor_Float"], socket["A_Color"], socket["B_Color"], socket["Result_Color"]
    node = tree.nodes.new("CompositorNodeMixRGB")
    node.blend_type = blend_type
    return node, node.inputs[0], node.inputs[1], node.inputs[2], node.outputs[0]


def compositor_alpha_over(tree) -> tuple[object, object, object, object]:
    """An Alpha Over node (a premultiplied foreground over the background, factor 1) added to a
    compositor tree: (node, its background input, its foreground input, its output)."""
    node = tree.nodes.new("CompositorNodeAlphaOver")
    if VERSION >= (5, 0, 0):
        return node, node.inputs["Background"], node.inputs["Foreground"], node.outputs[0]
    node.use_premultiply = False
    return node, node.inputs[1], node.inputs[2], node.outputs[0]


def compositor_id_mask(tree, index: int) -> tuple[object, object, object]:
    """An ID Mask node of pass index `index`, not anti-aliased (1 exactly where the index is), added to
    a compositor tree: (node, its ID value input, its Alpha output)."""
    node = tree.nodes.new("CompositorNodeIDMask")
    if VERSION >= (5, 0, 0):
        node.inputs["Index"].default_value = index
        node.inputs["Anti-Alias"].default_value = False
    else:
        node.index, node.use_antialiasing = index, False
    return node, node.inputs[0], node.outputs[0]


def set_gaussian_blur(node, size_px: int) -> None:
    """Make a compositor Blur node a Gaussian of `size_px` pixels (both axes, not relative)."""
    if VERSION >= (5, 0, 0):
        node.inputs["Type"].default_value = "Gaussian"
        node.inputs["Size"].default_value = (size_px, size_px)
        return
    node.filter_type = "GAUSS"
    node.use_relative = False
    if VERSION >= (4, 5, 0):
        node.inputs["Size"].default_value = (size_px, size_px)
    else:
        node.size_x = node.size_y = size_px
        node.inputs["Size"].default_value = 1.0  # a factor on size_x/size_y in 4.2


def action_fcurves(action, animation_data) -> list:
    """The F-curves an ID's action animates it with: the action's own before 4.4, the channel bag
    of the ID's slot since (slotted actions; 5.0 has no Action.fcurves)."""
    if VERSION < (4, 4, 0):
        return list(action.fcurves)
    from bpy_extras import anim_utils

    slot = animation_data.action_slot
    bag = anim_utils.action_get_channelbag_for_slot(action, slot) if slot is not None else None
    return list(bag.fcurves) if bag is not None else []
