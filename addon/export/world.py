"""World → core.World: the background colour times its strength."""
from __future__ import annotations

from ...core import World
from .material import has_volume
from .nodes import node_tree_of, surface_source
from .report import ExportReport

BLACK = (0.0, 0.0, 0.0)


def export_world(world, report: ExportReport) -> World:
    if world is None:
        return World(color=BLACK)
    tree = node_tree_of(world)
    if tree is None:
        return World(color=tuple(world.color))
    node = surface_source(tree)
    owner = f"world {world.name!r}"
    if node is None:
        if has_volume(tree):
            report.warn(owner, "volume not simulated; the world's volume is ignored and "
                        "its background is black")
        return World(color=BLACK)     # what Cycles shows for an unconnected world output
    if node.bl_idname != "ShaderNodeBackground":
        report.warn(owner, f"{node.bl_idname} is not supported (only Background); the "
                    f"world's viewport colour is used")
        return World(color=tuple(world.color))
    color, strength = node.inputs["Color"], node.inputs["Strength"]
    if color.is_linked or strength.is_linked:
        report.warn(owner, "a texture or node feeding Background is not supported; its "
                    "unlinked colour and strength are used")
    rgb = tuple(float(c) * float(strength.default_value) for c in color.default_value[:3])
    return World(color=rgb)
