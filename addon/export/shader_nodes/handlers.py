"""One function per supported shader node: (compiler, node, output socket, group stack)
→ the Val of that output. Cycles' svm nodes are the reference for each."""
from __future__ import annotations

import numpy as np

from ....core.nodes import codes as c

TABLE = c.TABLE_SIZE


def _k(comp, value):
    return comp.b.constant(value)


def socket(sockets, key):
    """A socket by identifier (the Mix node's "A_Color"), else by name; None if absent."""
    for s in sockets:
        if s.identifier == key:
            return s
    return sockets.get(key)


def _in(comp, node, key, stack, default=0.0):
    s = socket(node.inputs, key)
    return comp.socket(s, stack) if s is not None else _k(comp, default)


def value_node(comp, node, out, stack):
    return _k(comp, float(node.outputs[0].default_value))


def rgb_node(comp, node, out, stack):
    return _k(comp, list(node.outputs[0].default_value)[:3])


def object_info(comp, node, out, stack):
    try:
        ctx = comp.needs_object()
    except LookupError:
        comp.warn("Object Info outside an object (a world, say) reads zero")
        return _k(comp, 0.0)
    values = {"Location": ctx.location, "Color": ctx.color[:3], "Alpha": ctx.color[3],
              "Object Index": float(ctx.pass_index), "Random": ctx.random,
              "Material Index": 0.0}
    if out.name not in values:
        comp.warn(f"Object Info {out.name} is not supported; zero is used")
    return _k(comp, values.get(out.name, 0.0))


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
                                                              _k(comp, 1.0)])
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
    return _k(comp, 0.0)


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
        comp.warn(f"image texture {node.name!r} has no image; black is used (as Cycles "
                  f"shows a missing image as magenta, check the file)")
        return _k(comp, 0.0)
    if out.name == "Alpha":
        comp.warn(f"image texture {node.name!r} Alpha is not supported; 1 is used")
        return _k(comp, 1.0)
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


def mix(comp, node, out, stack):
    """The Mix node (Blender 3.4+): float, vector or colour."""
    kind = node.data_type
    if kind == "RGBA":
        fac = _in(comp, node, "Factor_Float", stack)
        if node.clamp_factor:
            fac = _clamp01(comp, fac)
        return _blend(comp, node.blend_type, fac, _in(comp, node, "A_Color", stack),
                      _in(comp, node, "B_Color", stack), node.clamp_result)
    suffix = "Float" if kind == "FLOAT" else "Vector"
    uniform = kind == "FLOAT" or node.factor_mode == "UNIFORM"
    fac = _in(comp, node, "Factor_Float" if uniform else "Factor_Vector", stack)
    if node.clamp_factor:
        fac = _clamp01(comp, fac)
    a, b = (_in(comp, node, f"{x}_{suffix}", stack) for x in "AB")
    if kind not in ("FLOAT", "VECTOR"):
        comp.warn(f"Mix of {kind} is not supported; A is used")
        return a
    return comp.b.op(c.LERP, 0, [fac, a, b])


def mix_rgb(comp, node, out, stack):
    """The legacy MixRGB node: its factor is always clamped."""
    fac = _clamp01(comp, comp.input(node, "Fac", stack))
    return _blend(comp, node.blend_type, fac, comp.input(node, "Color1", stack),
                  comp.input(node, "Color2", stack), node.use_clamp)


def _blend(comp, mode, fac, a, b, clamp_result):
    return comp.b.op(c.MIX, c.BLEND_MODES.index(mode), [fac, a, b],
                     c.MIX_CLAMP if clamp_result else 0)


def _clamp01(comp, v):
    return comp.b.op(c.CLAMP, 0, [v, _k(comp, 0.0), _k(comp, 1.0)])


def math(comp, node, out, stack):
    ins = [comp.socket(s, stack) for s in list(node.inputs)[:3]]
    return comp.b.op(c.MATH, c.MATH_OPS.index(node.operation), ins, int(node.use_clamp))


def vector_math(comp, node, out, stack):
    ins = [comp.socket(s, stack) for s in list(node.inputs)[:4]]
    return comp.b.op(c.VMATH, c.VMATH_OPS.index(node.operation), ins)


def invert(comp, node, out, stack):
    return comp.b.op(c.INVERT, 0, [comp.input(node, "Fac", stack),
                                   comp.input(node, "Color", stack)])


def hue_saturation(comp, node, out, stack):
    hsv = comp.b.op(c.COMBINE, 0, [comp.input(node, name, stack)
                                   for name in ("Hue", "Saturation", "Value")])
    return comp.b.op(c.HSV, 0, [hsv, comp.input(node, "Fac", stack),
                                comp.input(node, "Color", stack)])


def bright_contrast(comp, node, out, stack):
    return comp.b.op(c.BRIGHT, 0, [comp.input(node, name, stack)
                                   for name in ("Color", "Bright", "Contrast")])


def gamma(comp, node, out, stack):
    return comp.b.op(c.GAMMA, 0, [comp.input(node, "Color", stack),
                                  comp.input(node, "Gamma", stack)])


def color_ramp(comp, node, out, stack):
    """Baked into 256 entries as Cycles bakes it, so every interpolation mode matches."""
    ramp = node.color_ramp
    key = ("ramp", node.as_pointer())
    if key not in comp.baked:
        comp.baked[key] = np.array([ramp.evaluate(x)[:4] for x in np.linspace(0.0, 1.0, TABLE)])
    samples = comp.baked[key]
    column = samples[:, :3] if out.name == "Color" else np.repeat(samples[:, 3:4], 3, axis=1)
    flags = 0 if ramp.interpolation == "CONSTANT" else c.TABLE_INTERPOLATE
    return comp.b.op(c.TABLE, flags, [comp.input(node, "Fac", stack)], comp.b.table(column))


