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

The first hits are what the camera sees at depth 0: its own hit, and through surfaces that
bend nothing (a Transparent BSDF, a surface with only a volume) what lies behind them. As
in Cycles, Mist and AO add each one's share, throughput × alpha (alpha: 1 − the part of
the surface that is such a see-through crossing, core/reference/hit_data.py), and the
indices and UV are those of the first one at least ALPHA_THRESHOLD opaque.

Each is kept only when the render asks for it (core.render's passes=["mist"], ["index"],
["uv"], ["ao"]): a render without them traces and stores nothing more.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.scene import MIST_FALLOFFS

DATA_PASSES = ("mist", "index", "uv", "ao")
# Cycles' pass_alpha_threshold (the view layer's Alpha Threshold, 0.5 by default): the
# indices and uv are those of the first surface at least this opaque
ALPHA_THRESHOLD = 0.5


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
    """Per camera sample: Σ throughput·alpha·(1 − mist) over its first hits (0 on the sky),
    likewise the AO rays that got out, and the pass indices, uv and has-a-map flag of its
    first hit opaque enough (alpha ≥ ALPHA_THRESHOLD); only the kept ones are allocated."""

    def __init__(self, n: int, setup: DataPassSetup):
        self.setup = setup
        kept = setup.kept
        self.clear = np.zeros(n) if "mist" in kept else None
        self.object_index = np.zeros(n, np.float32) if "index" in kept else None
        self.material_index = np.zeros(n, np.float32) if "index" in kept else None
        self.uv = np.zeros((n, 3)) if "uv" in kept else None
        self.ao = np.zeros(n) if "ao" in kept else None
        written = "index" in kept or "uv" in kept
        self.written = np.zeros(n, bool) if written else None   # the indices and uv are

    def record(self, seen: np.ndarray, rays, sp, hits) -> None:
        """The first hits `seen` (rows of rays, sp and hits) of samples rays.sample[seen]:
        the camera's own hit, or one behind surfaces that bend nothing (a Transparent BSDF,
        a surface with only a volume), whose throughput the ray carries."""
        s = rays.sample[seen]
        setup = self.setup
        alpha = setup.hit_data.material_alpha[sp.material[seen]]
        weight = rays.beta[seen].mean(axis=1) * alpha       # Cycles' average(throughput·α)
        if self.ao is not None:
            lit = np.flatnonzero(weight > 0)
            got_out = setup.unoccluded(*(a[seen][lit] for a in (sp.p, sp.ng, sp.ns,
                                                               sp.object_id, rays.key)))
            self.ao += np.bincount(s[lit], weight[lit] * got_out, minlength=len(self.ao))
        if self.clear is not None:
            # bincount, not np.add.at (10x slower): a sample may come twice in a batch
            self.clear += np.bincount(s, weight * (1.0 - setup.mist(sp.p[seen])),
                                      minlength=len(self.clear))
        if self.written is not None:
            self._first_opaque(seen[(alpha >= ALPHA_THRESHOLD) & ~self.written[s]], rays,
                               sp, hits)

    def _first_opaque(self, seen, rays, sp, hits) -> None:
        """Cycles writes these once, at the first surface with alpha ≥ ALPHA_THRESHOLD."""
        s = rays.sample[seen]
        hits = hits.take(seen)
        setup = self.setup
        self.written[s] = True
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
