"""The Whitted integrator as a wavefront of named stages over batches of rays.

A chunk of pixels becomes a batch of camera rays; each batch goes through the stages
below (pbrt-v4's wavefront loop), which turn it into a batch of reflection and refraction
rays one bounce deeper, traced the same way in pieces of at most `chunk_size` rays, so
memory stays bounded. The stages themselves live on a back end (core/integrator/backend.py): Numba
kernels, or the NumPy reference.

    generate camera rays → intersect closest → lights seen → escaped rays → surface → emitted light
    → direct light (a shadow-ray batch per light) → trace shadows → spawn → film
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..wavefront.film import ChunkPixels
from ..wavefront.light_passes import Category, ambient_light
from ..wavefront.rays import RayBatch, RayKind
from ..wavefront.samples import SampleBuffers
from ..wavefront.stats import Counters

# Index-matched crossings cost no depth; this many of them per path at most, so that no
# pathological scene (coincident surfaces, say) can loop.
FREE_CROSSINGS = 64


@dataclass
class ChunkResult:
    pixels: ChunkPixels
    counters: Counters
    refine: np.ndarray | None = None    # pixels whose samples disagree (adaptive AA)


class Tracer:
    """Traces sets of pixels with one back end's stages (one Tracer per render)."""

    def __init__(self, stages, settings, plan, light_passes: bool = False,
                 position: bool = False, data=None):
        self.stages, self.settings, self.plan = stages, settings, plan
        self.position = position      # keep the first hit's position (the Position pass)
        # Mist, Object / Material Index, UV: a DataPassSetup, or None (none kept)
        self.data = data
        # Cycles' light passes (core/wavefront/light_passes.py): the stages also tell
        # diffuse from highlight light, and the buffers file what each stage adds.
        self.light_passes = stages.light_passes = light_passes
        table = stages.table
        # Emission and ambient light need a stage of their own only if they exist.
        self.glows = bool(np.any(table.emission > 0) or np.any(stages.ambient_color > 0))

    def trace_chunk(self, first_pixel: int, last_pixel: int) -> ChunkResult:
        return self.trace_pixels(np.arange(first_pixel, last_pixel), self.settings.samples)

    def trace_pixels(self, pixels: np.ndarray, spp: int, stage: int = 0) -> ChunkResult:
        counters = Counters()
        counters.chunks = 1
        with counters.timed("camera"):
            rays = self.stages.camera_rays(pixels, spp, stage)
        counters.rays[RayKind.CAMERA.label] += len(rays)
        buf = self.stages.buffers(len(rays))
        if self.light_passes:
            buf.keep_light_passes()
        if self.position:
            buf.keep_position()
        if self.data is not None:
            buf.keep_data(self.data)
        self._trace(rays, buf, counters)
        with counters.timed("film"):
            refine = (buf.disagreement(spp, self.settings.adaptive_threshold)
                      if self.settings.adaptive_threshold > 0 else None)
            return ChunkResult(buf.to_pixels(pixels, spp), counters, refine)

    def _trace(self, rays: RayBatch, buf: SampleBuffers, counters: Counters) -> None:
        """Depth first over pieces of at most chunk_size rays, without recursion: each
        piece's children are traced before the next piece, so at most one piece per
        generation is alive."""
        step = self.settings.chunk_size
        last_generation = self.plan.max_depth + FREE_CROSSINGS
        todo = [(rays, 0)]
        while todo:
            batch, generation = todo.pop()
            if len(batch) > step:
                todo += [(batch.take(slice(s, s + step)), generation)
                         for s in reversed(range(0, len(batch), step))]
                continue
            with counters.per_effect(batch.kind):
                children = self._bounce(batch, generation, buf, counters)
            if children is not None and len(children) and generation < last_generation:
                todo.append((children, generation + 1))

    def _bounce(self, rays: RayBatch, generation: int, buf: SampleBuffers,
                counters: Counters) -> RayBatch | None:
        """One bounce of the wavefront: the stages, in order, over one batch."""
        st = self.stages
        counters.batches += 1
        with counters.timed("intersect"):
            hits = st.intersect(rays)
        if self.plan.volumes:
            self._media(rays, hits, generation, buf, counters)
        with counters.timed("shade"):
            buf.count(rays.sample)
            if self.plan.seen_lights:
                with buf.watch(rays.sample, rays.branch, rays.depth, Category.HIT):
                    st.seen_lights(buf, rays, hits)
            with buf.watch(rays.sample, rays.branch, rays.depth, Category.ESCAPE):
                st.escaped(buf, rays, hits)
            found = np.flatnonzero(hits.found)
            if not len(found):
                return None
            rays = st.compact(rays, found)
            hits = hits.take(found)
            sp = st.surface(rays, hits)
            # What the camera sees first: its own hit, or what lies behind surfaces that
            # bend nothing (index-matched crossings keep depth 0).
            seen = np.flatnonzero(rays.depth == 0)
            if len(seen):
                buf.record_first_hits(seen, rays.sample, sp, st.camera)
                buf.record_colours(seen, rays.sample, rays.beta, sp, st.table, st.fresnel)
                buf.record_data(seen, rays, sp, hits)
                if self.data is not None and "ao" in self.data.kept:   # its occlusion rays
                    counters.rays[RayKind.SHADOW.label] += len(seen)
            if self.glows:
                self._emitted(rays, sp, buf)
        for li in self.plan.lit_lights:
            self._direct_light(sp, rays, li, generation, buf, counters)
        if not self.plan.reflection:
            return None
        with counters.timed("spawn"):
            children = st.spawn(rays, sp)
            if children is not None:
                kinds = np.bincount(children.kind, minlength=len(RayKind))
                for kind in (RayKind.REFLECTION, RayKind.REFRACTION, RayKind.GLOSSY):
                    counters.rays[kind.label] += int(kinds[kind])
        return children

    def _emitted(self, rays, sp, buf) -> None:
        """Emission and the ambient term; with light passes, the ambient part is then
        refiled from Emission to Diffuse Direct (ambient light is the world's, reflected by
        the albedo)."""
        st = self.stages
        with buf.watch(rays.sample, rays.branch, rays.depth, Category.HIT):
            st.add_emitted(buf, rays, sp)
        if self.light_passes and np.any(st.ambient_color > 0):
            buf.refile(rays.sample, rays.branch, rays.depth,
                       rays.beta * ambient_light(sp, st.table, st.ambient_color),
                       Category.HIT, Category.GATHER)

    def _media(self, rays, hits, generation, buf, counters) -> None:
        """The media the rays cross before their hit: emission and in-scattered lamp light
        along each segment are added, then what lies beyond is seen through it."""
        with counters.timed("shade"), buf.watch(rays.sample, rays.branch, rays.depth,
                                                Category.HIT):
            seg = self.stages.volume_segments(buf, rays, hits)
        if seg is None:
            return
        if self.plan.scattering:
            # Each segment makes volume_steps shadow rays per light: at most chunk_size
            # of them are alive at once.
            size = max(1, self.settings.chunk_size // self.settings.volume_steps)
            for li in self.plan.scatter_lights:
                for part in seg.pieces(size):
                    with counters.timed("shade"):
                        shadow = self.stages.inscatter(rays, part, li, generation)
                    self._resolve(shadow, li, buf, counters, (rays, Category.SCATTER))
        with counters.timed("shade"):
            self.stages.attenuate_segments(rays, seg)

    def _direct_light(self, sp, rays, li, generation, buf, counters) -> None:
        with counters.timed("shade"):
            shadow = self.stages.direct_light(sp, rays, li, generation)
        self._resolve(shadow, li, buf, counters, (rays, Category.GATHER))

    def _resolve(self, shadow, li, buf, counters, source) -> None:
        """Shadow rays of light li: traced where it casts shadows, else only dimmed by the
        medium they start in (where the scene has volumes); then added, as light of the
        source rays' `category` (source: the rays and the category)."""
        counters.batches += 1
        if li in self.plan.shadow_lights:
            with counters.timed("shadow"):
                counters.rays[RayKind.SHADOW.label] += len(shadow)
                buf.count(shadow.sample)
                self.stages.trace_shadows(shadow)
        elif shadow.stack is not None:
            self.stages.attenuate_in_media(shadow)
        with counters.timed("shade"):
            if self.light_passes:
                self._add_filed(shadow, buf, *source)
            else:
                buf.add(shadow.sample, shadow.branch, shadow.L)

    @staticmethod
    def _add_filed(shadow, buf, rays, category) -> None:
        """What the shadow rays bring, filed by the rays they light: the highlights' share
        (shadow.glossy, per channel) as highlight light, the rest as `category`."""
        glossy = shadow.L * shadow.glossy if shadow.glossy is not None else None
        with buf.watch(rays.sample, rays.branch, rays.depth, category):
            buf.add(shadow.sample, shadow.branch,
                    shadow.L if glossy is None else shadow.L - glossy)
        if glossy is not None:
            with buf.watch(rays.sample, rays.branch, rays.depth, Category.HIGHLIGHT):
                buf.add(shadow.sample, shadow.branch, glossy)
