"""Homogeneous media along ray segments: which medium a ray is in, how long its segment
through it is, what the segment lets through (Beer–Lambert) and what it emits.

A ray's medium is the volume of the innermost material on its media stack
(core/wavefront/media.py), or the World's volume when the stack is empty; a glass without a
volume is a clear medium. The World's medium is bounded by the scene: every segment is
clipped to the box around the geometry, the camera and the lights, so a ray that escapes
crosses a finite length of fog, and a sun's shadow ray too.

Both back ends use these functions on whole batches (the arithmetic is a few array
operations per ray); shadow rays through media are traced by each back end's own
transmittance (core/reference/accel.py, core/kernels/trace.py), with these tables.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.instances import prototypes
from ..scene.lights import SunLight
from .media import EMPTY

BOX_PAD = 1e-6      # relative: the box must not clip the media surfaces that lie on it


@dataclass
class Segments:
    """The rays of a batch that cross a medium: their indices, the part [a, b] of each
    segment inside the scene's box, and the medium."""
    rays: np.ndarray
    a: np.ndarray
    b: np.ndarray
    medium: np.ndarray

    def pieces(self, size: int):
        """Consecutive parts of at most `size` segments (bounding the shadow rays that
        in-scattering makes from one part: size × volume_steps)."""
        for s in range(0, len(self.rays), size):
            part = slice(s, s + size)
            yield Segments(self.rays[part], self.a[part], self.b[part], self.medium[part])


class MediumTable:
    """Each material's volume as rows (M, 3), then the World's at row M (`world`)."""

    def __init__(self, scene):
        volumes = [m.volume if np.any(m.transmit > 0) else None for m in scene.materials]
        volumes.append(scene.world.volume)
        rows = lambda f: np.array([np.zeros(3) if v is None else f(v) for v in volumes])
        self.sigma_a = rows(lambda v: v.absorption)
        self.sigma_s = rows(lambda v: v.scattering)
        self.sigma_t = self.sigma_a + self.sigma_s
        self.emission = rows(lambda v: v.emission)
        self.g = np.array([0.0 if v is None else v.anisotropy for v in volumes])
        self.world = len(scene.materials)
        self.active = bool(np.any(self.sigma_t > 0) or np.any(self.emission > 0))
        self.scatters = bool(np.any(self.sigma_s > 0))
        self.emits = bool(np.any(self.emission > 0))
        self.box = scene_box(scene) if self.active else np.zeros((2, 3))

    def medium_of(self, stack: np.ndarray) -> np.ndarray:
        """The medium of each ray: its innermost material, or the World's."""
        depth = (stack != EMPTY).sum(axis=1)
        top = stack[np.arange(len(stack)), np.maximum(depth - 1, 0)]
        return np.where(depth > 0, top, self.world).astype(np.int64)

    def lengths(self, o, d, t_end) -> tuple[np.ndarray, np.ndarray]:
        """Where each segment o + [0, t_end]·d enters and leaves the scene's box."""
        return box_interval(o, d, t_end, self.box)


def scene_box(scene) -> np.ndarray:
    """(2, 3) lower and upper corners around the meshes, spheres, camera and lamps
    (planes are unbounded and add their point only), padded a little."""
    points = []
    hidden = prototypes(scene)
    points += [m.vertices for i, m in enumerate(scene.meshes) if i not in hidden]
    for j, matrices, *_ in scene.instances.groups():     # each instance's box corners
        v = scene.meshes[j].vertices
        lo, hi = v.min(axis=0), v.max(axis=0)
        corners = np.array([[(lo, hi)[(k >> a) & 1][a] for a in range(3)] for k in range(8)])
        points.append((np.einsum("kij,cj->kci", matrices[:, :3, :3], corners)
                       + matrices[:, None, :3, 3]).reshape(-1, 3))
    points += [np.array([s.center - s.radius, s.center + s.radius]) for s in scene.spheres]
    points += [np.asarray(p.point).reshape(1, 3) for p in scene.planes]
    if scene.camera is not None:
        points.append(np.asarray(scene.camera.position).reshape(1, 3))
    points += [np.asarray(light.position).reshape(1, 3) for light in scene.lights
               if not isinstance(light, SunLight)]
    every = np.concatenate([np.asarray(p, np.float64).reshape(-1, 3) for p in points])
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = BOX_PAD * max(float(np.max(hi - lo)), 1.0)
    return np.array([lo - pad, hi + pad])


def box_interval(o, d, t_end, box) -> tuple[np.ndarray, np.ndarray]:
    """(a, b): the part of [0, t_end] inside the box for each ray (a = b when none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        t0 = (box[0] - o) * inv
        t1 = (box[1] - o) * inv
    near = np.nan_to_num(np.minimum(t0, t1), nan=-np.inf)
    far = np.nan_to_num(np.maximum(t0, t1), nan=np.inf)
    a = np.maximum(near.max(axis=1), 0.0)
    b = np.minimum(far.min(axis=1), t_end)
    return a, np.maximum(b, a)


def transmittance(sigma_t: np.ndarray, length: np.ndarray) -> np.ndarray:
    """Beer–Lambert, exp(−σt·d) per channel (length finite: box_interval clips it)."""
    return np.exp(-sigma_t * length[:, None])


def emitted_along(emission, sigma_t, length) -> np.ndarray:
    """∫₀ᵈ e·exp(−σt s) ds = e·(1 − exp(−σt d))/σt, or e·d where σt = 0."""
    d = length[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(sigma_t > 0, -np.expm1(-sigma_t * d) / sigma_t, d)
    return emission * share


def henyey_greenstein(cos_theta: np.ndarray, g: np.ndarray) -> np.ndarray:
    """The phase function per steradian; cos_theta between the light's travel and the
    scattered ray's (forward scattering for g > 0)."""
    denom = 1.0 + g * g - 2.0 * g * cos_theta
    return (1.0 - g * g) / (4.0 * np.pi * denom * np.sqrt(denom))
