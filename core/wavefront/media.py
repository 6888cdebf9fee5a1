"""Which medium each ray travels in: a small stack of dielectric materials per ray.

A ray that meets a transmissive surface leaves that material if the material is on its
stack, and enters it otherwise; so nesting (a glass sphere in water, water in a glass)
refracts every interface with η = n_beyond / n_here of the media actually on either side,
and the winding of the mesh (which a flipped or mixed-up mesh gets wrong) does not decide
anything. Air (IOR 1) lies below every stack. Camera rays start with the stack of the
media that hold the camera, found once per render by counting surface crossings.
"""
from __future__ import annotations

import numpy as np

DEPTH = 4          # media nested deeper than this are not told apart (the outer ones drop)
EMPTY = -1
AIR_IOR = 1.0


class Media:
    """Stacks of material ids, (N, DEPTH), the innermost medium last; EMPTY pads."""

    def __init__(self, stack: np.ndarray):
        self.stack = stack

    @classmethod
    def holding(cls, n: int, materials=()) -> "Media":
        stack = np.full((n, DEPTH), EMPTY, dtype=np.int32)
        for k, m in enumerate(list(materials)[-DEPTH:]):
            stack[:, k] = m
        return cls(stack)

    def __len__(self) -> int:
        return len(self.stack)

    def take(self, idx) -> "Media":
        return Media(self.stack[idx])

    @staticmethod
    def concat(parts: list) -> "Media":
        return Media(np.concatenate([p.stack for p in parts]))

    def depth(self) -> np.ndarray:
        return (self.stack != EMPTY).sum(axis=1)

    def top_ior(self, ior_of: np.ndarray) -> np.ndarray:
        depth = self.depth()
        top = self.stack[np.arange(len(self)), np.maximum(depth - 1, 0)]
        return np.where(depth > 0, ior_of[np.maximum(top, 0)], AIR_IOR)

    def holds(self, material: np.ndarray) -> np.ndarray:
        return (self.stack == material[:, None]).any(axis=1)

    def crossing(self, material: np.ndarray, ior_of: np.ndarray):
        """Crossing a surface of `material`: (n here, n beyond, the stacks beyond it)."""
        leaving = self.holds(material)
        beyond = Media(np.where(leaving[:, None], self._without(material),
                                self._with(material)))
        n_here = np.where(leaving, ior_of[material], self.top_ior(ior_of))
        return n_here, beyond.top_ior(ior_of), beyond

    def _with(self, material: np.ndarray) -> np.ndarray:
        stack = self.stack.copy()
        depth = self.depth()
        full = depth >= DEPTH
        stack[full, :-1] = stack[full, 1:]            # the outermost medium drops off
        stack[np.arange(len(stack)), np.minimum(depth, DEPTH - 1)] = material
        return stack

    def _without(self, material: np.ndarray) -> np.ndarray:
        """Remove the innermost occurrence of `material`, closing the gap."""
        hit = self.stack == material[:, None]
        last = np.where(hit.any(axis=1), DEPTH - 1 - np.argmax(hit[:, ::-1], axis=1), DEPTH)
        stack = self.stack.copy()
        for k in range(DEPTH - 1):
            shift = k >= last
            stack[shift, k] = self.stack[shift, k + 1]
        stack[last <= DEPTH - 1, DEPTH - 1] = EMPTY
        return stack


def shadow_filter(transmit: np.ndarray, ior: np.ndarray, mode: str):
    """What clear materials let through shadow rays, for geometry.transmittance.

    Clear IOR-1 materials always tint shadows (nothing bends there): a colour table. Other
    clear ones block them ("opaque", Whitted 1980), or ("filtered", as POV-Ray does) pass
    their transmission colour times 1 − F at each crossing, unbent (no caustics): a
    ShadowFilter, which follows each ray's media so that an index-matched interface
    reflects nothing.
    """
    clear = transmit.max(axis=1) > 0
    if mode == "opaque":
        return np.where((clear & (ior == 1.0))[:, None], transmit, 0.0)
    return lambda n: ShadowFilter(n, np.where(clear[:, None], transmit, 0.0), ior, clear)


class ShadowFilter:
    """The media of a batch of shadow rays (starting in air) and what each crossing lets
    through."""

    def __init__(self, n: int, colour: np.ndarray, ior: np.ndarray, clear: np.ndarray):
        self.media = Media.holding(n)
        self.colour, self.ior, self.clear = colour, ior, clear

    def through(self, rays: np.ndarray, material: np.ndarray, cos: np.ndarray) -> np.ndarray:
        from ..optics import fresnel_dielectric
        share = self.colour[material].copy()
        glass = np.flatnonzero(self.clear[material])
        if len(glass):
            at = rays[glass]
            n_here, n_beyond, beyond = self.media.take(at).crossing(material[glass], self.ior)
            self.media.stack[at] = beyond.stack
            eta = n_beyond / n_here
            # Seen from the denser side: a straight ray finds no total internal reflection.
            F = fresnel_dielectric(np.abs(cos[glass]), np.maximum(eta, 1.0 / eta))
            share[glass] *= (1.0 - F)[:, None]
        return share


def media_holding(point: np.ndarray, geometry, transmissive: np.ndarray,
                  max_crossings: int = 256) -> list:
    """Transmissive materials whose closed surfaces hold `point`, outermost first.

    Walks one ray from the point to infinity and counts the crossings of each material:
    an odd count means the point is inside. The direction is skewed off the axes so the
    ray does not run along the edges of axis-aligned meshes.
    """
    from .spawn import leaving_side
    d = np.array([[0.5773, 0.5774, 0.5775]])
    d /= np.linalg.norm(d)
    o = np.asarray(point, dtype=np.float64).reshape(1, 3)
    crossings: list = []
    for _ in range(max_crossings):
        hits = geometry.intersect(o, d, np.array([np.inf]))
        if not hits.found[0]:
            break
        surf = geometry.surface(hits, o, d)
        crossings.append(int(surf.material[0]))
        o = geometry.spawn(surf.p, leaving_side(surf.ng, d), surf.object_id)
    inside = [m for m in dict.fromkeys(crossings)
              if transmissive[m] and crossings.count(m) % 2 == 1]
    # The farthest crossing belongs to the outermost medium.
    last_seen = {m: i for i, m in enumerate(crossings)}
    return sorted(inside, key=lambda m: -last_seen[m])
