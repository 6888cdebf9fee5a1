"""The wavefront's stages as Numba kernels (core/kernels/): the default back end.

Each class overrides its NumPy reference (core/reference/stages.py, core/reference/accel.py,
core/wavefront/samples.py) method for method with the same arguments and results; Python
is left to allocate the arrays. Embree is called from inside the kernels (core/kernels/trace.py).
"""
from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from ..embree.library import NativeScene
from ..nodes import ShaderProgram
from ..reference.accel import Geometry, Hits, Surface
from ..reference.attributes import hit_values
from ..reference.glossy import glossy_salts
from ..reference.shading import ShadingPoints
from ..reference.stages import STAGE_BIT, NumpyStages
from ..sampling import (
    DIM_PIXEL_X,
    DIM_PIXEL_Y,
    dimension_salt,
    light_dimension,
    stratum_stride,
)
from ..scene.camera import DIM_LENS_PAIRING, DIM_LENS_U, DIM_LENS_V
from ..scene.emitters import MeshLight
from ..scene.lights import AreaLight, PointLight, SpotLight, SunLight
from ..scene.material import CheckerTexture
from ..scene.world_light import WorldLight
from ..wavefront.film import ChunkPixels, Film
from ..wavefront.media import Media
from ..wavefront.rays import RayBatch, ShadowBatch
from ..wavefront.error import stratum_contrasts
from ..wavefront.samples import SampleBuffers
from ..wavefront.seen_lights import SWITCH, radiance as seen_light_radiance
from ..wavefront.world_seen import world_visible
from ..wavefront.spawn import SHADOW_END
from . import (
    batch as kbatch,
    camera as kcamera,
    crossings,
    environment as kenv,
    film as kfilm,
    fresnel as kfresnel,
    geometry as kgeom,
    light as klight,
    nodes as knodes,
    seen as kseen,
    spawn as kspawn,
    sun_disc as kdisc,
    texture as ktexture,
    trace as ktrace,
)
from .compiled_bump import COMPILED_PERTURB_OPS
from .instanced import InstancedBuild
from .light_tree import packed_nodes

_FRESNEL = {"exact": kfresnel.EXACT, "schlick": kfresnel.SCHLICK}
# Stand-ins for the transmittance kernel's unused arguments (a colour table, or a filter).
_NO_COLOUR, _NO_FLOAT, _NO_BOOL = np.zeros((1, 3)), np.zeros(1), np.zeros(1, bool)


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, np.float64)


