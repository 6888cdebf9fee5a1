"""Procedural texture nodes (Noise and the rest), compiled to core's texture ops, which
compute what Cycles' svm/*.h compute (core/nodes/noise.py ...). One function per node:
(compiler, node, output socket, group stack) → the Val of that output."""
from __future__ import annotations

import bpy

from ....core.nodes import codes as c
from ....core.nodes import patterns
from ....core.nodes import voronoi as cells
from .inputs import default_vector
from .sockets import const, read

DIMENSIONS = {"1D": 1, "2D": 2, "3D": 3, "4D": 4}


def _vector(comp, node, stack):
    """The Vector input; Generated coordinates when unlinked, as in Cycles."""
    if not any(s.identifier == "Vector" and s.enabled for s in node.inputs):
        return const(comp, 0.0)
    return default_vector(comp, node, stack, "Generated")


# What an input absent from older Blenders means (Noise had no Lacunarity before 4.0).
ABSENT = {"Lacunarity": 2.0, "Gain": 1.0, "Detail Scale": 1.0, "Detail Roughness": 0.5}


def _triple(comp, node, names, stack):
    """Three float inputs packed in one register (texture ops read up to six)."""
    vals = [read(comp, node, n, stack, ABSENT.get(n, 0.0)) if n else const(comp, 0.0)
            for n in names]
    return comp.b.op(c.COMBINE, 0, vals)


def check_texture_mapping(comp, node):
    """The legacy per-node texture mapping (2.7x files; hidden in today's UI): Cycles
    applies it, Whitted does not, so a non-identity one is named."""
    m = getattr(node, "texture_mapping", None)
    if m is None:
        return
    moved = (any(abs(v) > 1e-9 for v in m.translation) or any(abs(v) > 1e-9 for v in m.rotation)
             or any(abs(v - 1.0) > 1e-9 for v in m.scale) or m.use_min or m.use_max
             or (m.mapping_x, m.mapping_y, m.mapping_z) != ("X", "Y", "Z"))
    if moved:
        comp.warn(f"{node.bl_label} {node.name!r}: its legacy texture mapping is ignored "
                  f"(use a Mapping node)")


def noise(comp, node, out, stack):
    check_texture_mapping(comp, node)
    dims = DIMENSIONS[node.noise_dimensions]
    kind = getattr(node, "noise_type", "FBM")        # Blender before 4.1: always fBM
    sub = dims + c.NOISE_TYPE_STEP * c.NOISE_TYPES.index(kind)
    flags = (c.NOISE_NORMALIZE if getattr(node, "normalize", True) else 0) \
        | (c.NOISE_COLOR if out.identifier == "Color" else 0)
    ins = [_vector(comp, node, stack),
           _triple(comp, node, ("W", "Scale", "Detail"), stack),
           _triple(comp, node, ("Roughness", "Lacunarity", "Offset"), stack),
           _triple(comp, node, ("Gain", "Distortion", None), stack)]
    return comp.b.op(c.NOISE, sub, ins, flags)


def white_noise(comp, node, out, stack):
    dims = DIMENSIONS[node.noise_dimensions]
    flags = c.NOISE_COLOR if out.identifier == "Color" else 0
    return comp.b.op(c.WHITE_NOISE, dims, [_vector(comp, node, stack),
                                           read(comp, node, "W", stack)], flags)


def gradient(comp, node, out, stack):
    check_texture_mapping(comp, node)
    kind = patterns.GRADIENT_TYPES.index(node.gradient_type)
    return comp.b.op(c.GRADIENT, kind, [_vector(comp, node, stack)])


def wave(comp, node, out, stack):
    check_texture_mapping(comp, node)
    bands = node.wave_type == "BANDS"
    direction = (patterns.BANDS_DIRECTIONS.index(node.bands_direction) if bands
                 else patterns.RINGS_DIRECTIONS.index(node.rings_direction))
    profile = patterns.WAVE_PROFILES.index(node.wave_profile)
    step = c.WAVE_STEP
    sub = profile + step * (direction + step * patterns.WAVE_TYPES.index(node.wave_type))
    ins = [_vector(comp, node, stack),
           _triple(comp, node, ("Scale", "Distortion", "Detail"), stack),
           _triple(comp, node, ("Detail Scale", "Detail Roughness", "Phase Offset"), stack)]
    return comp.b.op(c.WAVE, sub, ins)


def magic(comp, node, out, stack):
    check_texture_mapping(comp, node)
    ins = [_vector(comp, node, stack), _triple(comp, node, ("Scale", "Distortion", None), stack)]
    return comp.b.op(c.MAGIC, int(node.turbulence_depth), ins,
                     c.MAGIC_FAC if out.identifier == "Fac" else 0)


def brick(comp, node, out, stack):
    check_texture_mapping(comp, node)
    settings = comp.b.table([node.offset, node.offset_frequency, node.squash,
                             node.squash_frequency])
    ins = [_vector(comp, node, stack)] + [comp.input(node, name, stack)
                                          for name in ("Color1", "Color2", "Mortar")]
    ins += [_triple(comp, node, ("Scale", "Mortar Size", "Mortar Smooth"), stack),
            _triple(comp, node, ("Bias", "Brick Width", "Row Height"), stack)]
    return comp.b.op(c.BRICK, 1 if out.identifier == "Fac" else 0, ins, settings)


# Voronoi's formulas are checked against Cycles of Blender 4.x (tests/addon/test_voronoi.py);
# under bpy 5.3 the same comparisons differ at nearly every pixel, not yet understood, so
# there it falls back, and the report says so, rather than look right and be wrong.
VORONOI_CHECKED_BEFORE = (5, 0, 0)


def voronoi(comp, node, out, stack):
    check_texture_mapping(comp, node)
    if bpy.app.version >= VORONOI_CHECKED_BEFORE:
        comp.warn(f"Voronoi Texture {node.name!r}: not supported in Blender "
                  f"{bpy.app.version_string} (Whitted's Voronoi is Blender 4's); the unlinked "
                  f"value of the input it feeds is used")
        return None
    dims = DIMENSIONS[node.voronoi_dimensions]
    feature, metric = node.feature, getattr(node, "distance", "EUCLIDEAN")
    if feature not in cells.FEATURES or metric not in cells.METRICS \
            or out.identifier not in cells.OUTPUTS:          # a newer Blender's addition
        comp.warn(f"Voronoi Texture {node.name!r}: {feature} / {metric} / {out.name} is not "
                  f"supported; the unlinked value of the input it feeds is used")
        return None
    step = c.VORONOI_STEP
    sub = dims + step * (cells.FEATURES.index(feature) + step * cells.METRICS.index(metric))
    k = (c.VORONOI_NORMALIZE if getattr(node, "normalize", False) else 0) \
        | (cells.OUTPUTS.index(out.identifier) << 1)
    ins = [_vector(comp, node, stack),
           _triple(comp, node, ("Scale", "Detail", "Roughness"), stack),
           _triple(comp, node, ("Lacunarity", "Smoothness", "Exponent"), stack),
           _triple(comp, node, ("Randomness", "W", None), stack)]
    return comp.b.op(c.VORONOI, sub, ins, k)


HANDLERS = {
    "ShaderNodeTexNoise": noise,
    "ShaderNodeTexWhiteNoise": white_noise,
    "ShaderNodeTexGradient": gradient,
    "ShaderNodeTexWave": wave,
    "ShaderNodeTexMagic": magic,
    "ShaderNodeTexBrick": brick,
    "ShaderNodeTexVoronoi": voronoi,
}
