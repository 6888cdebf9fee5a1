"""Shader node trees of materials and worlds, across Blender versions."""
from __future__ import annotations

import warnings


def node_tree_of(idblock):
    """The node tree Blender renders with, or None for a node-less material or world.

    Blender 5 deprecates `use_nodes` (everything has nodes; 6.0 removes the switch), so
    it is read quietly and taken as True where it is gone.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        use_nodes = getattr(idblock, "use_nodes", True)
    return idblock.node_tree if use_nodes else None


def surface_source(tree):
    """The node feeding the render output's Surface socket, or None if nothing does."""
    output = tree.get_output_node("CYCLES") or tree.get_output_node("ALL")
    if output is None or not output.inputs["Surface"].is_linked:
        return None
    return output.inputs["Surface"].links[0].from_node
