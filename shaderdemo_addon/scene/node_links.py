"""Following a node tree's links as Blender evaluates them (through reroutes, not through muted links
or nodes), and the one error every reader of a node tree raises for what it cannot read: shared by the
material's colour (material_nodes.py) and its normal (normal_inputs.py)."""

from __future__ import annotations


class Unsupported(Exception):
    """A node (or a use of one) this reader cannot turn into our material inputs."""

    def __init__(self, node, why: str = ""):
        super().__init__(f"node '{node.name}' ({node.bl_idname}){': ' + why if why else ''}")


def source_socket(socket):
    """(node, output socket) feeding `socket` through reroutes; None when nothing (unmuted) does."""
    while socket is not None and socket.is_linked:
        link = socket.links[0]
        if link.is_muted or not link.is_valid:
            return None
        node = link.from_node
        if node.mute:
            raise Unsupported(node, "muted")
        if node.type != "REROUTE":
            return node, link.from_socket
        socket = node.inputs[0]
    return None


def constant_value(socket) -> float:
    """A float input that must be a constant here (linked from a Value node is fine)."""
    found = source_socket(socket)
    if found is None:
        return float(socket.default_value)
    node, _ = found
    if node.type == "VALUE":
        return float(node.outputs[0].default_value)
    raise Unsupported(node, f"feeds '{socket.name}', which is read as a constant only")
