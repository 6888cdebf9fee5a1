"""Cycles' light passes in Whitted's terms: which pass each contribution of a path lands in.

Cycles files a path's light by the kind of its first bounce off what the camera sees
(diffuse, glossy, transmission) and by whether it arrives at that first bounce (Direct:
a lamp, emissive surface or the world seen from the first shading point, by a shadow ray
or by the bounced ray itself) or further on (Indirect). A Direct or Indirect pass is
written divided by its Color pass (the lobe's albedo at the first hit), so that
Combined = Σ (Direct + Indirect)·Color + Emission + Environment + Volume Direct + Volume
Indirect, pixel by pixel. Whitted's paths are chains of specular bounces, so:

- at the camera's own hit (ray depth 0, index-matched crossings included): its emission
  and the lights its ray meets are Emission, a ray escaping to the world is Environment,
  lamp light through the diffuse lobe (and the ambient term) is Diffuse Direct, through a
  Phong or GGX highlight Glossy Direct; lamp light scattered in a medium is Volume Direct;
- a mirror or glossy ray of that hit (depth 1): what it meets (the world, a light, an
  emissive surface) is Glossy Direct, everything lit at its own hit or deeper Glossy
  Indirect; refracted rays likewise give Transmission Direct / Indirect;
- Diffuse Indirect is 0: no ray leaves a diffuse surface.

The buffers learn which category a stage adds (`Category`); SampleBuffers.watch turns what
the stage added to the branch rows into pass rows, for any back end (docs/blender-mapping.md).
"""
from __future__ import annotations

from enum import IntEnum

import numpy as np

from ..arrays import rows
from ..optics import dot
from .media import PASS_THROUGH


class Category(IntEnum):
    """What kind of light a stage adds to the rays' samples."""
    HIT = 0        # the ray meets an emitter: a surface's or medium's emission, a light
    ESCAPE = 1     # the ray leaves the scene and sees the world
    GATHER = 2     # light reflected by the diffuse lobe at the ray's hit (and ambient)
    HIGHLIGHT = 3  # light reflected by a Phong or GGX highlight at the ray's hit
    SCATTER = 4    # lamp light scattered towards the ray in a medium


# The raw rows kept per sample (Direct and Indirect before division by their Color).
RAW_PASSES = ("emission", "environment", "diffuse_direct", "glossy_direct", "glossy_indirect",
              "transmission_direct", "transmission_indirect", "volume_direct",
              "volume_indirect")
COLOUR_PASSES = ("diffuse_color", "glossy_color", "transmission_color")
# Each divided pass and the Color it is divided by; Diffuse Indirect is always 0.
DIVIDED = {"diffuse_direct": "diffuse_color", "glossy_direct": "glossy_color",
           "glossy_indirect": "glossy_color", "transmission_direct": "transmission_color",
           "transmission_indirect": "transmission_color"}
LIGHT_PASSES = tuple(p for p in RAW_PASSES) + ("diffuse_indirect",) + COLOUR_PASSES
_ROW = {name: i for i, name in enumerate(RAW_PASSES)}


def _row_table() -> np.ndarray:
    """ROW[branch, level, category]: the raw row a contribution goes to. Level is the ray's
    depth, 2 standing for any deeper; branch is core.wavefront.rays.Branch."""
    camera = {Category.HIT: "emission", Category.ESCAPE: "environment",
              Category.GATHER: "diffuse_direct", Category.HIGHLIGHT: "glossy_direct",
              Category.SCATTER: "volume_direct"}
    table = np.zeros((3, 3, len(Category)), np.int64)
    for branch, lobe in ((0, "glossy"), (1, "glossy"), (2, "transmission")):
        for cat in Category:
            table[branch, 0, cat] = _ROW[camera[cat]]
            arrives = cat in (Category.HIT, Category.ESCAPE)
            first = f"{lobe}_direct" if arrives else f"{lobe}_indirect"
            table[branch, 1, cat] = _ROW["volume_indirect" if cat == Category.SCATTER
                                         else first]
            table[branch, 2, cat] = _ROW["volume_indirect" if cat == Category.SCATTER
                                         else f"{lobe}_indirect"]
    return table


ROW = _row_table()


def rows_of(branch: np.ndarray, depth: np.ndarray, category: Category) -> np.ndarray:
    return ROW[branch.astype(np.int64), np.minimum(depth, 2), int(category)]


def lobe_colours(sp, beta: np.ndarray, seen: np.ndarray, table, fresnel) -> np.ndarray:
    """(3, K, 3): diffuse, glossy and transmission albedo at the camera's hits `seen`,
    times the rays' throughput: the albedo; the mirror, Phong and Fresnel-layer reflectance
    (Fresnel at the viewing angle, against air); what a clear surface lets through."""
    m = sp.material[seen]
    b = rows(beta, seen)
    ior = table.ior[m]
    eta = np.where(ior == PASS_THROUGH, 1.0, ior)
    cos = np.clip(dot(rows(sp.wo, seen), rows(sp.ns, seen)), 0.0, 1.0)
    F = np.where(eta == 1.0, 0.0, fresnel(cos, eta))[:, None]
    glossy = (rows(table.reflect, m) + rows(table.specular, m)
              + (rows(table.fresnel_reflect, m) + rows(table.transmit, m)) * F)
    return np.stack([b * rows(sp.albedo, seen), b * glossy,
                     b * rows(table.transmit, m) * (1.0 - F)])


def safe_divide_even_color(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a / b per channel as Cycles divides a Direct or Indirect pass by its Color: 0 where
    b is 0, then a channel whose b is 0 takes the mean of the others' quotients, so that a
    pass stays grey where its colour lacks a channel (the product with b is 0 there
    either way)."""
    a = np.asarray(a, np.float32)
    b = np.asarray(b, np.float32)
    zero = b == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(zero, 0.0, a / np.where(zero, 1.0, b)).astype(np.float32)
    known = (~zero).sum(axis=-1, keepdims=True)
    mean = q.sum(axis=-1, keepdims=True) / np.maximum(known, 1)
    return np.where(zero & (known > 0), mean, q).astype(np.float32)


def ambient_light(sp, table, world: np.ndarray) -> np.ndarray:
    """(K,3) the ambient term of core/reference/shading.py's `emitted`: the ambient colour
    (the albedo unless set) times the world's."""
    m = sp.material
    ambient = np.where(table.ambient_is_albedo[m][:, None], sp.albedo, rows(table.ambient, m))
    return ambient * world