class CompiledGeometry(InstancedBuild, Geometry):
    """Every query compiled: Embree traced from inside the kernels (core/kernels/trace.py)
    on a scene built through its C API, then spheres and planes; surfaces and offsets too.
    Instances stay instances (core/kernels/instanced.py)."""

    @staticmethod
    def new_embree_scene() -> NativeScene:
        return NativeScene(ktrace.VERSION)     # the library the kernels call

    @property
    def _embree(self) -> tuple[int, int, float]:
        """(RTCScene handle or 0 without triangles, Embree major version, the scale of
        Embree's copy of the meshes: core/embree/bvh.py embree_scale)."""
        if self.embree is None:
            return 0, 4, 1.0
        return self.embree.handle, self.embree.version, self.embree_scale

    @property
    def _shapes(self) -> tuple:
        return self.sphere_center, self.sphere_radius, self.plane_point, self.plane_normal

    def intersect(self, o, d, tmax) -> Hits:
        n = len(o)
        t, kind, index = np.empty(n), np.zeros(n, np.int8), np.empty(n, np.int64)
        instance = np.empty(n, np.int64)
        u, v = np.empty(n), np.empty(n)
        ktrace.closest(*self._embree, self.tri_offset, self.inst_geom0, self.inst_first,
                       _f64(o), _f64(d), _f64(tmax).ravel(), t, kind, index, instance, u, v,
                       *self._shapes)
        return Hits(t, kind, index, u, v, instance)

    def occluded(self, o, d, tmax) -> np.ndarray:
        blocked = np.empty(len(o), bool)
        ktrace.occluded(*self._embree, _f64(o), _f64(d), _f64(tmax).ravel(), blocked,
                        *self._shapes)
        return blocked

    def transmittance(self, o, d, tmax, shadow_transmit, max_layers: int = 64,
                      volume=None) -> np.ndarray:
        n = len(o)
        T = np.empty((n, 3))
        if isinstance(shadow_transmit, np.ndarray):
            table, filtered, colour, ior, clear = (_f64(shadow_transmit), False, _NO_COLOUR,
                                                   _NO_FLOAT, _NO_BOOL)
            stack = Media.holding(n).stack
            if volume is not None:      # the media stack is followed all the same
                ior, clear = _f64(volume.ior), np.ascontiguousarray(volume.clear, bool)
        else:       # a media.ShadowFilter: follows each ray's media
            table, filtered = _NO_COLOUR, True
            colour, ior, clear = (_f64(shadow_transmit.colour), _f64(shadow_transmit.ior),
                                  np.ascontiguousarray(shadow_transmit.clear, bool))
            stack = shadow_transmit.media.stack
        if volume is not None:
            stack = volume.media.stack
            media = (True, _f64(volume.table.sigma_t), volume.table.world,
                     _f64(volume.table.box))
        else:
            media = (False, _NO_COLOUR, 0, np.zeros((2, 3)))
        ktrace.transmittance(*self._embree, self.tri_offset, self.inst_geom0, self.inst_first,
                             self.inst_arrays, _f64(o), _f64(d),
                             _f64(tmax).ravel(), max_layers, table, filtered, colour, ior,
                             clear, stack, self.vertices, self.triangles, self.tri_normal,
                             self.tri_smooth, self.vertex_normals, self.vertex_uvs,
                             self.tri_material, self.tri_mesh, self.sphere_center,
                             self.sphere_radius, self.sphere_material, self.plane_point,
                             self.plane_normal, self.plane_u, self.plane_v,
                             self.plane_material, self.sphere_id0, self.plane_id0,
                             self.frame_table, self.offset_epsilon, *media, T,
                             crossings.RECORD_HIT)
        return T

    def surface(self, hits: Hits, o, d, face: bool = False) -> Surface:
        n = len(o)
        p, ng, ns = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        uv = np.zeros((n, 2))
        material = np.empty(n, np.int32)
        object_id = np.empty(n, np.int32)
        instance = hits.instance if hits.instance is not None else np.full(n, -1, np.int64)
        kgeom.surface(hits.t, hits.kind, hits.index, instance, hits.u, hits.v, o, d,
                      self.inst_arrays, self.vertices,
                      self.triangles, self.tri_normal, self.tri_smooth, self.vertex_normals,
                      self.vertex_uvs, self.tri_material, self.tri_mesh, self.sphere_center,
                      self.sphere_radius, self.sphere_material, self.plane_point,
                      self.plane_normal, self.plane_u, self.plane_v, self.plane_material,
                      self.sphere_id0, self.plane_id0, self.needs_uv, face,
                      p, ng, ns, uv, material, object_id)
        return Surface(p, ng, ns, uv, material, object_id)

    def spawn(self, p, n, object_id=None) -> np.ndarray:
        return kgeom.offset_rows(np.ascontiguousarray(p, np.float64),
                                 np.ascontiguousarray(n, np.float64), 1.0,
                                 self.offset_frames(object_id, len(p)), self.offset_epsilon)

    @cached_property
    def plane_u(self) -> np.ndarray:
        return np.array([a[0] for a in self.plane_axes]).reshape(-1, 3)

    @cached_property
    def plane_v(self) -> np.ndarray:
        return np.array([a[1] for a in self.plane_axes]).reshape(-1, 3)


