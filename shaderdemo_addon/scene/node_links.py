"""Following a node tree's links as Blender evaluates them (through reroutes and node groups, not through
muted links or nodes), and the one error every reader of a node tree raises for what it cannot read: shared by the
material's colour (material_nodes.py) and its normal (normal_inputs.py)."""

from __future__ import annotations


class Unsupported(Exception):
    """A node (or a use of one) this reader cannot turn into our material inputs."""

    def __init__(self, node, why: str = ""):
        super().__init__(f"node '{node.name}' ({node.bl_idname}){': ' + why if why else ''}")


def source_socket(socket):
    """(node, output socket) feeding `socket`, as Blender evaluates it: through reroutes, into a Group
    node's tree at its Group Output and out of it at its Group Input to that Group node's inputs; None
    when nothing (unmuted) does. A node inside a group comes as a GroupMember (its inputs follow its
    Group Input to the Group node it is reached through); a group input nothing feeds comes as a
    GroupDefault, a constant node of that input's value."""
    start, path = _unwrap(socket)
    socket = valued = start  # valued: the last input whose own value counts if nothing feeds it (not a reroute's)
    while socket is not None and socket.is_linked:
        link = socket.links[0]
        if link.is_muted or not link.is_valid:
            break
        node = link.from_node
        if node.mute:
            raise Unsupported(node, "muted")
        if node.type == "REROUTE":
            socket = node.inputs[0]
        elif node.type == "GROUP_INPUT":
            if not path:
                return None  # a Group Input outside any use of its group (a tree that is not a material's)
            outer = path[-1]
            socket = valued = _by_identifier(outer.inputs, link.from_socket.identifier, outer)
            path = path[:-1]
        elif node.type == "GROUP":
            socket = valued = _group_output_input(node, link.from_socket)
            path = path + (node,)
        else:
            return (GroupMember(node, path), link.from_socket) if path else (node, link.from_socket)
    return None if valued is start else _group_default(valued, start)


class GroupMember:
    """A node inside a node group, reached through the Group nodes `path` (outermost first): everything
    is the node's, but its inputs follow the group's Group Input back to the last Group node's inputs."""

    def __init__(self, node, path: tuple) -> None:
        self._node, self._path = node, path

    def __getattr__(self, name):
        return getattr(self._node, name)

    @property
    def inputs(self):
        return _GroupInputs(self._node.inputs, self._path)


class _GroupInputs:
    def __init__(self, inputs, path: tuple) -> None:
        self._inputs, self._path = inputs, path

    def _wrap(self, socket):
        return None if socket is None else _GroupSocket(socket, self._path)

    def __getitem__(self, key):
        return self._wrap(self._inputs[key])

    def get(self, key, default=None):
        socket = self._inputs.get(key)
        return default if socket is None else self._wrap(socket)

    def __iter__(self):
        return (self._wrap(s) for s in self._inputs)

    def __len__(self) -> int:
        return len(self._inputs)


class _GroupSocket:
    """An input socket of a GroupMember: source_socket follows it through its group's uses."""

    def __init__(self, socket, path: tuple) -> None:
        self._socket, self._path = socket, path

    def __getattr__(self, name):
        return getattr(self._socket, name)


class GroupDefault:
    """A group input that nothing feeds, as a constant node of its value (a VALUE node for a float
    input, an RGB node for a colour), named after the Group node whose input it is."""

    def __init__(self, kind: str, value, owner) -> None:
        self.type, self.name, self.bl_idname = kind, owner.name, owner.bl_idname
        self.outputs = (_Constant(value),)
        self.mute = False


class _Constant:
    def __init__(self, value) -> None:
        self.default_value, self.identifier, self.name = value, "Value", "Value"


def _unwrap(socket) -> tuple:
    if isinstance(socket, _GroupSocket):
        return socket._socket, socket._path
    return socket, ()


def _by_identifier(sockets, identifier: str, node):
    for socket in sockets:
        if socket.identifier == identifier:
            return socket
    raise Unsupported(node, f"has no socket '{identifier}'")


def _group_output_input(node, output):
    """The input of `node`'s (a Group node) active Group Output that its `output` gives."""
    tree = node.node_tree
    if tree is None:
        raise Unsupported(node, "has no node group")
    outputs = [n for n in tree.nodes if n.type == "GROUP_OUTPUT"]
    active = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    if active is None:
        raise Unsupported(node, "its group has no Group Output")
    return _by_identifier(active.inputs, output.identifier, node)


def _group_default(socket, start):
    """The constant a group's input gives where nothing feeds it (`socket`: that Group node input), read
    at `start` (the input that reached it): its value as Blender converts it between a float and a colour."""
    owner = socket.node
    if socket.type == "SHADER":
        return None  # no shader: as an unlinked Surface
    if socket.type == start.type == "VALUE":
        node = GroupDefault("VALUE", float(socket.default_value), owner)
    elif socket.type == start.type == "RGBA":
        node = GroupDefault("RGB", tuple(socket.default_value), owner)
    elif socket.type == "VALUE" and start.type == "RGBA":  # a float into a colour: grey
        v = float(socket.default_value)
        node = GroupDefault("RGB", (v, v, v, 1.0), owner)
    else:
        raise Unsupported(owner, f"its unlinked input '{socket.name}' ({socket.type.lower()}) feeds a "
                                 f"{start.type.lower()} input")
    return node, node.outputs[0]


def constant_value(socket) -> float:
    """A float input that must be a constant here (linked from a Value node is fine)."""
    found = source_socket(socket)
    if found is None:
        return float(socket.default_value)
    node, _ = found
    if node.type == "VALUE":
        return float(node.outputs[0].default_value)
    raise Unsupported(node, f"feeds '{socket.name}', which is read as a constant only")
