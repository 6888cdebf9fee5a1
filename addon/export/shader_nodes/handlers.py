"""Shader nodes that compute: Mix, Math, Vector Math, colour adjustments, ramps and
curves, Separate/Combine, Clamp, Map Range; and the table of every supported node.
Cycles' svm nodes are the reference for each."""
from __future__ import annotations

import numpy as np

from ....core.nodes import codes as c
from .inputs import (attribute, checker, color_attribute, geometry, image, mapping,
                     object_info, rgb_node, texture_coordinate, uv_map, value_node)
from .sockets import const, read
from .textures import HANDLERS as TEXTURE_HANDLERS

TABLE = c.TABLE_SIZE


def mix(comp, node, out, stack):
    """The Mix node (Blender 3.4+): float, vector or colour."""
    kind = node.data_type
    if kind == "RGBA":
        fac = read(comp, node, "Factor_Float", stack)
        if node.clamp_factor:
            fac = _clamp01(comp, fac)
        return _blend(comp, node.blend_type, fac, read(comp, node, "A_Color", stack),
                      read(comp, node, "B_Color", stack), node.clamp_result)
    suffix = "Float" if kind == "FLOAT" else "Vector"
    uniform = kind == "FLOAT" or node.factor_mode == "UNIFORM"
    fac = read(comp, node, "Factor_Float" if uniform else "Factor_Vector", stack)
    if node.clamp_factor:
        fac = _clamp01(comp, fac)
    a, b = (read(comp, node, f"{x}_{suffix}", stack) for x in "AB")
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
    return comp.b.op(c.CLAMP, 0, [v, const(comp, 0.0), const(comp, 1.0)])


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
        comp.warn("Map Range of vectors is not supported; the Value is passed through")
        return comp.input(node, "Value", stack)
    names = ("Value", "From Min", "From Max", "To Min", "To Max", "Steps")
    ins = [read(comp, node, name, stack, 4.0) for name in names]
    kind = c.MAP_RANGE_TYPES.index(node.interpolation_type)
    result = comp.b.op(c.MAP_RANGE, kind, ins)
    if node.clamp and kind in (0, 1):      # Cycles clamps only these two, to the To range
        result = comp.b.op(c.CLAMP, 1, [result, ins[3], ins[4]])
    return result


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
    **TEXTURE_HANDLERS,
}