class CompiledSampleBuffers(SampleBuffers):
    def add(self, sample, branch, value) -> None:
        kfilm.add_radiance(self.L, self.n, sample, branch, np.ascontiguousarray(value))

    def count(self, sample) -> None:
        kfilm.count_rays(self.rays, sample)

    def record_first_hits(self, seen, sample, sp, camera) -> None:
        kfilm.record_first_hits(seen, sample, sp.p, sp.ns, sp.object_id, sp.material,
                                camera.position, camera.forward, self.hit, self.depth,
                                self.normal, self.identity)
        self.record_position(seen, sample, sp)

    def disagreement(self, spp: int, threshold: float) -> np.ndarray:
        return kfilm.disagreement(self.L, self.identity, self.n, spp, float(threshold))

    def to_pixels(self, pixels, spp) -> ChunkPixels:
        k = len(pixels)
        rgb, normal, branches = np.empty((k, 3)), np.empty((k, 3)), np.empty((3, k, 3))
        alpha, depth, rays = np.empty(k), np.empty(k), np.empty(k)
        kfilm.to_pixels(self.L, self.hit, self.depth, self.normal, self.rays, spp, rgb, alpha,
                        depth, normal, branches, rays)
        return ChunkPixels(pixels=pixels, spp=spp, rgb=rgb, alpha=alpha, depth=depth,
                           normal=normal, branches=branches, rays=rays,
                           moments=self.moments(k, spp), **self.light_means(k, spp),
                           data=self.data.means(k, spp) if self.data is not None else None)

    def moments(self, k: int, spp: int) -> np.ndarray:
        out = np.empty((k, 2, 3))
        kfilm.clipped_moments(self.L, self.n, spp, *stratum_contrasts(spp), out)
        return out


class CompiledFilm(Film):
    def store(self, part: ChunkPixels) -> None:
        self.store_moments(part)
        self.store_lights(part)
        self.store_data(part)
        self.count_nonfinite(*kfilm.store(
            part.pixels.astype(np.int64), part.spp, part.rgb, part.alpha, part.depth,
            part.normal, part.branches, part.rays, self.rgba, self.depth, self.normal,
            self.branches, self.rays, self.samples))


def albedo(table, material, uv, p, n, attribute=None) -> np.ndarray:
    """MaterialTable.albedo with the texture lookups and shader programs compiled."""
    rho = np.take(table.diffuse, material, axis=0)
    attr = None
    for i, texture in table.textures:
        if isinstance(texture, ShaderProgram):
            if attr is None:
                attr = knodes.hit_values_of(attribute, len(material))
            knodes.evaluate(material, i, uv, p, n, attr, texture.code, texture.consts,
                            texture.registers, texture.output, *texture.packed_images, rho)
            np.maximum(rho, 0.0, out=rho)     # a program may compute negative colours
        elif isinstance(texture, CheckerTexture):
            ktexture.checker(material, uv, i, texture.color1, texture.color2, texture.scale,
                             rho)
        else:
            ktexture.image(material, uv, i, texture.pixels, rho)
    return rho


def mesh_light_arrays(light, tree: bool = True) -> tuple:
    """The emissive triangles as core/kernels/light.py's `mesh` tuple (stand-ins for other
    lights): corners (T,9), radiance (T,3), unit normal (T,3), area·total/weight (T,), the
    CDF, the areas, the light tree's packed nodes and leaves (core/kernels/light_tree.py),
    and whether to pick by the tree."""
    if not isinstance(light, MeshLight):
        return (np.zeros((1, 9)), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), np.ones(1),
                np.zeros(1), np.zeros((2, 9)), np.zeros(1, np.int64), False)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(light.weight > 0, light.area * light.total / light.weight, 0.0)
    nodes, leaf = ((packed_nodes(light.tree), light.tree.leaf) if tree else
                   (np.zeros((2, 9)), np.zeros(1, np.int64)))
    return (np.ascontiguousarray(light.corners.reshape(-1, 9)), light.radiance,
            np.ascontiguousarray(light.normal), scale, light.cdf, light.area, nodes, leaf,
            tree)


def world_light_arrays(light) -> tuple:
    """The world light's environment as core/kernels/world_light.py's `world` tuple:
    pixels, row CDF, column CDFs, pixel probabilities, M⁻¹, M and the offset (stand-ins
    for a constant world and for other lights, so that one compiled kernel serves all)."""
    texture = light.texture if isinstance(light, WorldLight) else None
    if texture is None or light.uniform:
        pixels = texture.image.pixels if texture is not None else np.zeros((1, 1, 3))
        matrix, offset = ((texture.matrix, texture.offset) if texture is not None
                          else (np.eye(3), np.zeros(3)))
        return (_f64(pixels[..., :3]), np.ones(1), np.ones((1, 1)), np.ones((1, 1)),
                np.eye(3), _f64(matrix), _f64(offset))
    return (_f64(texture.image.pixels[..., :3]), light.row_cdf,
            np.ascontiguousarray(light.col_cdf), np.ascontiguousarray(light.pixel_p),
            _f64(light.inverse), _f64(texture.matrix), _f64(texture.offset))


