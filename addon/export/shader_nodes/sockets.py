"""Small helpers of the node handlers: constants, and sockets by identifier."""
from __future__ import annotations


def const(comp, value):
    return comp.b.constant(value)


def socket(sockets, key):
    """A socket by identifier (the Mix node's "A_Color"), else by name; None if absent."""
    for s in sockets:
        if s.identifier == key:
            return s
    return sockets.get(key)


def read(comp, node, key, stack, default=0.0):
    s = socket(node.inputs, key)
    return comp.socket(s, stack) if s is not None else const(comp, default)
