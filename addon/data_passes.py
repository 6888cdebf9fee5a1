"""Data passes beyond Depth and Normal: Position (the core's "position" pass), Cycles'
Mist, Object Index, Material Index, UV and AO (the core's "mist", "index", "uv" and "ao"
passes, core/wavefront/data_passes.py), and those Whitted derives from what the film already
keeps: Vector, and the denoising data that Blender's Denoise node reads (Cycles writes them
under View Layer → Passes → Data → Denoising Data).

- Position: the first hit's world position, averaged over the pixel's samples, 0 on sky;
- Mist: Cycles' mist of the first hit from the World's Mist Pass settings, 1 on the sky;
- Object Index / Material Index: the pass index of the pixel's first sample's first hit;
- UV: the first hit's render UV map in U and V, A 1 where it has one (averaged);
- AO: the share of samples whose occlusion ray from the first hit gets out within the
  World's AO distance (one ray per sample);
- Vector: 0 everywhere. With Motion Blur on this is what Cycles 4.5 writes too (measured:
  its Vector pass of a moving sphere is 0 then); with Motion Blur off Cycles writes the
  motion towards the neighbouring frames, which Whitted does not compute: reported when
  something is animated (vector_warnings);
- Denoising Normal: the Normal pass (world space, the first hit's shading normal);
- Denoising Albedo: Diffuse + Glossy + Transmission Color of the first hit, clipped to
  [0, 1] (Cycles follows perfect mirrors to the next surface's albedo; Whitted stops at
  the first hit);
- Denoising Depth: the Depth pass.
They need the core's depth, normal and light passes, which are then kept.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .export.camera import _animated

# name, channels, chan_id, kind (as Cycles registers them)
VECTOR = ("Vector", 4, "XYZW", "VECTOR")
POSITION = ("Position", 3, "XYZ", "VECTOR")
DENOISING = (("Denoising Normal", 3, "XYZ", "VECTOR"), ("Denoising Albedo", 3, "RGB", "COLOR"),
             ("Denoising Depth", 1, "Z", "VALUE"))


@dataclass(frozen=True)
class FirstHitPass:
    """One of Cycles' first-hit data passes: its view-layer switch, the core pass that
    holds it and the key of its array there, and its name in Blender 4 and 5 (which
    renamed IndexOB and IndexMA)."""
    switch: str
    core: str
    key: str
    blender_4: str
    blender_5: str
    channels: int
    chan_id: str
    kind: str
    panel: str

    def name(self, version) -> str:
        return self.blender_5 if tuple(version) >= (5, 0, 0) else self.blender_4

    def is_on(self, view_layer) -> bool:
        return bool(getattr(view_layer, self.switch, False))


FIRST_HIT_PASSES = (
    FirstHitPass("use_pass_mist", "mist", "mist", "Mist", "Mist", 1, "Z", "VALUE",
                 "View Layer → Passes → Data → Mist"),
    FirstHitPass("use_pass_object_index", "index", "object_index", "IndexOB", "Object Index",
                 1, "X", "VALUE", "View Layer → Passes → Data → Indexes → Object Index"),
    FirstHitPass("use_pass_material_index", "index", "material_index", "IndexMA",
                 "Material Index", 1, "X", "VALUE",
                 "View Layer → Passes → Data → Indexes → Material Index"),
    FirstHitPass("use_pass_uv", "uv", "uv", "UV", "UV", 3, "UVA", "VECTOR",
                 "View Layer → Passes → Data → UV"),
    FirstHitPass("use_pass_ambient_occlusion", "ao", "ao", "AO", "Ambient Occlusion", 3,
                 "RGB", "COLOR", "View Layer → Passes → Light → Other → Ambient Occlusion"),
)


def _version() -> tuple:
    import bpy          # only where Blender runs (this module is imported without it too)
    return tuple(bpy.app.version)


def first_hit_by_name(name: str) -> FirstHitPass | None:
    """The first-hit pass a Render Layers socket of this name shows (either Blender's)."""
    return next((p for p in FIRST_HIT_PASSES if name in (p.blender_4, p.blender_5)), None)


def wanted_first_hit(view_layer) -> list[FirstHitPass]:
    return [p for p in FIRST_HIT_PASSES if p.is_on(view_layer)]


def wants_vector(view_layer) -> bool:
    return bool(getattr(view_layer, "use_pass_vector", False))


def vector_warnings(scene, view_layer) -> list[str]:
    """The Vector pass is 0: say so where Cycles' would not be (module docstring)."""
    if not wants_vector(view_layer) or scene.render.use_motion_blur:
        return []
    moving = [o.name for o in scene.objects if _animated(o)]
    if not moving:
        return []
    return [f"view layer {view_layer.name!r}: the Vector pass is 0: motion vectors are not "
            f"computed ({moving[0]!r} is animated; Cycles writes them with Motion Blur off)"]


def wants_position(view_layer) -> bool:
    return bool(getattr(view_layer, "use_pass_position", False))


def wants_denoising(view_layer) -> bool:
    cycles = getattr(view_layer, "cycles", None)
    return bool(getattr(cycles, "denoising_store_passes", False))


def registered(view_layer) -> list[tuple]:
    """The data passes this view layer asks for, as (name, channels, chan_id, kind)."""
    return ([VECTOR] if wants_vector(view_layer) else []) + (
        [POSITION] if wants_position(view_layer) else []) + (
        list(DENOISING) if wants_denoising(view_layer) else []) + [
        (p.name(_version()), p.channels, p.chan_id, p.kind)
        for p in wanted_first_hit(view_layer)]


def core_passes(view_layer) -> list[str]:
    """The core passes they are made from."""
    return (["position"] if wants_position(view_layer) else []) + (
        ["depth", "normal", "light"] if wants_denoising(view_layer) else []) + list(
        dict.fromkeys(p.core for p in wanted_first_hit(view_layer)))


def blender_arrays(passes: dict, view_layer) -> dict:
    """The data passes' arrays (views or small arrays where possible)."""
    named = {}
    shape = passes["samples"].shape
    if wants_position(view_layer) and "position" in passes:
        named["Position"] = passes["position"]
    for p in wanted_first_hit(view_layer):
        if p.key in passes:
            named[p.name(_version())] = passes[p.key]
    if wants_vector(view_layer):
        named["Vector"] = np.broadcast_to(np.zeros(4, np.float32), shape + (4,))
    if wants_denoising(view_layer) and "diffuse_color" in passes:
        named["Denoising Normal"] = passes["normal"]
        named["Denoising Depth"] = passes["depth"]
        named["Denoising Albedo"] = np.clip(passes["diffuse_color"] + passes["glossy_color"]
                                            + passes["transmission_color"], 0.0, 1.0)
    return named