def rgb_curves(comp, node, out, stack):
    """Each channel's curve after the combined curve, baked over the clip range."""
    curves = node.mapping
    curves.initialize()
    lo, hi = curves.clip_min_x, curves.clip_max_x
    if (lo, hi) != (0.0, 1.0):
        comp.warn(f"RGB Curves {node.name!r}: a clip range other than 0–1 is rendered as 0–1")
    key = ("curves", node.as_pointer())
    if key not in comp.baked:
        xs = np.linspace(0.0, 1.0, TABLE)
        comp.baked[key] = np.array([[curves.evaluate(curves.curves[ch],
                                                     curves.evaluate(curves.curves[3], x))
                                     for ch in range(3)] for x in xs])
    table = comp.baked[key]
    flags = c.TABLE_INTERPOLATE | c.TABLE_PER_CHANNEL
    if curves.extend == "EXTRAPOLATED":
        flags |= c.TABLE_EXTRAPOLATE
    color = comp.input(node, "Color", stack)
    curved = comp.b.op(c.TABLE, flags, [color], comp.b.table(table))
    return comp.b.op(c.LERP, 0, [comp.input(node, "Fac", stack), color, curved])


def separate(comp, node, out, stack):
    mode = getattr(node, "mode", "RGB")
    if mode not in c.COLOR_MODES:
        comp.warn(f"Separate Color in {mode} is not supported; RGB is used")
    source = node.inputs[0]
    index = [s.identifier for s in node.outputs].index(out.identifier)
    return comp.b.op(c.SEPARATE, index, [comp.socket(source, stack)], int(mode == "HSV"))


def combine(comp, node, out, stack):
    mode = getattr(node, "mode", "RGB")
    if mode not in c.COLOR_MODES:
        comp.warn(f"Combine Color in {mode} is not supported; RGB is used")
    ins = [comp.socket(s, stack) for s in list(node.inputs)[:3]]
    return comp.b.op(c.COMBINE, 0, ins, int(mode == "HSV"))


def clamp(comp, node, out, stack):
    return comp.b.op(c.CLAMP, c.CLAMP_TYPES.index(node.clamp_type),
                     [comp.input(node, name, stack) for name in ("Value", "Min", "Max")])


def map_range(comp, node, out, stack):
    if node.data_type != "FLOAT":
        comp.warn(f"Map Range of vectors is not supported; the Value is passed through")
        return comp.input(node, "Value", stack)
    names = ("Value", "From Min", "From Max", "To Min", "To Max", "Steps")
    ins = [_in(comp, node, name, stack, 4.0) for name in names]
    kind = c.MAP_RANGE_TYPES.index(node.interpolation_type)
    result = comp.b.op(c.MAP_RANGE, kind, ins)
    if node.clamp and kind in (0, 1):      # Cycles clamps only these two, to the To range
        result = comp.b.op(c.CLAMP, 1, [result, ins[3], ins[4]])
    return result


def attribute(comp, node, out, stack):
    kind = node.attribute_type
    if kind in ("OBJECT", "INSTANCER"):
        try:
            ctx = comp.needs_object()
        except LookupError:
            return _k(comp, 0.0)
        value = _object_attribute(ctx.attributes.get(kind.lower()), node.attribute_name)
        if value is None:
            return _k(comp, 0.0)
        colour = np.resize(np.asarray(value, dtype=np.float64).ravel(), 3)
        if out.name == "Fac":
            return _k(comp, float(np.mean(colour)))
        return _k(comp, colour)
    if kind == "GEOMETRY":
        value = comp.mesh_attribute(node.attribute_name)
        if out.name == "Fac":
            return comp.b.op(c.TO_FLOAT, c.VECTOR_TO_FLOAT, [value])
        if out.name == "Alpha":
            comp.warn(f"Attribute {node.attribute_name!r} Alpha is not supported; 1 is used")
            return _k(comp, 1.0)
        return value
    comp.warn(f"Attribute {node.attribute_name!r} ({kind}) is not supported; the input it "
              f"feeds uses its own value")
    return None


def color_attribute(comp, node, out, stack):
    if out.name == "Alpha":
        comp.warn(f"Color Attribute {node.layer_name!r} Alpha is not supported; 1 is used")
        return _k(comp, 1.0)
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


HANDLERS = {
    "ShaderNodeValue": value_node,
    "ShaderNodeRGB": rgb_node,
    "ShaderNodeObjectInfo": object_info,
    "ShaderNodeTexCoord": texture_coordinate,
    "ShaderNodeUVMap": uv_map,
    "ShaderNodeNewGeometry": geometry,
    "ShaderNodeMapping": mapping,
    "ShaderNodeTexChecker": checker,
    "ShaderNodeTexImage": image,
    "ShaderNodeMix": mix,
    "ShaderNodeMixRGB": mix_rgb,
    "ShaderNodeMath": math,
    "ShaderNodeVectorMath": vector_math,
    "ShaderNodeInvert": invert,
    "ShaderNodeHueSaturation": hue_saturation,
    "ShaderNodeBrightContrast": bright_contrast,
    "ShaderNodeGamma": gamma,
    "ShaderNodeValToRGB": color_ramp,
    "ShaderNodeRGBCurve": rgb_curves,
    "ShaderNodeSeparateColor": separate,
    "ShaderNodeSeparateRGB": separate,
    "ShaderNodeSeparateXYZ": separate,
    "ShaderNodeCombineColor": combine,
    "ShaderNodeCombineRGB": combine,
    "ShaderNodeCombineXYZ": combine,
    "ShaderNodeClamp": clamp,
    "ShaderNodeMapRange": map_range,
    "ShaderNodeAttribute": attribute,
    "ShaderNodeVertexColor": color_attribute,
}
