"""The wavefront's stages on the NumPy reference back end.

Each method is one stage of core/integrator/tracer.py's loop over one batch;
core/kernels/compiled.py overrides them with Numba kernels, same arguments, same results (to about 1e-12). Tests
run both and compare; `WHITTED_BACKEND=numpy` renders with this one.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..arrays import rows
from ..optics import FRESNEL_MODELS, dot
from ..sampling import DIM_PIXEL_X, DIM_PIXEL_Y, stratified, stratum_stride, uniform
from ..scene.camera import lens_samples
from ..scene.emitters import scene_lights
from ..scene.scene import Scene
from ..scene.world_light import WorldLight
from ..settings import RenderSettings
from ..wavefront.adaptive import neighbour_contrast
from ..wavefront.film import Film
from ..wavefront.inscatter import inscatter_shadows
from ..wavefront.media import Media, media_holding, shadow_filter
from ..wavefront.plan import EffectPlan
from ..wavefront.rays import Branch, RayBatch, RayKind, ShadowBatch
from ..wavefront.samples import SampleBuffers
from ..wavefront.seen_lights import seen_radiance
from ..wavefront.world_seen import world_visible
from ..wavefront.shadow_media import ShadowMedia, unblocked_transmittance
from ..wavefront.volume import MediumTable, Segments, emitted_along, transmittance
from .accel import Geometry, Hits
from .attributes import hit_values
from .bump import NUMPY_OPS, perturb_normals, uv_frames
from .scatter import Spawn, spawn_rays
from .shading import (
    MaterialTable,
    RoughLobes,
    ShadingPoints,
    direct_light,
    emitted,
    rough_lobes,
)

# Sample keys are (pixel · spp + sample) | stage << STAGE_BIT: room for 2^56 samples.
STAGE_BIT = 56


class NumpyStages:
    name = "numpy"
    light_passes = False      # the tracer sets it: shadow rays then say their highlight share
    # (first, total): this render's camera samples are samples first … first + spp − 1 of
    # `total` per pixel, stratified over all of them (a shutter's time slice,
    # core/integrator/shutter.py); None: spp of spp. render() sets it.
    sample_block: tuple[int, int] | None = None
    geometry_class = Geometry
    buffers_class = SampleBuffers
    film_class = Film

    def __init__(self, scene: Scene, settings: RenderSettings, geometry: Geometry,
                 plan: EffectPlan, window: tuple[int, int, int, int]):
        self.scene, self.settings, self.geometry, self.plan = scene, settings, geometry, plan
        self.window = window
        self.camera = scene.camera
        self.table = MaterialTable(scene.materials)
        self.lights = scene_lights(scene)     # the plan's light indices point in here
        self.world = scene.world
        self.world_color = scene.world.color
        self.ambient_color = scene.world.ambient_color
        self.environment = scene.world.texture
        self.fresnel = FRESNEL_MODELS[settings.fresnel]
        self.shadow_filter = shadow_filter(self.table.transmit, self.table.ior,
                                           settings.transmissive_shadows)
        self.uv_frames = uv_frames(self.table, geometry)   # None without normal maps
        self.camera_media = (media_holding(self.camera.position, geometry, self.table.clear)
                             if plan.refraction else [])
        self.media_table = MediumTable(scene)     # inactive (and unused) without volumes

    neighbour_contrast = staticmethod(neighbour_contrast)

    def buffers(self, n: int) -> SampleBuffers:
        return self.buffers_class(n)

    # -- generate camera rays ----------------------------------------------------------------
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
        first, total = self.sample_block if self.sample_block and not stage else (0, spp)
        key = ((py * self.camera.width + px) * total + first + which).astype(np.uint64)
        key |= np.uint64(stage) << np.uint64(STAGE_BIT)
        if total == 1 and not stage:
            fx = fy = np.full(len(local), 0.5)
        else:
            seed = self.settings.seed
            stride = stratum_stride(total) if self.sample_block and not stage else 1
            fx, fy = stratified((first + which) * stride % total, total,
                                uniform(key, DIM_PIXEL_X, seed), uniform(key, DIM_PIXEL_Y, seed))
        lens = (lens_samples(key, which, spp, self.settings.seed) if self.camera.has_lens
                else (None, None))
        o, d, tmax = self.camera.generate_rays(px + fx, py + fy, *lens)
        return self._camera_batch(np.ascontiguousarray(o), d, tmax, key)

    def _camera_batch(self, o, d, tmax, key) -> RayBatch:
        n = len(o)
        return RayBatch(o, d, tmax, np.ones((n, 3)), np.arange(n), key,
                        np.zeros(n, np.int32), np.full(n, Branch.DIRECT, np.int8),
                        np.full(n, RayKind.CAMERA, np.int8), Media.holding(n, self.camera_media))

    # -- intersect closest, escaped rays --------------------------------------------------------
    def intersect(self, rays: RayBatch) -> Hits:
        return self.geometry.intersect(rays.o, rays.d, rays.tmax)

    def escaped(self, buf: SampleBuffers, rays: RayBatch, hits: Hits) -> None:
        """Rays that hit nothing add the world colour, or the environment texture's
        radiance from their direction."""
        env = self.environment
        if (env is not None or np.any(self.world_color > 0)) and not hits.found.all():
            missed = np.flatnonzero(~hits.found & world_visible(self.world, rays))
            seen = (self.world_color if env is None else
                    env.radiance(np.ascontiguousarray(rows(rays.d, missed))))
            buf.add(rows(rays.sample, missed), rows(rays.branch, missed),
                    rows(rays.beta, missed) * seen)
        disc = self.world.sun_disc
        if disc is not None and not hits.found.all():
            # a rough lobe's rays do not see it: the disc's sun light adds their highlight
            missed = np.flatnonzero(~hits.found & world_visible(self.world, rays)
                                    & (rays.kind != RayKind.GLOSSY))
            seen = disc.radiance(np.ascontiguousarray(rows(rays.d, missed)))
            buf.add(rows(rays.sample, missed), rows(rays.branch, missed),
                    rows(rays.beta, missed) * seen)

    def seen_lights(self, buf: SampleBuffers, rays: RayBatch, hits: Hits) -> None:
        """Rays that meet a visible light's shape before any surface add its radiance."""
        L = self._seen_radiance(rays, hits)
        met = np.flatnonzero(L.max(axis=1) > 0)
        if len(met):
            buf.add(rows(rays.sample, met), rows(rays.branch, met),
                    rows(rays.beta, met) * rows(L, met))

    def _seen_radiance(self, rays: RayBatch, hits: Hits) -> np.ndarray:
        return seen_radiance(self.lights, self.plan.seen_lights, rays, hits.t)

    # -- surface -----------------------------------------------------------------------------
    def surface(self, rays: RayBatch, hits: Hits) -> ShadingPoints:
        """Shading points of hits (all found), normals on the side the ray came from."""
        surf = self.geometry.surface(hits, rays.o, rays.d)
        facing = np.where(dot(rays.d, surf.ng) < 0, 1.0, -1.0)[:, None]
        ng = surf.ng * facing
        ns = surf.ns * facing
        # An interpolated normal can face away from the viewer near a silhouette;
        # the flat normal is used there rather than shading the back of the surface.
        np.copyto(ns, ng, where=(dot(-rays.d, ns) <= 0)[:, None])
        attribute = hit_values(self, hits)
        albedo = self.table.albedo(surf.material, surf.uv, surf.p, ns, attribute)
        self._perturb(hits, surf, ng, ns, rays.d, attribute)
        return ShadingPoints(p=surf.p, ng=ng, ns=ns, wo=-rays.d, material=surf.material,
                             albedo=albedo, object_id=surf.object_id, uv=surf.uv)

    perturb_ops = NUMPY_OPS

    def _perturb(self, hits, surf, ng, ns, d, attribute) -> None:
        """Normal Map and Bump nodes bend ns (in place) after the albedo, which Cycles
        also evaluates with the unperturbed normal, and before lighting and spawning."""
        if self.uv_frames is not None:
            perturb_normals(self.table, self.uv_frames, hits,
                            (surf.p, surf.uv, ng, ns, -d, surf.material), attribute,
                            self.perturb_ops, getattr(self.geometry, "inst_arrays", None))

    def compact(self, rays: RayBatch, idx: np.ndarray) -> RayBatch:
        return rays.take(idx)

    def add_emitted(self, buf: SampleBuffers, rays: RayBatch, sp: ShadingPoints) -> None:
        buf.add(rays.sample, rays.branch, rays.beta * emitted(sp, self.table, self.ambient_color))

    # -- media along the segments: emission, in-scattering, Beer–Lambert -------------------
    def volume_segments(self, buf: SampleBuffers, rays: RayBatch, hits: Hits) -> Segments | None:
        """The segments of rays that cross a medium (up to their hit, or through the scene's
        box), with the medium's emission along each added to the image."""
        table = self.media_table
        medium = table.medium_of(rays.media.stack)
        inside = np.flatnonzero((table.sigma_t[medium].max(axis=1) > 0)
                                | (table.emission[medium].max(axis=1) > 0))
        if not len(inside):
            return None
        t_end = np.where(hits.found[inside], hits.t[inside], rays.tmax[inside])
        a, b = table.lengths(rows(rays.o, inside), rows(rays.d, inside), t_end)
        seg = Segments(inside, a, b, medium[inside])
        if table.emits:
            glow = emitted_along(table.emission[seg.medium], table.sigma_t[seg.medium], b - a)
            buf.add(rays.sample[inside], rays.branch[inside], rows(rays.beta, inside) * glow)
        return seg

    def inscatter(self, rays: RayBatch, seg: Segments, li: int, generation: int) -> ShadowBatch:
        """Shadow rays of light li from the stratified distances on scattering segments."""
        table = self.media_table
        sc = np.flatnonzero(table.sigma_s[seg.medium].max(axis=1) > 0)
        return inscatter_shadows(rays, seg.rays[sc], seg.a[sc], seg.b[sc], seg.medium[sc],
                                 table, self.lights[li], li, generation,
                                 self.settings.volume_steps, self.settings.seed, self.geometry)

    def attenuate_segments(self, rays: RayBatch, seg: Segments) -> None:
        """What lies beyond each segment is seen through it: beta times exp(−σt d)."""
        beta = rays.beta.copy()
        beta[seg.rays] *= transmittance(self.media_table.sigma_t[seg.medium], seg.b - seg.a)
        rays.beta = beta

    # -- direct light, shadows ---------------------------------------------------------------
    def direct_light(self, sp: ShadingPoints, rays: RayBatch, li: int,
                     generation: int) -> ShadowBatch:
        """The shadow rays of light li; with volumes, each knows the media it starts in
        (its source ray's, found through the sample field)."""
        if not self.media_table.active:
            return self._direct_light(sp, rays, li, generation)
        source = replace(rays, sample=np.arange(len(rays)))
        shadow = self._direct_light(sp, source, li, generation)
        shadow.stack = rays.media.stack[shadow.sample]
        shadow.sample = rays.sample[shadow.sample]
        return shadow

    def _direct_light(self, sp: ShadingPoints, rays: RayBatch, li: int,
                      generation: int) -> ShadowBatch:
        s, light = self.settings, self.lights[li]
        world = isinstance(light, WorldLight)
        return direct_light(sp, rays.beta, rays.sample, rays.branch, rays.key, self.table,
                            light, li, self.plan.highlights and not world, generation,
                            s.world_samples if world else s.area_samples, s.seed,
                            self.geometry, s.light_sampler,
                            # the world lights the diffuse lobe only: glossy rays see it
                            None if world else self.rough_lobes(sp, rays),
                            s.mesh_light_picking, shares=self.light_passes)

    def rough_lobes(self, sp: ShadingPoints, rays: RayBatch) -> RoughLobes | None:
        """η and layers of the GGX highlights, when some rough surface shows lights; worked
        out once per batch of shading points, not once per light."""
        if not self.plan.rough_highlights:
            return None
        cached = getattr(self, "_rough_lobes_of", None)
        if cached is None or cached[0] is not sp:
            cached = (sp, rough_lobes(rays.media, sp.material, self.table,
                                      self.plan.refraction, self.fresnel))
            self._rough_lobes_of = cached
        return cached[1]

    def trace_shadows(self, shadow: ShadowBatch) -> None:
        """Zero (in place) the radiance of shadow rays that do not reach their light, and
        tint what crosses clear surfaces on the way (IOR-1 ones always, the others when
        transmissive_shadows is "filtered")."""
        geometry = self.geometry
        if self.plan.transparent_shadows and shadow.stack is None:
            # Every ray crosses its layers at once: a first test for the blocked ones
            # would be repeated by the layers' own first query, and a ray that meets
            # nothing costs a whole traversal either way.
            shadow.L *= geometry.transmittance(shadow.o, shadow.d, shadow.tmax,
                                               self._shadow_filter(len(shadow)))
            return
        blocked = geometry.occluded(shadow.o, shadow.d, shadow.tmax)
        if shadow.stack is not None:
            return self._trace_shadows_in_media(shadow, blocked)
        if not self.plan.transparent_shadows:
            shadow.L[blocked] = 0.0
            return
        b = np.flatnonzero(blocked)
        if len(b):
            shadow.L[b] *= geometry.transmittance(rows(shadow.o, b), rows(shadow.d, b),
                                                  shadow.tmax[b], self._shadow_filter(len(b)))

    def _trace_shadows_in_media(self, shadow: ShadowBatch, blocked: np.ndarray) -> None:
        """Shadow rays that start in media: the unblocked cross one medium to the light;
        the blocked cross layers, each stretch attenuated by its medium."""
        free = np.flatnonzero(~blocked)
        if len(free):
            shadow.L[free] *= unblocked_transmittance(
                self.media_table, shadow.stack[free], rows(shadow.o, free),
                rows(shadow.d, free), shadow.tmax[free])
        b = np.flatnonzero(blocked)
        if not len(b):
            return
        if not self.plan.transparent_shadows:
            shadow.L[b] = 0.0
            return
        filt = self._shadow_filter(len(b))
        stack = Media(shadow.stack[b].copy())
        if not isinstance(filt, np.ndarray):
            filt.media = stack
        media = ShadowMedia(stack, self.media_table, self.table.ior, self.table.clear)
        shadow.L[b] *= self.geometry.transmittance(rows(shadow.o, b), rows(shadow.d, b),
                                                   shadow.tmax[b], filt, volume=media)

    def attenuate_in_media(self, shadow: ShadowBatch) -> None:
        """A light that casts no shadows is still dimmed by the medium its rays start in."""
        if shadow.stack is not None and len(shadow):
            shadow.L *= unblocked_transmittance(self.media_table, shadow.stack, shadow.o,
                                                shadow.d, shadow.tmax)

    def _shadow_filter(self, n: int):
        f = self.shadow_filter
        return f if isinstance(f, np.ndarray) else f(n)

    # -- spawn reflection and refraction rays --------------------------------------------------
    def spawn(self, rays: RayBatch, sp: ShadingPoints) -> RayBatch | None:
        s = self.settings
        return spawn_rays(rays, sp, self.table, self.geometry,
                          Spawn(self.plan.max_depth, s.cutoff, self.plan.refraction,
                                self.fresnel, s.glossy_samples, s.seed))
