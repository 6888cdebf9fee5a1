"""The Whitted integrator as a wavefront: every stage runs on a whole batch of rays.

A chunk of pixels becomes a batch of camera rays; each batch is intersected, shaded, and
turned into a batch of reflection and refraction rays one bounce deeper, which is traced
the same way in pieces of at most `chunk_size` rays, so memory stays bounded.
Batch names follow Mitsuba: `beta` is a ray's throughput, `L` the radiance per sample.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .accel import Geometry
from .arrays import channel_max, rows
from .film import ChunkPixels
from .media import Media, media_holding
from .optics import FRESNEL_MODELS, dot, reflect, refract, total_internal_reflection
from .plan import EffectPlan
from .sampling import DIM_PIXEL_X, DIM_PIXEL_Y, stratified, uniform
from .samples import DIRECT, REFLECTION, REFRACTION, SampleBuffers
from .stats import CAMERA
from .scene import Scene
from .settings import RenderSettings
from .shading import MaterialTable, ShadingPoints, local_light
from .stats import Counters

# Index-matched crossings cost no depth; this many of them per path at most, so that no
# pathological scene (coincident surfaces, say) can loop.
FREE_CROSSINGS = 64
# Sample keys are (pixel · spp + sample) | stage << STAGE_BIT: room for 2^56 samples.
STAGE_BIT = 56


@dataclass
class RayBatch:
    o: np.ndarray        # (N,3) origins
    d: np.ndarray        # (N,3) unit directions
    tmax: np.ndarray     # (N,) far end
    beta: np.ndarray     # (N,3) throughput from the camera
    sample: np.ndarray   # (N,) which sample of the chunk the ray adds to
    key: np.ndarray      # (N,) uint64 global sample key, for random numbers
    depth: np.ndarray    # (N,) bounces so far; crossing an index-matched interface is free
    branch: np.ndarray   # (N,) DIRECT, REFLECTION or REFRACTION: how the camera ray split
    kind: np.ndarray     # (N,) the ray itself: CAMERA, REFLECTION or REFRACTION
    media: Media         # the dielectrics each ray is inside (core/media.py)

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
class ChunkResult:
    pixels: ChunkPixels
    counters: Counters
    refine: np.ndarray | None = None    # pixels whose samples disagree (adaptive AA)


@dataclass
class Dielectric:
    """What a batch of transmissive hits sends on (see Tracer._dielectric)."""
    reflect_w: np.ndarray    # (K,3) weight of the mirror ray
    refract_w: np.ndarray    # (K,3) weight of the refracted ray
    eta: np.ndarray          # (K,) n beyond / n here
    beyond: Media            # the media on the far side


class Tracer:
    def __init__(self, scene: Scene, settings: RenderSettings, geometry: Geometry,
                 plan: EffectPlan, window: tuple[int, int, int, int]):
        self.scene = scene
        self.window = window
        self.settings = settings
        self.geometry = geometry
        self.plan = plan
        self.table = MaterialTable(scene.materials)
        self.camera = scene.camera
        self.world_color = scene.world.color
        self.fresnel = FRESNEL_MODELS[settings.fresnel]
        self.camera_media = (media_holding(self.camera.position, geometry,
                                           self.table.clear)
                             if plan.refraction else [])

    # -- camera ------------------------------------------------------------------------------
    def camera_rays(self, pixels: np.ndarray, spp: int, stage: int = 0) -> RayBatch:
        """`spp` stratified camera rays through each window pixel (row-major indices).

        Random numbers are keyed by the pixel's place in the full image, so a border
        render shows exactly the pixels of the full render; each later `stage` of
        adaptive anti-aliasing gets keys of its own.
        """
        x0, y0, x1, _ = self.window
        local = np.repeat(pixels.astype(np.int64), spp)
        px = x0 + local % (x1 - x0)
        py = y0 + local // (x1 - x0)
        which = np.tile(np.arange(spp, dtype=np.int64), len(pixels))
        key = ((py * self.camera.width + px) * spp + which).astype(np.uint64)
        key |= np.uint64(stage) << np.uint64(STAGE_BIT)
        if spp == 1 and not stage:
            fx = fy = np.full(len(local), 0.5)
        else:
            seed = self.settings.seed
            fx, fy = stratified(which, spp, uniform(key, DIM_PIXEL_X, seed),
                                uniform(key, DIM_PIXEL_Y, seed))
        o, d, tmax = self.camera.generate_rays(px + fx, py + fy)
        n = len(local)
        return RayBatch(np.ascontiguousarray(o), d, tmax, np.ones((n, 3)), np.arange(n), key,
                        np.zeros(n, np.int32), np.full(n, DIRECT, np.int8),
                        np.full(n, CAMERA, np.int8), Media.holding(n, self.camera_media))

    def trace_chunk(self, first_pixel: int, last_pixel: int) -> ChunkResult:
        return self.trace_pixels(np.arange(first_pixel, last_pixel), self.settings.samples)

    def trace_pixels(self, pixels: np.ndarray, spp: int, stage: int = 0) -> ChunkResult:
        counters = Counters()
        with counters.timed("camera"):
            rays = self.camera_rays(pixels, spp, stage)
        counters.rays["camera"] += len(rays)
        buf = SampleBuffers(len(rays))
        self._trace(rays, 0, buf, counters)
        with counters.timed("film"):
            refine = (buf.disagreement(spp, self.settings.adaptive_threshold)
                      if self.settings.adaptive_threshold > 0 else None)
            return ChunkResult(buf.to_pixels(pixels, spp), counters, refine)

    # -- one bounce of the wavefront ---------------------------------------------------------
    def _trace(self, rays: RayBatch, generation: int, buf: SampleBuffers,
               counters: Counters) -> None:
        """Trace `rays`, the `generation`-th wavefront (0: camera rays), and their children."""
        step = self.settings.chunk_size
        for start in range(0, len(rays), step):
            piece = rays.take(slice(start, start + step)) if len(rays) > step else rays
            with counters.per_effect(piece.kind):
                children = self._bounce(piece, generation, buf, counters)
            if (children is not None and len(children)
                    and generation < self.plan.max_depth + FREE_CROSSINGS):
                self._trace(children, generation + 1, buf, counters)

    def _bounce(self, rays: RayBatch, generation: int, buf: SampleBuffers,
                counters: Counters):
        with counters.timed("intersect"):
            hits = self.geometry.intersect(rays.o, rays.d, rays.tmax)
        found = hits.found
        with counters.timed("shade"):
            buf.count(rays.sample)
            if np.any(self.world_color > 0) and not found.all():
                missed = np.flatnonzero(~found)
                buf.add(rows(rays.sample, missed), rows(rays.branch, missed),
                        rows(rays.beta, missed) * self.world_color)
            if not found.any():
                return None
            idx = np.flatnonzero(found)
            active = rays.take(idx)
            surf = self.geometry.surface(hits.take(idx), active.o, active.d)
            front = dot(active.d, surf.ng) < 0
            facing = np.where(front, 1.0, -1.0)[:, None]
            ng = surf.ng * facing
            ns = surf.ns * facing
            # An interpolated normal can face away from the viewer near a silhouette;
            # the flat normal is used there rather than shading the back of the surface.
            away = dot(-active.d, ns) <= 0
            np.copyto(ns, ng, where=away[:, None])
            sp = ShadingPoints(p=surf.p, ng=ng, ns=ns, wo=-active.d,
                               material=surf.material,
                               albedo=self.table.albedo(surf.material, surf.uv), keys=active.key)
            seen = np.flatnonzero(active.depth == 0)
            if len(seen):
                identity = (rows(surf.object_id, seen).astype(np.int64) * 65536
                            + rows(surf.material, seen))
                axis_depth = (rows(sp.p, seen) - self.camera.position) @ self.camera.forward
                buf.record_first_hit(rows(active.sample, seen), axis_depth, rows(sp.ns, seen),
                                     identity)
            local, shadow_rays = local_light(sp, self.table, self.scene.lights,
                                             self.world_color, self.plan, self.geometry,
                                             self.settings.area_samples, generation,
                                             self.settings.seed, counters)
            buf.add(active.sample, active.branch, active.beta * local)
            buf.count(active.sample, shadow_rays)
            if not self.plan.reflection:
                return None
            return self._spawn(active, sp, counters)

    def _spawn(self, rays: RayBatch, sp: ShadingPoints, counters: Counters):
        m = sp.material
        deeper = rays.depth < self.plan.max_depth
        batches = []
        cutoff = self.settings.cutoff
        reflect_w = rows(self.table.reflect, m) * deeper[:, None]
        clear = (np.flatnonzero(self.table.clear[m]) if self.plan.refraction
                 else np.zeros(0, np.int64))
        if len(clear):
            glass = self._dielectric(rays.take(clear), rows(sp.ns, clear), m[clear],
                                     deeper[clear])
            reflect_w[clear] += glass.reflect_w
        beta_r = rays.beta * reflect_w
        keep = np.flatnonzero(channel_max(beta_r) > cutoff)
        if len(keep):
            batches.append(self._reflection_rays(rays, sp, keep, rows(beta_r, keep),
                                                 self.geometry))
            counters.rays["reflection"] += len(keep)
        if len(clear):
            beta_t = rows(rays.beta, clear) * glass.refract_w
            sub = np.flatnonzero(channel_max(beta_t) > cutoff)
            if len(sub):
                keep = clear[sub]
                batches.append(self._refraction_rays(
                    rays, sp, keep, rows(beta_t, sub), glass.eta[sub], self.geometry,
                    glass.beyond.take(sub), rays.depth[keep] + (glass.eta[sub] != 1.0)))
                counters.rays["refraction"] += len(sub)
        return RayBatch.concat(batches) if batches else None

    def _dielectric(self, rays: RayBatch, ns, m, deeper) -> "Dielectric":
        """Fresnel split at transmissive hits: reflected and refracted weights, η, media."""
        kt = rows(self.table.transmit, m)
        n_here, n_beyond, beyond = rays.media.crossing(m, self.table.ior)
        eta = n_beyond / n_here
        cos_i = np.clip(dot(-rays.d, ns), 0.0, 1.0)
        F = self.fresnel(cos_i, eta)
        # Between media of one index nothing bends or reflects: such a crossing is no
        # bounce (an IOR-1 object is invisible at any depth).
        free = eta == 1.0
        reflect_w = kt * (F * deeper)[:, None]
        refract_w = kt * ((1.0 - F) * (deeper | free))[:, None]
        refract_w[total_internal_reflection(cos_i, eta)] = 0.0
        return Dielectric(reflect_w, refract_w, eta, beyond)

    @staticmethod
    def _reflection_rays(rays, sp, keep, beta, geometry):
        d, ns, ng = rows(rays.d, keep), rows(sp.ns, keep), rows(sp.ng, keep)
        r = reflect(d, ns)
        below = dot(r, ng) <= 0     # a shading normal may tilt the mirror ray under the surface
        if below.any():
            r[below] = reflect(d[below], ng[below])
        o = geometry.spawn(rows(sp.p, keep), ng)
        n = len(keep)
        return RayBatch(o, r, np.full(n, np.inf), beta, rays.sample[keep], rays.key[keep],
                        rays.depth[keep] + 1, _child_branch(rays.branch[keep], REFLECTION),
                        np.full(n, REFLECTION, np.int8), rays.media.take(keep))

    @staticmethod
    def _refraction_rays(rays, sp, keep, beta, eta, geometry, media, depth):
        d, ns, ng = rows(rays.d, keep), rows(sp.ns, keep), rows(sp.ng, keep)
        t = refract(d, ns, eta)
        above = dot(t, ng) >= 0     # must cross the geometric surface
        if above.any():
            t[above] = refract(d[above], ng[above], eta[above])
        o = geometry.spawn(rows(sp.p, keep), -ng)
        n = len(keep)
        return RayBatch(o, t, np.full(n, np.inf), beta, rays.sample[keep], rays.key[keep],
                        depth, _child_branch(rays.branch[keep], REFRACTION),
                        np.full(n, REFRACTION, np.int8), media)


def _child_branch(parent: np.ndarray, kind: int) -> np.ndarray:
    """Camera rays' children start a branch; deeper rays stay in their parent's."""
    return np.where(parent == DIRECT, kind, parent).astype(np.int8)
