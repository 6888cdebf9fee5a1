"""The work items of the wavefront: ray kinds, branches of the ray tree, and the batches.

Every module that counts, files or splits rays by kind or branch imports these names
(film, samples, stats, render, the add-on's passes) instead of positional tuples.
Batch names follow Mitsuba: `beta` is a ray's throughput, `L` the radiance per sample.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..arrays import rows
from .media import Media


class _Labelled:
    @property
    def label(self) -> str:
        """The lower-case name that stats, passes and reports use."""
        return self.name.lower()


class RayKind(_Labelled, IntEnum):
    """What a ray is for; `stats["rays"]` counts each kind under its label."""
    CAMERA = 0
    REFLECTION = 1
    REFRACTION = 2
    SHADOW = 3
    GLOSSY = 4      # rough reflection or refraction: one of a lobe's stratified rays


class Branch(_Labelled, IntEnum):
    """How the camera ray's tree split: the image is the sum of the three branch passes."""
    DIRECT = 0
    REFLECTION = 1
    REFRACTION = 2


RAY_KINDS = tuple(k.label for k in RayKind)
TRACED_KINDS = tuple(k for k in RayKind if k != RayKind.SHADOW)
BRANCHES = tuple(b.label for b in Branch)


@dataclass
class RayBatch:
    """Rays to intersect: camera rays, or the reflection and refraction rays of a bounce."""
    o: np.ndarray        # (N,3) origins
    d: np.ndarray        # (N,3) unit directions
    tmax: np.ndarray     # (N,) far end
    beta: np.ndarray     # (N,3) throughput from the camera
    sample: np.ndarray   # (N,) which sample of the chunk the ray adds to
    key: np.ndarray      # (N,) uint64 global sample key, for random numbers
    depth: np.ndarray    # (N,) bounces so far; crossing an index-matched interface is free
    branch: np.ndarray   # (N,) Branch the ray's radiance belongs to
    kind: np.ndarray     # (N,) RayKind of the ray itself
    media: Media         # the dielectrics each ray is inside (core/wavefront/media.py)

    def __len__(self) -> int:
        return len(self.o)

    def take(self, idx) -> "RayBatch":
        return RayBatch(rows(self.o, idx), rows(self.d, idx), rows(self.tmax, idx),
                        rows(self.beta, idx), rows(self.sample, idx), rows(self.key, idx),
                        rows(self.depth, idx), rows(self.branch, idx), rows(self.kind, idx),
                        self.media.take(idx))

    @staticmethod
    def concat(batches: list) -> "RayBatch":
        fields = ("o", "d", "tmax", "beta", "sample", "key", "depth", "branch", "kind")
        arrays = (np.concatenate([getattr(b, f) for b in batches]) for f in fields)
        return RayBatch(*arrays, Media.concat([b.media for b in batches]))


@dataclass
class ShadowBatch:
    """Shadow rays that direct lighting asks for, each with the radiance it adds if the
    light is visible (pbrt-v4's shadow-ray work item): shading pushes these, the shadow
    stage resolves them, the film adds what got through."""
    o: np.ndarray        # (S,3) origins, offset off the surface
    d: np.ndarray        # (S,3) unit directions towards the light sample
    tmax: np.ndarray     # (S,) where the ray stops, short of the light
    L: np.ndarray        # (S,3) radiance added at the camera (throughput included)
    sample: np.ndarray   # (S,) the camera sample it adds to
    branch: np.ndarray   # (S,) Branch it adds to
    # (S, media.DEPTH) the media stack each ray starts in, where the scene has volumes
    # (core/wavefront/volume.py); None: every ray starts in air and no medium attenuates.
    stack: np.ndarray | None = None
    # (S,3) the share of L that highlights (Phong, GGX) reflect, per channel, where light
    # passes are kept (core/wavefront/light_passes.py); None otherwise.
    glossy: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.o)

    def arrays(self) -> tuple:
        return self.o, self.d, self.tmax, self.L, self.sample, self.branch

    def optional(self) -> dict:
        return {name: getattr(self, name) for name in ("stack", "glossy")
                if getattr(self, name) is not None}

    def take(self, idx) -> "ShadowBatch":
        return ShadowBatch(*(rows(a, idx) for a in self.arrays()),
                           **{k: rows(a, idx) for k, a in self.optional().items()})

    @staticmethod
    def concat(batches: list) -> "ShadowBatch":
        if len(batches) == 1:
            return batches[0]
        base = (np.concatenate(parts) for parts in zip(*(b.arrays() for b in batches)))
        extra = {k: np.concatenate([b.optional()[k] for b in batches])
                 for k in batches[0].optional()}
        return ShadowBatch(*base, **extra)


def child_branch(parent: np.ndarray, kind: Branch) -> np.ndarray:
    """Camera rays' children start a branch; deeper rays stay in their parent's."""
    return np.where(parent == Branch.DIRECT, int(kind), parent).astype(np.int8)
