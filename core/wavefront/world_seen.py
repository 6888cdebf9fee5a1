"""Which escaped rays see the world: Cycles' world Ray Visibility (camera, glossy,
transmission). A ray at depth 0 (the camera's, or one that crossed only index-matched
surfaces) obeys the camera switch, a mirror or rough reflection ray the glossy one, a
refraction ray the transmission one."""
from __future__ import annotations

import numpy as np

from .rays import RayKind


def world_visible(world, rays) -> np.ndarray | bool:
    """True where the ray may see the world (a plain True when every switch is on)."""
    if world.all_visible:
        return True
    by_kind = np.zeros(len(RayKind), bool)
    by_kind[RayKind.CAMERA] = world.visible_camera
    by_kind[RayKind.REFLECTION] = by_kind[RayKind.GLOSSY] = world.visible_glossy
    by_kind[RayKind.REFRACTION] = world.visible_transmission
    return np.where(rays.depth == 0, world.visible_camera, by_kind[rays.kind])
