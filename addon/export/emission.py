"""Emissive materials as lights: what the render report says about them.

The core makes one mesh light of every triangle whose material emits (core/scene/emitters.py),
so the exporter only has to hand over each material's emission colour × strength, which
material.py does. Here: the report lines for scenes that nothing lights, and for emission
that cannot light (textured emission is taken at its constant colour).
"""
from __future__ import annotations

import numpy as np

from ...core.scene.emitters import emissive_triangles
from .report import ExportReport


def report_lighting(scene, report: ExportReport) -> None:
    """Say when neither a light, an emissive mesh nor the world lights the scene; and release the
    lines held until the export knew whether something does ("lit": highlights)."""
    mesh_light = emissive_triangles(scene)
    world = scene.world
    world_lights = world.lighting == "light" and world.visible_diffuse and (
        np.any(world.color > 0) if world.texture is None else world.texture.strength > 0)
    if not scene.lights and mesh_light is None and not world_lights:
        report.warn("scene", "no lights and no emissive meshes: nothing lights the scene, "
                    "only the world and emission are seen")
    lit = mesh_light is not None or any(not light.is_black for light in scene.lights)
    report.release("lit", lit)
