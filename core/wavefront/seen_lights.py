"""Lights seen by rays: the shapes of area lights and of point and spot lights with a radius,
as camera, reflection and refraction rays meet them (the NumPy reference of the stage;
core/kernels/seen.py is the compiled one).

Measured with the bpy wheel's Cycles 4.5 (docs/blender-mapping.md): a new light object is
invisible to camera rays and visible to glossy and transmission rays; an area light shows
its one-sided radiance P/(π·area) on its front only, a point light of radius r a disk of
radiance P/(4π²r²) from any side, a spot the same masked by its cone. A light counts where
it lies nearer than the geometry the ray hits; lights do not hide each other. Behind a
Transparent BSDF (an IOR-1 crossing, depth still 0) Cycles' camera switch decides.
"""
from __future__ import annotations

import math

import numpy as np

from ..scene.lights import AreaLight, PointLight, SpotLight
from .rays import RayKind

# Which visibility switch each ray kind obeys (Blender's object Ray Visibility). A rough
# lobe's rays (RayKind.GLOSSY) see no light: their surfaces show lights through the
# highlight that direct light adds, which seen lights would count a second time.
SWITCH = {RayKind.CAMERA: "visible_camera", RayKind.REFLECTION: "visible_glossy",
          RayKind.REFRACTION: "visible_transmission"}


def has_shape(light) -> bool:
    return isinstance(light, AreaLight) or (isinstance(light, PointLight) and light.radius > 0)


def seen_by_some_ray(light, reflection: bool, refraction: bool) -> bool:
    """Whether any ray the plan traces can see the light (camera rays always exist)."""
    if not has_shape(light):
        return False
    return (light.visible_camera or (reflection and light.visible_glossy)
            or (refraction and light.visible_transmission))


def radiance(light) -> np.ndarray:
    """The radiance of the light's visible shape, before a spot's cone."""
    if isinstance(light, AreaLight):
        return light.power / (math.pi * light.area) * light.color
    return light.power / (4.0 * math.pi ** 2 * light.radius ** 2) * light.color


def _area_t(light: AreaLight, o, d) -> np.ndarray:
    """Distance to the light's front face along each ray, inf where the ray misses it."""
    facing = d @ light.direction
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((light.position - o) @ light.direction) / facing
    q = o + np.where(np.isfinite(t), t, 0.0)[:, None] * d - light.position
    x = 2.0 * (q @ light.axis_u) / light.size_x
    y = 2.0 * (q @ light.axis_v) / light.size_y
    if light.shape in ("DISK", "ELLIPSE"):
        inside = x * x + y * y <= 1.0
    else:
        inside = (np.abs(x) <= 1.0) & (np.abs(y) <= 1.0)
    return np.where((facing < 0) & (t > 0) & inside, t, np.inf)


def _sphere_t(light: PointLight, o, d) -> np.ndarray:
    oc = o - light.position
    b = np.einsum("ij,ij->i", oc, d)
    c = np.einsum("ij,ij->i", oc, oc) - light.radius ** 2
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    near, far = -b - root, -b + root
    t = np.where(near > 0, near, far)
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def light_t(light, o, d) -> tuple[np.ndarray, np.ndarray]:
    """(distance, radiance scale) of each ray's meeting with the light's shape."""
    if isinstance(light, AreaLight):
        t = _area_t(light, o, d)
        return t, np.ones(len(o))
    t = _sphere_t(light, o, d)
    cone = light.attenuation(-d) if isinstance(light, SpotLight) else np.ones(len(o))
    return t, cone


def visibility_kind(rays) -> np.ndarray:
    """The switch each ray obeys: a ray still at depth 0 has crossed only index-matched
    (Transparent) surfaces, which keep a camera ray a camera ray in Cycles."""
    return np.where(rays.depth == 0, int(RayKind.CAMERA), rays.kind)


def seen_radiance(lights, seen, rays, hit_t) -> np.ndarray:
    """Radiance (N,3) that each ray picks up from lights it sees before hit_t."""
    out = np.zeros((len(rays), 3))
    kinds = visibility_kind(rays)
    for li in seen:
        light = lights[li]
        sees = np.zeros(len(rays), bool)
        for kind, switch in SWITCH.items():
            if getattr(light, switch):
                sees |= kinds == kind
        at = np.flatnonzero(sees)
        if not len(at):
            continue
        t, scale = light_t(light, rays.o[at], rays.d[at])
        near = (t < hit_t[at]) & (t < rays.tmax[at])
        out[at[near]] += scale[near, None] * radiance(light)
    return out