def light_params(light) -> np.ndarray:
    """A light as the flat parameter vector core/kernels/light.py reads."""
    L = np.zeros(klight.PARAMS)
    put = lambda at, value: L.__setitem__(slice(at, at + np.size(value)), value)
    if isinstance(light, WorldLight):
        put(klight.TYPE, klight.WORLD)
        put(klight.COLOR, light.color)
        has_texture = light.texture is not None
        put(klight.POWER, light.texture.strength if has_texture else 0.0)
        put(klight.HAS_TEXTURE, float(has_texture))
        put(klight.UNIFORM_SPHERE, float(light.uniform))
        put(klight.DET, light.det if has_texture and not light.uniform else 1.0)
        return L
    if isinstance(light, MeshLight):
        put(klight.TYPE, klight.MESH)
        return L
    put(klight.COLOR, light.color)
    if isinstance(light, SunLight):
        put(klight.TYPE, klight.SUN)
        put(klight.DIR, light.direction)
        put(klight.POWER, light.strength)
        put(klight.SUN_COS_HALF, math.cos(light.angle / 2))
        return L
    put(klight.POS, light.position)
    put(klight.POWER, light.power)
    if isinstance(light, AreaLight):
        put(klight.TYPE, klight.AREA)
        put(klight.DIR, light.direction)
        put(klight.AXIS_U, light.axis_u)
        put(klight.AXIS_V, light.axis_v)
        put(klight.SIZE_X, light.size_x)
        put(klight.SIZE_Y, light.size_y)
        put(klight.DISK, float(light.shape in ("DISK", "ELLIPSE")))
        return L
    put(klight.RADIUS, light.radius)
    if isinstance(light, SpotLight):
        put(klight.TYPE, klight.SPOT)
        put(klight.DIR, light.direction)
        put(klight.COS_HALF, math.cos(light.spot_size / 2))
        put(klight.BLEND, light.blend)
    else:
        assert isinstance(light, PointLight), type(light)
        put(klight.TYPE, klight.POINT)
    return L


