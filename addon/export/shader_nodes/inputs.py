"""Shader nodes that bring values in: constants, Object Info, texture coordinates,
attributes, Mapping and the textures (Checker, Image). One function per node:
(compiler, node, output socket, group stack) → the Val of that output."""
from __future__ import annotations

import numpy as np

from ....core.nodes import codes as c
from .sockets import const

def value_node(comp, node, out, stack):
    return const(comp, float(node.outputs[0].default_value))


def rgb_node(comp, node, out, stack):
    return const(comp, list(node.outputs[0].default_value)[:3])


OBJECT_INPUTS = {"Location": c.IN_OBJECT_LOCATION, "Color": c.IN_OBJECT_COLOR,
                 "Alpha": c.IN_OBJECT_ALPHA, "Object Index": c.IN_OBJECT_INDEX,
                 "Random": c.IN_OBJECT_RANDOM}


def object_info(comp, node, out, stack):
    if comp.object_inputs and out.name in OBJECT_INPUTS:
        return comp.b.input(OBJECT_INPUTS[out.name])
    try:
        ctx = comp.needs_object()
    except LookupError:
        comp.warn("Object Info outside an object (a world, say) reads zero")
        return const(comp, 0.0)
    values = {"Location": ctx.location, "Color": ctx.color[:3], "Alpha": ctx.color[3],
              "Object Index": float(ctx.pass_index), "Random": ctx.random,
              "Material Index": 0.0}
    if out.name not in values:
        comp.warn(f"Object Info {out.name} is not supported; zero is used")
    return const(comp, values.get(out.name, 0.0))


def _affine(comp, vector, matrix):
    return comp.b.op(c.AFFINE, 0, [vector], comp.b.table(np.asarray(matrix)[:3, :4]))


def texture_coordinate(comp, node, out, stack):
    b = comp.b
    name = out.name
    if name == "UV":
        return b.input(c.IN_UV)
    if name in ("Object", "Generated", "Normal"):
        if name == "Object" and node.object is not None:
            m = np.array([list(r) for r in node.object.matrix_world], dtype=np.float64)
            return _affine(comp, b.input(c.IN_POSITION), np.linalg.inv(m))
        try:
            ctx = comp.needs_object()
        except LookupError:
            comp.warn(f"Texture Coordinate {name} outside an object reads world positions")
            return b.input(c.IN_POSITION)
        if name == "Object":
            return _affine(comp, b.input(c.IN_POSITION), ctx.world_to_object())
        if name == "Generated":
            return _affine(comp, b.input(c.IN_POSITION), ctx.world_to_generated())
        normal_matrix = np.eye(4)
        normal_matrix[:3, :3] = ctx.matrix[:3, :3].T      # inverse transpose, inverted
        turned = _affine(comp, b.input(c.IN_NORMAL), normal_matrix)
        return b.op(c.VMATH, c.VMATH_OPS.index("NORMALIZE"), [turned, turned, turned,
                                                              const(comp, 1.0)])
    comp.warn(f"Texture Coordinate {name} is not supported; UV is used")
    return b.input(c.IN_UV)


def uv_map(comp, node, out, stack):
    if node.uv_map:
        comp.warn(f"UV Map {node.uv_map!r}: Whitted reads the active render UV map only")
    return comp.b.input(c.IN_UV)


def geometry(comp, node, out, stack):
    if out.name == "Position":
        return comp.b.input(c.IN_POSITION)
    if out.name == "Normal":
        return comp.b.input(c.IN_NORMAL)
    comp.warn(f"Geometry {out.name} is not supported; zero is used")
    return const(comp, 0.0)


def mapping(comp, node, out, stack):
    ins = [comp.input(node, name, stack) for name in ("Vector", "Location", "Rotation",
                                                      "Scale")]
    return comp.b.op(c.MAPPING, c.MAPPING_TYPES.index(node.vector_type), ins)


def default_vector(comp, node, stack, fallback: str):
    """A texture's Vector input; unlinked, Cycles uses UV (images) or Generated (others)."""
    socket = node.inputs["Vector"]
    if socket.is_linked:
        return comp.socket(socket, stack)
    if fallback == "UV":
        return comp.b.input(c.IN_UV)
    return texture_coordinate(comp, node, _Named("Generated"), stack) \
        if comp.context is not None else comp.b.input(c.IN_UV)


class _Named:
    def __init__(self, name):
        self.name = name


def checker(comp, node, out, stack):
    vector = default_vector(comp, node, stack, "Generated")
    ins = [vector, comp.input(node, "Color1", stack), comp.input(node, "Color2", stack),
           comp.input(node, "Scale", stack)]
    return comp.b.op(c.CHECKER, 1 if out.name == "Fac" else 0, ins)


def image(comp, node, out, stack):
    if node.image is None:
        comp.warn(f"image texture {node.name!r} has no image; black is used (Cycles "
                  f"shows magenta: check the file)")
        return const(comp, 0.0)
    if out.name == "Alpha":
        comp.warn(f"image texture {node.name!r} Alpha is not supported; 1 is used")
        return const(comp, 1.0)
    if node.extension != "REPEAT":
        comp.warn(f"image texture {node.name!r}: extension {node.extension} is rendered as "
                  f"REPEAT")
    if node.interpolation != "Linear":
        comp.warn(f"image texture {node.name!r}: {node.interpolation} interpolation is "
                  f"rendered as Linear")
    if node.projection != "FLAT":
        comp.warn(f"image texture {node.name!r}: {node.projection} projection is rendered "
                  f"as FLAT")
    vector = default_vector(comp, node, stack, "UV")
    return comp.b.op(c.IMAGE, 0, [vector], comp.b.image(comp.images(node.image)))


def attribute(comp, node, out, stack):
    kind = node.attribute_type
    if kind in ("OBJECT", "INSTANCER"):
        try:
            ctx = comp.needs_object()
        except LookupError:
            return const(comp, 0.0)
        value = _object_attribute(ctx.attributes.get(kind.lower()), node.attribute_name)
        if value is None:
            return const(comp, 0.0)
        colour = np.resize(np.asarray(value, dtype=np.float64).ravel(), 3)
        if out.name == "Fac":
            return const(comp, float(np.mean(colour)))
        return const(comp, colour)
    if kind == "GEOMETRY":
        value = comp.mesh_attribute(node.attribute_name)
        if out.name == "Fac":
            return comp.b.op(c.TO_FLOAT, c.VECTOR_TO_FLOAT, [value])
        if out.name == "Alpha":
            comp.warn(f"Attribute {node.attribute_name!r} Alpha is not supported; 1 is used")
            return const(comp, 1.0)
        return value
    comp.warn(f"Attribute {node.attribute_name!r} ({kind}) is not supported; the input it "
              f"feeds uses its own value")
    return None


def color_attribute(comp, node, out, stack):
    if out.name == "Alpha":
        comp.warn(f"Color Attribute {node.layer_name!r} Alpha is not supported; 1 is used")
        return const(comp, 1.0)
    return comp.mesh_attribute(node.layer_name)


def _object_attribute(obj, name):
    """Cycles' object attribute look-up: a custom property, else an RNA path."""
    if obj is None or not name:
        return None
    try:
        if name in obj.keys():
            return _numbers(obj[name])
        return _numbers(obj.path_resolve(name))
    except (ValueError, TypeError, KeyError, AttributeError):
        return None


def _numbers(value):
    try:
        return [float(v) for v in value][:4] if hasattr(value, "__len__") else [float(value)]
    except (TypeError, ValueError):
        return None
