"""Per-sample buffers of one traced batch of camera samples, and their reduction to pixels.

Radiance is kept per *branch* of the ray tree: what the camera ray's own hit gathered
(direct), and what arrived through a reflection or a refraction ray spawned there. The
three always sum to the image, and are the "Whitted Direct/Reflection/Refraction" passes.
Every ray traced for a sample is counted too (the "Whitted Rays" pass). Where Cycles'
light passes are asked for (`keep_light_passes`), each stage's additions are also filed by
category into rows of their own (core/wavefront/light_passes.py), and the camera's hits
leave their lobes' colours.
"""
from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from .data_passes import DataSampleBuffers
from .error import stratum_contrasts
from .film import MISS_DEPTH, ChunkPixels
from .light_passes import COLOUR_PASSES, RAW_PASSES, Category, lobe_colours, rows_of
from .rays import BRANCHES

NO_OBJECT = -1


class SampleBuffers:
    def __init__(self, n: int):
        self.n = n
        self.L = np.zeros((len(BRANCHES) * n, 3))    # radiance, branch-major
        self.hit = np.zeros(n)
        self.depth = np.full(n, MISS_DEPTH)
        self.normal = np.zeros((n, 3))
        self.identity = np.full(n, NO_OBJECT, dtype=np.int64)   # what the camera ray saw
        self.rays = np.zeros(n)
        self.lights = None      # (len(RAW_PASSES)·n, 3) where light passes are kept
        self.colours = None     # (len(COLOUR_PASSES), n, 3) likewise
        self.position = None    # (n, 3) the first hit's position, where kept
        self.data = None        # Mist, Object / Material Index, UV (core/wavefront/data_passes.py)

    def keep_data(self, setup) -> None:
        self.data = DataSampleBuffers(self.n, setup)

    def record_data(self, seen: np.ndarray, rays, sp, hits) -> None:
        if self.data is not None:
            self.data.record(seen, rays, sp, hits)
            if self.data.ao is not None:         # one AO ray per first hit
                self.count(rays.sample[seen])

    def keep_position(self) -> None:
        self.position = np.zeros((self.n, 3))

    def record_position(self, seen: np.ndarray, sample: np.ndarray, sp) -> None:
        if self.position is not None:
            self.position[sample[seen]] = sp.p[seen]

    def keep_light_passes(self) -> None:
        self.lights = np.zeros((len(RAW_PASSES) * self.n, 3))
        self.colours = np.zeros((len(COLOUR_PASSES), self.n, 3))
        self._slot = np.empty(len(BRANCHES) * self.n, np.int64)   # scratch of `watch`

    @contextmanager
    def watch(self, sample: np.ndarray, branch: np.ndarray, depth: np.ndarray, category):
        """File what the stage run inside adds to these rays' samples as `category` light
        (nothing to do without light passes). The stage adds to branch rows; the change of
        each (branch, sample) row goes to the pass row of one of its rays' depth."""
        if self.lights is None or not len(sample):
            yield
            return
        key = branch.astype(np.int64) * self.n + sample
        # One ray per (branch, sample) row, without sorting: the last to claim its slot.
        order = np.arange(len(key))
        self._slot[key] = order
        first = np.flatnonzero(self._slot[key] == order)
        key = key[first]
        before = self.L[key]
        yield
        branch, depth = branch[first], depth[first]
        target = rows_of(branch, depth, category) * self.n + sample[first]
        delta = self.L[key] - before
        if self._may_share_rows(branch, depth, category):
            np.add.at(self.lights, target, delta)
        else:
            self.lights[target] += delta

    @staticmethod
    def _may_share_rows(branch, depth, category) -> bool:
        """Whether distinct (branch, sample) rows may file into one pass row: scattered
        light of the reflection and refraction branches (both Volume Indirect), or a camera
        ray (Direct branch) beside a ray behind an index-matched surface (depth 0, another
        branch). Camera rays come alone, so plain indexing almost always does."""
        if category == Category.SCATTER:
            return True
        return bool((branch == 0).any() and ((branch != 0) & (depth == 0)).any())

    def refile(self, sample, branch, depth, value, was, now) -> None:
        """Move light a stage added as category `was` to category `now`."""
        if self.lights is None:
            return
        np.add.at(self.lights, rows_of(branch, depth, was) * self.n + sample, -value)
        np.add.at(self.lights, rows_of(branch, depth, now) * self.n + sample, value)

    def record_colours(self, seen: np.ndarray, sample: np.ndarray, beta: np.ndarray, sp,
                       table, fresnel) -> None:
        """The camera hits' lobe colours, times throughput (several hits of one sample add:
        what lies behind an index-matched surface is seen through it)."""
        if self.colours is None:
            return
        colours = lobe_colours(sp, beta, seen, table, fresnel)
        s = sample[seen]
        for c in range(len(COLOUR_PASSES)):
            np.add.at(self.colours[c], s, colours[c])

    def add(self, sample: np.ndarray, branch: np.ndarray, value: np.ndarray) -> None:
        # One unbuffered scatter-add over the flat buffer: samples repeat within a batch
        # (a ray's reflected and refracted children), so plain indexing would drop some.
        index = (branch.astype(np.int64) * self.n + sample) * 3
        flat = (index[:, None] + np.arange(3)).ravel()
        np.add.at(self.L.reshape(-1), flat, np.ascontiguousarray(value).ravel())

    def count(self, sample: np.ndarray) -> None:
        """One more ray traced for each of these samples."""
        self.rays += np.bincount(sample, minlength=self.n)

    def record_first_hits(self, seen: np.ndarray, sample: np.ndarray, sp, camera) -> None:
        """What the camera samples of the shading points `seen` see first: depth, normal,
        and which object and material (adaptive anti-aliasing refines where samples saw
        different ones)."""
        s = sample[seen]
        self.hit[s] = 1.0
        self.depth[s] = (sp.p[seen] - camera.position) @ camera.forward
        self.normal[s] = sp.ns[seen]
        self.identity[s] = sp.object_id[seen].astype(np.int64) * 65536 + sp.material[seen]
        self.record_position(seen, sample, sp)

    def branch_radiance(self) -> np.ndarray:
        """(3, n, 3): radiance per branch per sample."""
        return self.L.reshape(len(BRANCHES), self.n, 3)

    def to_pixels(self, pixels: np.ndarray, spp: int) -> ChunkPixels:
        """Means over each pixel's `spp` consecutive samples (rays: the sum)."""
        k = len(pixels)
        per = self.branch_radiance().reshape(len(BRANCHES), k, spp, 3).mean(axis=2)
        return ChunkPixels(pixels=pixels, spp=spp, rgb=per.sum(axis=0),
                           alpha=self.hit.reshape(k, spp).mean(axis=1),
                           depth=self.depth.reshape(k, spp).min(axis=1),
                           normal=self.normal.reshape(k, spp, 3).mean(axis=1),
                           branches=per, rays=self.rays.reshape(k, spp).sum(axis=1),
                           moments=self.moments(k, spp), **self.light_means(k, spp),
                           data=self.data.means(k, spp) if self.data is not None else None)

    def light_means(self, k: int, spp: int) -> dict:
        """The light passes', colours' and position's means over each pixel's samples, if
        kept."""
        means = {}
        if self.position is not None:
            means["position"] = self.position.reshape(k, spp, 3).mean(axis=1)
        if self.lights is None:
            return means
        raw = self.lights.reshape(len(RAW_PASSES), k, spp, 3).mean(axis=2)
        colours = self.colours.reshape(len(COLOUR_PASSES), k, spp, 3).mean(axis=2)
        return means | {"lights": raw, "colours": colours}

    def moments(self, k: int, spp: int) -> np.ndarray:
        """(k,2,3): each pixel's mean of its samples clipped to [0, 1], and their local
        variance (core/wavefront/error.py)."""
        rgb = np.clip(self.branch_radiance().sum(axis=0), 0.0, 1.0).reshape(k, spp, 3)
        index, weight = stratum_contrasts(spp)
        contrast = np.einsum("kmjc,mj->kmc", rgb[:, index], weight)
        spread = (contrast ** 2).mean(axis=1) if len(index) else 0.0 * rgb[:, 0]
        return np.stack([rgb.mean(axis=1), spread], axis=1)

    def disagreement(self, spp: int, threshold: float) -> np.ndarray:
        """Pixels whose samples differ by more than `threshold` in some channel (values
        clipped to [0, 1], the displayable range) or saw different objects."""
        rgb = np.clip(self.branch_radiance().sum(axis=0), 0.0, 1.0).reshape(-1, spp, 3)
        spread = (rgb.max(axis=1) - rgb.min(axis=1)).max(axis=1)
        ids = self.identity.reshape(-1, spp)
        return (spread > threshold) | (ids.min(axis=1) != ids.max(axis=1))