def lens_params(camera, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The thin lens as core/kernels/camera.py reads it: radius, focus distance, blades,
    rotation (radians); and the salts of its random-number dimensions."""
    lens = np.array([camera.aperture_radius, camera.focus_distance, camera.aperture_blades,
                     math.radians(camera.aperture_rotation)])
    salts = np.array([dimension_salt(dim, seed)
                      for dim in (DIM_LENS_U, DIM_LENS_V, DIM_LENS_PAIRING)], np.uint64)
    return lens, salts


def seen_params(lights, seen) -> tuple:
    """The lights rays can see, as core/kernels/seen.py reads them: parameter vectors,
    visibility per ray kind (K, 3) and radiance (K, 3)."""
    chosen = [lights[i] for i in seen]
    params = np.array([light_params(light) for light in chosen]).reshape(-1, klight.PARAMS)
    switches = np.array([[getattr(light, SWITCH[kind]) for kind in sorted(SWITCH)]
                         for light in chosen], dtype=np.bool_).reshape(-1, len(SWITCH))
    glow = np.array([seen_light_radiance(light) for light in chosen]).reshape(-1, 3)
    return params, switches, glow


class NumbaStages(NumpyStages):
    name = "numba"
    geometry_class = CompiledGeometry
    buffers_class = CompiledSampleBuffers
    film_class = CompiledFilm
    neighbour_contrast = staticmethod(kfilm.neighbour_contrast)

    def __init__(self, scene, settings, geometry, plan, window):
        super().__init__(scene, settings, geometry, plan, window)
        self.light_params = [light_params(light) for light in self.lights]
        self.mesh_arrays = [mesh_light_arrays(light, settings.mesh_light_picking == "tree")
                            for light in self.lights]
        self.world_arrays = [world_light_arrays(light) for light in self.lights]
        self.seen_params = seen_params(self.lights, plan.seen_lights)
        self.camera_salts = (dimension_salt(DIM_PIXEL_X, settings.seed),
                             dimension_salt(DIM_PIXEL_Y, settings.seed))
        self.lens = lens_params(scene.camera, settings.seed)

    def camera_rays(self, pixels, spp, stage=0) -> RayBatch:
        cam = self.camera
        x0, y0, x1, _ = self.window
        half_w, half_h = cam.view_half_extent
        first, total = self.sample_block if self.sample_block and not stage else (0, spp)
        stride = stratum_stride(total) if self.sample_block and not stage else 1
        o, d, tmax, key = kcamera.camera_rays(
            pixels.astype(np.int64), spp, first, total, stride,
            np.uint64(stage) << np.uint64(STAGE_BIT), x0, y0,
            x1 - x0, cam.width, cam.height, total == 1 and not stage,
            *map(np.uint64, self.camera_salts), cam.position,
            cam.forward, cam.right, cam.up, half_w, half_h, cam.shift_x, cam.shift_y,
            cam.projection == "perspective", cam.clip_start, cam.clip_end, *self.lens)
        return self._camera_batch(o, d, tmax, key)

    def escaped(self, buf, rays, hits) -> None:
        env = self.environment
        found = hits.found
        if not self.world.all_visible:     # rays whose switch is off count as if they hit
            found = np.ascontiguousarray(found | ~world_visible(self.world, rays))
        if env is not None:
            kenv.add_environment(buf.L, buf.n, rays.sample, rays.branch, rays.beta, found,
                                 np.ascontiguousarray(rays.d), env.matrix, env.offset,
                                 env.strength, env.image.pixels)
        elif np.any(self.world_color > 0):
            kfilm.add_world(buf.L, buf.n, rays.sample, rays.branch, rays.beta, found,
                            self.world_color)
        disc = self.world.sun_disc
        if disc is not None:
            kdisc.add_sun_disc(buf.L, buf.n, rays.sample, rays.branch, rays.beta, found,
                               np.ascontiguousarray(rays.kind), np.ascontiguousarray(rays.d),
                               _f64(disc.direction), disc.size, disc.elevation,
                               _f64(disc.bottom), _f64(disc.top))

    def _seen_radiance(self, rays, hits) -> np.ndarray:
        out = np.zeros((len(rays), 3))
        kseen.seen_radiance(*self.seen_params, rays.o, rays.d, rays.tmax, rays.kind,
                            rays.depth, hits.t, out)
        return out

    def compact(self, rays, idx) -> RayBatch:
        arrays = kbatch.compact(idx, rays.o, rays.d, rays.tmax, rays.beta, rays.sample,
                                rays.key, rays.depth, rays.branch, rays.kind, rays.media.stack)
        return RayBatch(*arrays[:-1], Media(arrays[-1]))

    def surface(self, rays, hits) -> ShadingPoints:
        surf = self.geometry.surface(hits, rays.o, rays.d, face=True)
        attribute = hit_values(self, hits, kernel=knodes.hit_colors)
        rho = albedo(self.table, surf.material, surf.uv, surf.p, surf.ns, attribute)
        self._perturb(hits, surf, surf.ng, surf.ns, rays.d, attribute)
        return ShadingPoints(p=surf.p, ng=surf.ng, ns=surf.ns, wo=-rays.d,
                             material=surf.material, albedo=rho, object_id=surf.object_id,
                             uv=surf.uv)

    perturb_ops = COMPILED_PERTURB_OPS

    def add_emitted(self, buf, rays, sp) -> None:
        t = self.table
        kfilm.add_emitted(buf.L, buf.n, rays.sample, rays.branch, rays.beta, sp.material,
                          sp.albedo, t.emission, t.ambient, t.ambient_is_albedo,
                          self.ambient_color)

    def _direct_light(self, sp, rays, li, generation) -> ShadowBatch:
        s, light, geometry = self.settings, self.lights[li], self.geometry
        world = isinstance(light, WorldLight)
        counts = klight.sample_counts(rays.beta, generation,
                                      s.world_samples if world else s.area_samples,
                                      light.has_extent)
        n = int(counts.sum())
        o, d, L = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        tmax = np.empty(n)
        sample = np.empty(n, np.int64)
        branch = np.empty(n, np.int8)
        glossy = np.empty((n if self.light_passes else 0, 3))
        salts = (np.uint64(dimension_salt(light_dimension(generation, li, axis), s.seed))
                 for axis in (0, 1))
        frames = geometry.offset_frames(sp.object_id, len(sp.p))
        lit = klight.direct_light(
            sp.p, sp.ng, sp.ns, np.ascontiguousarray(sp.wo), sp.albedo, sp.material, rays.key,
            rays.beta, rays.sample, rays.branch, counts, light.has_extent, *salts,
            s.light_sampler == "sobol",
            self.light_params[li], self.mesh_arrays[li], self.world_arrays[li],
            self.table.shiny, self.table.specular, self.table.shininess,
            self.plan.highlights and not world, self._rough_lobe_arrays(sp, rays, world),
            frames, geometry.offset_epsilon, SHADOW_END,
            o, d, tmax, L, sample, branch, glossy)
        return ShadowBatch(o[:lit], d[:lit], tmax[:lit], L[:lit], sample[:lit], branch[:lit],
                           glossy=glossy[:lit] if self.light_passes else None)

    def _rough_lobe_arrays(self, sp, rays, world: bool = False) -> tuple:
        """RoughLobeArrays: (on, rough per material, alpha, reflect, layer, η per point,
        F_ss, Fresnel model), of one type whether the GGX highlights are on or not; off for
        the world light, which lights the diffuse lobe only."""
        t = self.table
        lobes = None if world else self.rough_lobes(sp, rays)
        if lobes is None:
            eta, layer = np.ones(len(sp.p)), t.fresnel_reflect
        else:
            eta, layer = lobes.eta, np.ascontiguousarray(lobes.layer)
        return (lobes is not None, t.rough, t.alpha, t.reflect, layer, eta, t.fss,
                _FRESNEL[self.settings.fresnel])

    def spawn(self, rays, sp) -> RayBatch | None:
        k = len(rays)
        w_r, w_t, eta = np.empty((k, 3)), np.empty((k, 3)), np.empty(k)
        count_r, count_t = np.empty(k, np.int64), np.empty(k, np.int64)
        beyond = np.full((k, rays.media.stack.shape[1]), -1, np.int32)
        table, plan, s = self.table, self.plan, self.settings
        d = np.ascontiguousarray(rays.d)
        n_r, n_t = kspawn.split(d, rays.beta, rays.depth, rays.media.stack, sp.p, sp.ng,
                                sp.ns, sp.material, table.reflect, table.fresnel_reflect,
                                table.transmit, table.ior, table.clear, table.alpha,
                                plan.max_depth, plan.refraction, _FRESNEL[s.fresnel],
                                s.cutoff, s.glossy_samples, w_r, w_t, eta, beyond, count_r,
                                count_t)
        n = n_r + n_t
        if not n:
            return None
        out = RayBatch(np.empty((n, 3)), np.empty((n, 3)), np.full(n, np.inf),
                       np.empty((n, 3)), np.empty(n, np.int64), np.empty(n, np.uint64),
                       np.empty(n, np.int32), np.empty(n, np.int8), np.empty(n, np.int8),
                       Media(np.empty((n, beyond.shape[1]), np.int32)))
        written = kspawn.emit(
            d, sp.p, sp.ng, sp.ns, rays.sample, rays.key, rays.depth, rays.branch,
            rays.media.stack, w_r, w_t, eta, beyond, count_r, count_t, sp.material, rays.beta,
            table.reflect, table.fresnel_reflect, table.transmit, table.clear,
            plan.refraction, table.alpha, table.fss, _FRESNEL[s.fresnel], self.glossy_salts,
            self.geometry.offset_frames(sp.object_id, len(sp.p)), self.geometry.offset_epsilon,
            out.o, out.d, out.beta, out.sample, out.key, out.depth, out.branch, out.kind,
            out.media.stack)
        # Rough samples that left on the wrong side of the surface were not written.
        return out if written == n else (out.take(slice(0, written)) if written else None)

    @cached_property
    def glossy_salts(self) -> np.ndarray:
        return glossy_salts(self.plan.max_depth, self.settings.seed)
