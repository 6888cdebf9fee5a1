"""A BSDF's linked Normal input → core.reference.bump's NormalMap or Bump (core perturbs the shading
normal per hit). Tangent-space Normal Maps and Bump nodes on a height are mapped; what is
not (other spaces, linked Strength or Distance, a Bump's own Normal input) is reported and
left out. docs/blender-mapping.md, "Normal Map and Bump", says how each maps."""
from __future__ import annotations

import numpy as np

from ....core.scene.perturbation import Bump, NormalMap
from ....core.nodes import ShaderProgram
from .compiler import NodeCompiler
from .graph import GroupCycle, source_of

UNSUPPORTED = "normal and bump maps other than a tangent-space Normal Map or a Bump node " \
              "are not supported; the mesh normals are used"


def perturbation_of(socket, make_compiler, warn):
    """The NormalMap or Bump feeding a BSDF's Normal `socket`, or None (reported where
    something feeds it that cannot be mapped). `make_compiler()` gives a fresh
    NodeCompiler sharing the material's caches."""
    try:
        src = source_of(socket)
    except GroupCycle as cycle:
        warn(f"node group {cycle} contains itself; the mesh normals are used")
        return None
    node = src.node
    if node is None:
        return None
    if node.bl_idname == "ShaderNodeNormalMap":
        return _normal_map(node, src.stack, make_compiler(), warn)
    if node.bl_idname == "ShaderNodeBump":
        return _bump(node, src.stack, make_compiler(), warn)
    warn(f"{node.bl_idname} ({node.name!r}) feeding the Normal input: {UNSUPPORTED}")
    return None


def _constant_input(node, name, warn) -> float:
    sock = node.inputs[name]
    if sock.is_linked:
        warn(f"{node.name!r} {name} is linked, which Whitted does not evaluate; its "
             f"unlinked value {float(sock.default_value):g} is used")
    return float(sock.default_value)


def _normal_map(node, stack, nodes: NodeCompiler, warn):
    if node.space != "TANGENT":
        warn(f"Normal Map {node.name!r} in {node.space.title().replace('_', ' ')} space is not "
             f"supported (tangent space is); the mesh normals are used")
        return None
    if node.uv_map:
        warn(f"Normal Map {node.name!r} names UV map {node.uv_map!r}; Whitted's tangents "
             f"come from the render UV map")
    strength = max(_constant_input(node, "Strength", warn), 0.0)
    value = nodes.socket(node.inputs["Color"], stack)
    folded = nodes.constant_of(value)
    color = (np.maximum(folded, 0.0) if folded is not None
             else nodes.b.finish(value, f"{node.name} Color"))
    return NormalMap(color=color, strength=strength)


def _bump(node, stack, nodes: NodeCompiler, warn):
    if node.inputs["Normal"].is_linked:
        warn(f"Bump {node.name!r}: its own Normal input is linked, which Whitted leaves out; "
             f"the bump tilts the mesh normal")
    strength = min(max(_constant_input(node, "Strength", warn), 0.0), 1.0)
    distance = _constant_input(node, "Distance", warn)
    height = nodes.socket(node.inputs["Height"], stack)
    if height.is_const:
        return None                      # a constant height has no slope: no change
    return Bump(nodes.b.finish(height, f"{node.name} Height"), strength=strength,
                distance=distance, invert=bool(node.invert))


def normal_key(normal) -> tuple | None:
    """What tells two materials' normal perturbations apart (for material_key)."""
    if normal is None:
        return None
    program = getattr(normal, "color", getattr(normal, "height", None))
    if isinstance(program, ShaderProgram):
        program = (program.code.tobytes(), program.consts.tobytes(),
                   tuple(id(t) for t in program.images))
    else:
        program = tuple(np.round(program, 12))
    return (type(normal).__name__, program) + tuple(
        getattr(normal, k, None) for k in ("strength", "distance", "invert"))