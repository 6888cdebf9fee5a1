"""Following node links through reroutes and node groups: groups are expanded in place,
so the compiler sees one flat tree. A place in the tree is a node plus the stack of group
nodes it sits in (outermost first)."""
from __future__ import annotations

from dataclasses import dataclass

MAX_GROUP_DEPTH = 32      # deeper than any real tree: a group that contains itself


@dataclass(frozen=True)
class Source:
    """What feeds a socket: a node's output (node set), or a socket's own value."""
    node: object = None
    output: object = None        # the node's output socket
    stack: tuple = ()
    default: object = None       # the socket whose default_value applies (node is None)


class GroupCycle(Exception):
    pass


def source_of(socket, stack: tuple = ()) -> Source:
    """The node output feeding `socket` (inside the groups `stack`), groups expanded."""
    while True:
        link = _live_link(socket)
        if link is None:
            return Source(default=socket, stack=stack)
        node, output = link.from_node, link.from_socket
        if node.bl_idname == "NodeReroute":
            socket = node.inputs[0]
        elif node.bl_idname == "NodeGroupInput":
            if not stack:               # a group input outside any group: nothing feeds it
                return Source(default=output, stack=stack)
            outer = stack[-1]
            socket, stack = _matching(outer.inputs, output), stack[:-1]
            if socket is None:
                return Source(default=output, stack=stack)
        elif node.bl_idname == "ShaderNodeGroup" or node.type == "GROUP":
            inner = _group_output(node)
            if inner is None or len(stack) >= MAX_GROUP_DEPTH:
                if len(stack) >= MAX_GROUP_DEPTH:
                    raise GroupCycle(node.name)
                return Source(default=output, stack=stack)
            socket = _matching(inner.inputs, output)
            stack = stack + (node,)
            if socket is None:
                return Source(default=output, stack=stack)
        else:
            return Source(node=node, output=output, stack=stack)


def _live_link(socket):
    if not socket.is_linked:
        return None
    link = socket.links[0]
    return None if getattr(link, "is_muted", False) or not link.is_valid else link


def _matching(sockets, like):
    """The socket of `sockets` that stands for `like` across a group boundary."""
    for s in sockets:
        if s.identifier == like.identifier:
            return s
    index = list(like.node.outputs if like.is_output else like.node.inputs).index(like)
    return sockets[index] if index < len(sockets) else None


def _group_output(group_node):
    tree = group_node.node_tree
    if tree is None:
        return None
    outputs = [n for n in tree.nodes if n.bl_idname == "NodeGroupOutput"]
    active = [n for n in outputs if n.is_active_output]
    return (active or outputs or [None])[0]
