"""Cycles' data passes of the first hit: Mist, Object and Material Index, UV, and its
Ambient Occlusion pass.

What each holds, as Cycles writes it (intern/cycles/kernel/film/data_passes.h, checked
against Cycles' own renders in tests/addon/test_data_passes.py):

- Mist: per sample m = clamp((distance − start) / depth, 0, 1) ** falloff, the distance
  from the camera's position to the first hit (along the view axis for an orthographic
  camera); the pixel's value is 1 − mean over its samples of (1 − m) where the sample hit
  a surface, so the sky is 1 and a pixel half on the sky is halfway to 1.
- Object Index / Material Index: the pass index of the first hit of the pixel's first
  sample (Cycles writes them from sample 0 only: never averaged, so edges stay whole
  numbers); 0 on the sky.
- UV: the first hit's texture coordinates in the first two channels and 1 in the third
  where the surface has a UV map, averaged over the samples (the third is then the share
  of samples that hit a surface with one).
- AO: one occlusion ray per sample from the first hit within the World's AO distance
  (core/reference/occlusion.py): the share of the pixel's samples whose ray got out, in
  R, G and B; 0 on the sky. The only one of these passes that traces rays.

"First hit" is what the camera sees at depth 0, as for Depth and Normal: through surfaces
that bend nothing (Transparent BSDF, surfaces with only a volume) to what lies behind them.
Cycles instead blends a partly transparent surface's mist with what lies behind by its
alpha; Whitted writes the surface behind (docs/blender-mapping.md).

Each is kept only when the render asks for it (core.render's passes=["mist"], ["index"],
["uv"], ["ao"]): a render without them traces and stores nothing more.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.scene import MIST_FALLOFFS

DATA_PASSES = ("mist", "index", "uv", "ao")


@dataclass
class DataPassSetup:
    """What the first hits' data passes need from the scene; `hit_data` answers
    object_index(hits), has_uv(hits) and holds material_index (core/reference/hit_data.py);
    `unoccluded(p, ng, ns, object_id, keys)` traces the AO rays (core/reference/occlusion.py)."""
    kept: frozenset
    hit_data: object
    camera_position: np.ndarray
    camera_forward: np.ndarray
    orthographic: bool
    mist_start: float
    mist_inv_depth: float
    mist_falloff: float
    unoccluded: object = None

    @classmethod
    def of(cls, scene, kept, hit_data, unoccluded=None) -> "DataPassSetup":
        world, camera = scene.world, scene.camera
        depth = world.mist_depth
        return cls(frozenset(kept) & frozenset(DATA_PASSES), hit_data,
                   np.asarray(camera.position, np.float64),
                   np.asarray(camera.forward, np.float64),
                   camera.projection == "orthographic", world.mist_start,
                   1.0 / depth if depth > 0 else 0.0, MIST_FALLOFFS[world.mist_falloff],
                   unoccluded)

    def mist(self, p: np.ndarray) -> np.ndarray:
        """(K,) Cycles' mist of points p (before the pixel's 1 − mean)."""
        rel = p - self.camera_position
        distance = np.abs(rel @ self.camera_forward) if self.orthographic else \
            np.sqrt(np.einsum("ij,ij->i", rel, rel))
        return mist_ramp(distance, self.mist_start, self.mist_inv_depth, self.mist_falloff)


def mist_ramp(distance, start: float, inv_depth: float, falloff: float) -> np.ndarray:
    ramp = np.clip((np.asarray(distance, np.float64) - start) * inv_depth, 0.0, 1.0)
    return ramp if falloff == 1.0 else ramp ** falloff


class DataSampleBuffers:
    """Per camera sample: 1 − mist of its first hit (0 on the sky), the pass indices, the
    uv and its has-a-map flag; only the kept ones are allocated."""

    def __init__(self, n: int, setup: DataPassSetup):
        self.setup = setup
        kept = setup.kept
        self.clear = np.zeros(n) if "mist" in kept else None
        self.object_index = np.zeros(n, np.float32) if "index" in kept else None
        self.material_index = np.zeros(n, np.float32) if "index" in kept else None
        self.uv = np.zeros((n, 3)) if "uv" in kept else None
        self.ao = np.zeros(n) if "ao" in kept else None

    def record(self, seen: np.ndarray, rays, sp, hits) -> None:
        """The first hits `seen` (rows of rays, sp and hits) of samples rays.sample[seen]."""
        s = rays.sample[seen]
        setup = self.setup
        if self.ao is not None:
            self.ao[s] = setup.unoccluded(sp.p[seen], sp.ng[seen], sp.ns[seen],
                                          sp.object_id[seen], rays.key[seen])
        if self.clear is not None:
            self.clear[s] = 1.0 - setup.mist(sp.p[seen])
        if self.object_index is not None or self.uv is not None:
            hits = hits.take(seen)
        if self.object_index is not None:
            self.object_index[s] = setup.hit_data.object_index(hits)
            self.material_index[s] = setup.hit_data.material_index[sp.material[seen]]
        if self.uv is not None:
            self.uv[s, :2] = sp.uv[seen] if sp.uv is not None else 0.0
            self.uv[s, 2] = setup.hit_data.has_uv(hits)
            self.uv[s, :2] *= self.uv[s, 2:3]      # no map: Cycles writes (0, 0, 0)

    def means(self, k: int, spp: int) -> dict:
        """Each pixel's values over its `spp` consecutive samples."""
        out = {}
        if self.clear is not None:
            out["mist"] = 1.0 - self.clear.reshape(k, spp).mean(axis=1)
        if self.object_index is not None:
            out["object_index"] = self.object_index.reshape(k, spp)[:, 0]
            out["material_index"] = self.material_index.reshape(k, spp)[:, 0]
        if self.uv is not None:
            out["uv"] = self.uv.reshape(k, spp, 3).mean(axis=1)
        if self.ao is not None:
            out["ao"] = self.ao.reshape(k, spp).mean(axis=1)
        return out
