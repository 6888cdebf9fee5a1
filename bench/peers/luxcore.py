"""A core.Scene as a LuxCore scene (pyluxcore, the engine BlendLuxCore renders with), set up
in the Whitted domain, for bench/peers/peers.py.

The Whitted domain is what Cycles computes with no diffuse bounces and no caustics
(tests/support/cycles_domain.py): direct light at every diffuse surface, perfect mirror
reflection and refraction, nothing bounced off a diffuse surface. In LuxCore's PATHCPU:

- Depths. LuxCore does no direct light at a path's last vertex unless it is also the
  first (src/slg/engines/pathtracer.cpp), so a diffuse depth of 1 would leave every
  diffuse surface seen in a mirror or through glass black. The diffuse depth is 2: a
  diffuse vertex gets direct light, the one diffuse bounce it then samples ends at the
  next vertex without direct light (no diffuse interreflection), and adds only what it
  hits that emits (the world, through MIS). Whitted's max_depth D (specular bounces after
  the camera ray) is a specular depth of D + 1 (the vertex at depth D + 1 is LuxCore's last,
  where a mirror or glass ends black, as Whitted's spawn stops at depth D), glossy the
  same, and a total of D + 2, so that a diffuse surface behind D specular bounces is still
  lit. Russian roulette never starts (its depth, 3, counts diffuse and glossy vertices).
- Caustics. The path tracer cannot hit point, spot or sun lights (they are delta lights),
  so no caustic of them is ever drawn; light tracing (path.hybridbackforward) and the
  PhotonGI caches stay off. What remains is the world light reaching a diffuse surface
  through a mirror or glass after its one diffuse bounce. `CAUSTIC_FILTER` turns on
  LuxCore's own caustic filter (path.hybridbackforward with partition 1, so that no light
  path is ever traced, only eye paths), which drops those paths where the diffuse surface
  is the camera's first hit (EyePathInfo::IsCausticPath); behind a mirror they stay. On
  the terrain (a mirror ball over a sunlit ground under a bright sky) it takes 0.1 % of
  the mean, all under the ball.
- Light units, numerically checked by tests/bench/test_luxcore.py and `luxcore_check.py`:
  point: LuxCore `point` with `power` 0, so its emitted factor is gain · color and its
  radiant intensity gain · color / 4π (pointlight.cpp); gain = P [W] gives
  E = P / (4π d²), Whitted's and Cycles' point light of power P. (power = P, efficiency 1,
  normalizebycolor false is the same number.)
  sun: `sharpdistant`, whose irradiance at normal incidence is gain · color (its direct
  pdf is 1, sharpdistantlight.cpp); gain = S [W/m²]. (`sun` is a physical sun and sky
  and `distant` with theta 0 spreads gain over a cone of 2·10⁻⁷ sr: neither fits.)
  spot: LuxCore's own `spot` falls off as ((cos − cos_outer)/(cos_inner − cos_outer))⁴ and
  its intensity grows as 1/cos away from the axis, so a spot is a `mappoint` light whose
  image map is Whitted's (Cycles') smoothstep cone, with its gain scaled by LuxCore's own
  normalisation of the map (`_spot_gain`).
  world: `constantinfinite` of radiance = the world colour: the background, and light on
  diffuse surfaces that is shadowed, as Cycles' world light is.
- Materials: diffuse → matte (kd, or a checkerboard2d texture on the same uv), mirror →
  mirror (kr = reflect, no Fresnel, as Whitted's metals), glass → glass (kr = kt = the
  transmit colour, interior IOR = Whitted's IOR, exterior 1: reflection kr·F and
  transmission kt·(1 − F) with exact dielectric Fresnel, as Whitted), diffuse + reflect →
  mix of matte and mirror scaled so that they add.
  Glass shadows: Whitted's default "filtered" shadows pass shadow rays straight through
  glass, times transmit · (1 − F) at each crossing; LuxCore's `transparency.shadow` is one
  colour per crossing, so it is transmit · (1 − F(normal incidence)), and Whitted's are
  darker where shadow rays cross glass at a slant (LuxCore's image is 0.3 % brighter on
  the three spheres, 1.5 % on the glass stack). "opaque" sets none (Cycles' domain).
- The seed's specular highlight (a normalised Blinn-Phong lobe lit only by the lights)
  has no LuxCore equivalent: glossy materials reflect everything around them and need
  glossy paths, so highlights are left out, and `notes` says so; luxcore_check.py
  measures what they weigh in Whitted's image.
- Geometry: LuxCore has no analytic sphere or infinite plane. A sphere is a smooth
  uv-sphere mesh of MESH_SPHERE segments (three_spheres_mesh's, scenes.py), a plane a
  64 × 64 grid of quads reaching 2·10⁴ units from the camera's foot, whose edge lies
  height / 2·10⁴ radians below the infinite plane's horizon (under 0.02° for the bundled
  cameras: less than a pixel). Meshes are binary PLY files, one per mesh and material.
- Camera and film: LuxCore's field of view spans the image's longer side, Whitted's its
  height; LuxCore's raster row is one above the film row its sample lands in, so the
  screen window moves down a pixel (`camera`). A one-pixel box (filter NONE), Sobol
  without adaptive sampling, no tone mapping: the RGB output is linear radiance, flipped
  so that row 0 is the top, as core.render's image.
- Light sampling: LuxCore picks one light per vertex, LOG_POWER by default (its own
  default); UNIFORM was 10-20 % less noisy on three_spheres and glass_stack at 32 spp.

Run as a script it is the worker peers.py times as a whole process (pyluxcore loads TBB's
malloc proxy into its process, which would also change the allocator Whitted runs on):

    .venv/bin/python bench/peers/luxcore.py three_spheres --width 480 --height 270 --spp 16
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pickle
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from core.reference.shapes import plane_basis  # noqa: E402
from core.scene.generators import uv_sphere  # noqa: E402
from bench.peers.scenes import MESH_SPHERE  # noqa: E402

PLANE_EXTENT = 2.0e4            # half the side of the quad grid that stands for a plane
PLANE_CELLS = 64
CHECKER_BIAS = 1e-6             # as core's CheckerTexture.lookup
SPOT_MAP = (8, 2048)            # the spot's image map: phi × theta texels
SPHERICAL_RES = (512, 256)      # LuxCore's SampleableSphericalFunction grid (sphericalfunction.h)
CAUSTIC_FILTER = True
SHADOWS = ("filtered", "opaque")


def available() -> bool:
    """Whether pyluxcore can be imported, without importing it here."""
    import importlib.util
    return importlib.util.find_spec("pyluxcore") is not None


def _v(x) -> str:
    return " ".join(f"{float(c):.9g}" for c in np.ravel(x))


@dataclass
class Converted:
    """A scene as LuxCore properties text, the PLY files it names, the image maps to define
    in memory, and what could not be mapped exactly."""
    text: list[str] = field(default_factory=list)
    image_maps: dict = field(default_factory=dict)     # name -> (H, W, 3) float32
    notes: list[str] = field(default_factory=list)
    triangles: int = 0

    def add(self, line: str) -> None:
        self.text.append(line)


# -- geometry -------------------------------------------------------------------------------
def write_ply(path: Path, vertices, triangles, normals=None, uvs=None) -> None:
    """A binary little-endian PLY as LuxCore's reader takes it (x y z, nx ny nz, s t)."""
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    if uvs is not None:
        fields += [("s", "<f4"), ("t", "<f4")]
    vert = np.empty(len(vertices), dtype=fields)
    vert["x"], vert["y"], vert["z"] = np.asarray(vertices, np.float64).T
    if normals is not None:
        vert["nx"], vert["ny"], vert["nz"] = np.asarray(normals, np.float64).T
    if uvs is not None:
        vert["s"], vert["t"] = np.asarray(uvs, np.float64).T
    face = np.empty(len(triangles), dtype=[("n", "u1"), ("i", "<i4", 3)])
    face["n"] = 3
    face["i"] = triangles
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(vert)}"]
    header += [f"property float {name}" for name, _ in fields]
    header += [f"element face {len(face)}", "property list uchar int vertex_indices",
               "end_header"]
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(vert.tobytes())
        f.write(face.tobytes())


def plane_grid(point, normal, centre):
    """A plane as a grid of quads around `centre` (projected onto it): vertices, triangles
    (wound so that the face normal is the plane's), normals and Whitted's plane uv."""
    n = np.asarray(normal, float)
    tu, tv = plane_basis(n)
    p0 = np.asarray(point, float)
    c = np.asarray(centre, float)
    c = c - ((c - p0) @ n) * n
    ticks = np.linspace(-PLANE_EXTENT, PLANE_EXTENT, PLANE_CELLS + 1)
    a, b = np.meshgrid(ticks, ticks, indexing="ij")
    verts = c + a.reshape(-1, 1) * tu + b.reshape(-1, 1) * tv
    rel = verts - p0
    uvs = np.stack([rel @ tu, rel @ tv], axis=1)
    k = PLANE_CELLS + 1
    i, j = np.meshgrid(np.arange(PLANE_CELLS), np.arange(PLANE_CELLS), indexing="ij")
    q00 = (i * k + j).ravel()
    q10, q01, q11 = q00 + k, q00 + 1, q00 + k + 1
    # tu × tv = n, so (00, 10, 11) runs counter-clockwise seen from the normal's side.
    tris = np.concatenate([np.stack([q00, q10, q11], 1), np.stack([q00, q11, q01], 1)])
    return verts, tris.astype(np.int32), np.broadcast_to(n, verts.shape), uvs


def _shape(out: Converted, work: Path, name: str, material: str, vertices, triangles,
           normals=None, uvs=None) -> None:
    path = work / f"{name}.ply"
    write_ply(path, vertices, triangles, normals, uvs)
    out.add(f"scene.shapes.{name}.type = mesh")
    out.add(f'scene.shapes.{name}.ply = "{path}"')
    out.add(f"scene.objects.{name}.shape = {name}")
    out.add(f"scene.objects.{name}.material = {material}")
    out.triangles += len(triangles)


def geometry(scene: core.Scene, out: Converted, work: Path) -> None:
    for k, mesh in enumerate(scene.meshes):
        for mat in np.unique(mesh.materials):
            tris = mesh.triangles[mesh.materials == mat]
            used, local = np.unique(tris, return_inverse=True)
            pick = (lambda a: None if a is None else np.asarray(a)[used])
            _shape(out, work, f"mesh{k}_{mat}", f"m{mat}", mesh.vertices[used],
                   local.reshape(-1, 3), pick(mesh.normals), pick(mesh.uvs))
    for k, s in enumerate(scene.spheres):
        v, t, n, uv = uv_sphere(s.center, s.radius, *MESH_SPHERE)
        _shape(out, work, f"sphere{k}", f"m{s.material}", v, t, n, uv)
    if scene.spheres:
        out.notes.append(f"analytic spheres are {MESH_SPHERE[0]}x{MESH_SPHERE[1]} smooth "
                         f"uv-sphere meshes")
    for k, p in enumerate(scene.planes):
        _shape(out, work, f"plane{k}", f"m{p.material}",
               *plane_grid(p.point, p.normal, scene.camera.position))


# -- materials ------------------------------------------------------------------------------
def _fresnel0(ior: float) -> float:
    return ((ior - 1.0) / (ior + 1.0)) ** 2


def material(out: Converted, i: int, m: core.Material, shadows: str) -> None:
    name = f"scene.materials.m{i}"
    label = m.name or f"material {i}"
    unsupported = []
    if m.roughness > 0:
        unsupported.append("roughness")
    if np.any(m.emission > 0):
        unsupported.append("emission")
    if np.any(m.fresnel_reflect > 0):
        unsupported.append("fresnel_reflect")
    if m.normal is not None:
        unsupported.append("a normal map or bump")
    if m.texture is not None and not isinstance(m.texture, core.CheckerTexture):
        unsupported.append(f"a {type(m.texture).__name__}")
    if unsupported:
        raise NotImplementedError(f"LuxCore export: {label} has {', '.join(unsupported)}, "
                                  f"which this converter does not map")
    if np.any(m.specular > 0):
        out.notes.append(f"{label}: specular highlight left out (no LuxCore equivalent)")
    diffuse = _v(m.diffuse)
    if isinstance(m.texture, core.CheckerTexture):
        t = m.texture
        tex = f"scene.textures.t{i}"
        out.add(f"{tex}.type = checkerboard2d")
        out.add(f"{tex}.texture1 = {_v(t.color1)}")
        out.add(f"{tex}.texture2 = {_v(t.color2)}")
        out.add(f"{tex}.mapping.type = uvmapping2d")
        out.add(f"{tex}.mapping.uvscale = {t.scale:.9g} {t.scale:.9g}")
        out.add(f"{tex}.mapping.uvdelta = {CHECKER_BIAS:g} {CHECKER_BIAS:g}")
        diffuse = f"t{i}"
    has_diffuse = m.texture is not None or np.any(m.diffuse > 0)
    if np.any(m.transmit > 0):
        if has_diffuse or np.any(m.reflect > 0):
            out.notes.append(f"{label}: glass drops its diffuse and mirror parts")
        out.add(f"{name}.type = glass")
        out.add(f"{name}.kr = {_v(m.transmit)}")
        out.add(f"{name}.kt = {_v(m.transmit)}")
        out.add(f"{name}.interiorior = {m.ior:.9g}")
        out.add(f"{name}.exteriorior = 1")
        if shadows == "filtered":
            out.add(f"{name}.transparency.shadow = "
                    f"{_v(m.transmit * (1.0 - _fresnel0(m.ior)))}")
    elif np.any(m.reflect > 0) and has_diffuse:
        # mix: (1 − a)·matte(kd') + a·mirror(kr'), with kd' = kd/(1 − a), kr' = kr/a adds
        # the two lobes; a splits them by weight so that kd' and kr' stay ≤ 1 when they can.
        kd = float(np.max(m.diffuse)) if m.texture is None else 1.0
        kr = float(np.max(m.reflect))
        a = kr / (kd + kr)
        out.add(f"{name}_matte.type = matte")
        if m.texture is None:
            out.add(f"{name}_matte.kd = {_v(m.diffuse / (1 - a))}")
        else:
            out.add(f"scene.textures.t{i}s.type = scale")
            out.add(f"scene.textures.t{i}s.texture1 = t{i}")
            out.add(f"scene.textures.t{i}s.texture2 = {1 / (1 - a):.9g}")
            out.add(f"{name}_matte.kd = t{i}s")
        out.add(f"{name}_mirror.type = mirror")
        out.add(f"{name}_mirror.kr = {_v(m.reflect / a)}")
        out.add(f"{name}.type = mix")
        out.add(f"{name}.material1 = m{i}_matte")
        out.add(f"{name}.material2 = m{i}_mirror")
        out.add(f"{name}.amount = {a:.9g}")
    elif np.any(m.reflect > 0):
        out.add(f"{name}.type = mirror")
        out.add(f"{name}.kr = {_v(m.reflect)}")
    else:
        out.add(f"{name}.type = matte")
        out.add(f"{name}.kd = {diffuse}")


# -- lights ---------------------------------------------------------------------------------
def _frame(direction) -> np.ndarray:
    """A rotation whose third column is `direction`."""
    w = np.asarray(direction, float) / np.linalg.norm(direction)
    helper = np.array([1.0, 0, 0]) if abs(w[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(helper, w)
    u /= np.linalg.norm(u)
    return np.stack([u, np.cross(w, u), w], axis=1)


def spot_profile(light: core.SpotLight, theta: np.ndarray) -> np.ndarray:
    """Whitted's (Cycles') spot attenuation at angle theta from the spot's axis."""
    cos_half = math.cos(light.spot_size / 2)
    cos_a = np.cos(theta)
    if light.blend == 0:
        return (cos_a > cos_half).astype(np.float64)
    x = np.clip((cos_a - cos_half) / (light.blend * (1 - cos_half)), 0.0, 1.0)
    return x * x * (3 - 2 * x)


def spot_map(light: core.SpotLight) -> np.ndarray:
    """(H, W, 3) texels over theta (rows, from the spot's axis) × phi (columns)."""
    w, h = SPOT_MAP
    theta = math.pi * (np.arange(h) + 0.5) / h
    f = spot_profile(light, theta).astype(np.float32)
    return np.repeat(np.repeat(f[:, None, None], w, axis=1), 3, axis=2)


def _spot_gain(texels: np.ndarray) -> float:
    """LuxCore's mappoint light gives intensity gain · f(ω) / (4π · A), with A = 4π times
    the sin-weighted mean of f over a 512 × 256 grid of the map, read bilinearly
    (MapPointLight::Illuminate, SampleableSphericalFunction). Whitted's spot is
    P · f(ω) / 4π, so gain = P · A; this returns A, computed as LuxCore does."""
    h = texels.shape[0]
    xres, yres = SPHERICAL_RES
    v = (np.arange(yres) + 0.5) / yres
    t = v * h - 0.5
    t0 = np.floor(t).astype(int)
    dt = t - t0
    col = texels[:, 0, 0].astype(np.float64)
    value = (1 - dt) * col[t0 % h] + dt * col[(t0 + 1) % h]
    weight = np.sin(math.pi * v)
    return 4 * math.pi * float(np.sum(value * weight) / np.sum(weight))


def light(out: Converted, k: int, l) -> None:
    name = f"scene.lights.l{k}"
    if isinstance(l, core.SunLight):
        out.add(f"{name}.type = sharpdistant")
        out.add(f"{name}.direction = {_v(l.direction)}")
        out.add(f"{name}.color = {_v(l.color)}")
        out.add(f"{name}.gain = {_v([l.strength] * 3)}")
    elif isinstance(l, core.SpotLight):
        if l.radius > 0:
            out.notes.append(f"light {k}: the spot's radius is left out (hard shadows)")
        texels = spot_map(l)
        out.image_maps[f"spot{k}"] = texels
        frame = _frame(l.direction)
        m = np.eye(4)
        m[:3, :3] = frame
        m[:3, 3] = l.position
        out.add(f"{name}.type = mappoint")
        out.add(f"{name}.mapfile = spot{k}")
        out.add(f"{name}.position = 0 0 0")
        out.add(f"{name}.transformation = {_v(m.T)}")    # column by column
        out.add(f"{name}.color = {_v(l.color)}")
        out.add(f"{name}.gain = {_v([l.power * _spot_gain(texels)] * 3)}")
        out.add(f"{name}.power = 0")
    elif isinstance(l, core.PointLight):
        if l.radius > 0:
            out.notes.append(f"light {k}: the point light's radius is left out (hard shadows)")
        out.add(f"{name}.type = point")
        out.add(f"{name}.position = {_v(l.position)}")
        out.add(f"{name}.color = {_v(l.color)}")
        out.add(f"{name}.gain = {_v([l.power] * 3)}")
        out.add(f"{name}.power = 0")
    else:
        raise NotImplementedError(f"LuxCore export: {type(l).__name__} is not mapped")


def camera(out: Converted, cam: core.Camera) -> None:
    if cam.projection != "perspective" or cam.shift_x or cam.shift_y or cam.has_lens:
        raise NotImplementedError("LuxCore export: only a pinhole perspective camera "
                                  "without shift is mapped")
    # LuxCore's field of view spans the longer side of the image (its screen window is
    # [-1, 1] along that side: ProjectiveCamera::Update), Whitted's the height.
    fov = math.degrees(2 * math.atan(math.tan(math.radians(cam.fov_y) / 2)
                                     * max(cam.width, cam.height) / cam.height))
    out.add("scene.camera.type = perspective")
    out.add(f"scene.camera.lookat.orig = {_v(cam.position)}")
    out.add(f"scene.camera.lookat.target = {_v(cam.position + cam.forward)}")
    out.add(f"scene.camera.up = {_v(cam.up)}")
    out.add(f"scene.camera.fieldofview = {fov:.9g}")
    # LuxCore's raster y is filmHeight - filmY - 1 (PerspectiveCamera::GenerateRay), one
    # pixel above the film row its sample lands in: the screen window moves down by a
    # pixel so that every row sees what Whitted's row does.
    frame = cam.width / cam.height
    x1, y1 = (frame, 1.0) if frame < 1 else (1.0, 1.0 / frame)
    step = 2 * y1 / cam.height
    out.add(f"scene.camera.screenwindow = {-x1:.9g} {x1:.9g} {-y1 - step:.9g} {y1 - step:.9g}")


def convert(scene: core.Scene, work: Path, shadows: str = "filtered") -> Converted:
    """The LuxCore scene of `scene`; its PLY files go to the folder `work`."""
    if shadows not in SHADOWS:
        raise ValueError(f"shadows must be one of {SHADOWS}, got {shadows!r}")
    out = Converted()
    camera(out, scene.camera)
    for i, m in enumerate(scene.materials):
        material(out, i, m, shadows)
    geometry(scene, out, work)
    for k, l in enumerate(scene.lights):
        light(out, k, l)
    if scene.world.texture is not None:
        raise NotImplementedError("LuxCore export: an environment texture is not mapped")
    if np.any(scene.world.color > 0):
        out.add("scene.lights.world.type = constantinfinite")
        out.add(f"scene.lights.world.color = {_v(scene.world.color)}")
        out.add("scene.lights.world.gain = 1 1 1")
        out.notes.append("the world lights diffuse surfaces with shadows (Cycles), not "
                         "Whitted's unshadowed ambient term")
    return out


def config_text(width: int, height: int, max_depth: int, threads: int, spp: int | None,
                halt_time: float | None, seed: int = 1,
                light_strategy: str = "LOG_POWER",
                caustic_filter: bool = CAUSTIC_FILTER) -> list[str]:
    lines = ["renderengine.type = PATHCPU", f"renderengine.seed = {seed}",
             "sampler.type = SOBOL", "sampler.sobol.adaptive.strength = 0",
             f"native.threads.count = {threads}",
             f"film.width = {width}", f"film.height = {height}",
             "film.filter.type = NONE",
             "film.imagepipelines.0.0.type = TONEMAP_LINEAR",
             "film.imagepipelines.0.0.scale = 1",
             f"lightstrategy.type = {light_strategy}",
             f"path.pathdepth.total = {max_depth + 2}",
             "path.pathdepth.diffuse = 2",
             f"path.pathdepth.glossy = {max_depth + 1}",
             f"path.pathdepth.specular = {max_depth + 1}",
             "path.clamping.variance.maxvalue = 0",
             "path.forceblackbackground.enable = 0",
             f"batch.haltspp = {spp or 0}",
             f"batch.halttime = {halt_time or 0}"]
    if caustic_filter:
        lines += ["path.hybridbackforward.enable = 1", "path.hybridbackforward.partition = 1"]
    else:
        lines += ["path.hybridbackforward.enable = 0"]
    return lines


# -- rendering ------------------------------------------------------------------------------
_LOG: list[str] = []


def _pyluxcore():
    import pyluxcore
    if not getattr(_pyluxcore, "ready", False):
        pyluxcore.Init(_LOG.append)
        _pyluxcore.ready = True
    return pyluxcore


def render(scene: core.Scene, max_depth: int, *, spp: int | None = 16,
           halt_time: float | None = None, threads: int = 2, shadows: str = "filtered",
           seed: int = 1, light_strategy: str = "LOG_POWER",
           caustic_filter: bool = CAUSTIC_FILTER,
           work: Path | None = None) -> tuple[np.ndarray, dict]:
    """LuxCore's image of `scene`: (H, W, 3) float32 linear radiance, row 0 at the top,
    after `spp` samples per pixel or `halt_time` seconds (LuxCore checks its halt
    conditions between passes, so it may go a little past either: "spp" says how far);
    and timings, notes and LuxCore's version.

    In this process: see render_process for why that process should do nothing else."""
    if not spp and not halt_time:
        raise ValueError("give spp or halt_time")
    lux = _pyluxcore()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=work) as tmp:
        converted = convert(scene, Path(tmp), shadows)
        t_convert = time.perf_counter()
        lscene = lux.Scene()
        for name, texels in converted.image_maps.items():
            h, w, _ = texels.shape
            lscene.DefineImageMap(name, np.ascontiguousarray(texels, np.float32), 1.0, 3, w, h)
        props = lux.Properties()
        props.SetFromString("\n".join(converted.text))
        lscene.Parse(props)
        cfg = lux.Properties()
        cam = scene.camera
        cfg.SetFromString("\n".join(config_text(cam.width, cam.height, max_depth, threads,
                                                spp, halt_time, seed, light_strategy,
                                                caustic_filter)))
        config = lux.RenderConfig(cfg, lscene)
        session = lux.RenderSession(config)
        t_parse = time.perf_counter()
        session.Start()             # scene preprocessing (BVH, lights) happens here too
        t_started = time.perf_counter()
        while not session.HasDone():
            time.sleep(0.02)
            session.UpdateStats()
        t_done = time.perf_counter()
        session.UpdateStats()
        stats = session.GetStats()
        passes = stats.Get("stats.renderengine.pass").GetInt()
        film = session.GetFilm()
        w, h = film.GetWidth(), film.GetHeight()
        buf = np.zeros((h, w, 3), np.float32)
        film.GetOutputFloat(lux.FilmOutputType.RGB, buf, 0, False)
        session.Stop()
        t_end = time.perf_counter()
    return np.ascontiguousarray(buf[::-1]), {
        "seconds": {"convert": t_convert - start, "parse": t_parse - t_convert,
                    "start": t_started - t_parse, "render": t_done - t_started,
                    "total": t_end - start},
        "spp": passes, "triangles": converted.triangles, "notes": converted.notes,
        "version": lux.Version()}


def render_process(scene: core.Scene | str, max_depth: int | None = None, *,
                   size: tuple[int, int] | None = None, spp: int | None = 16,
                   halt_time: float | None = None, threads: int = 2,
                   shadows: str = "filtered", seed: int = 1,
                   light_strategy: str = "LOG_POWER",
                   timeout: float = 3600) -> tuple[np.ndarray, dict, float]:
    """render(), in a Python process of its own (this file's worker), the way peers.py
    times it: `scene` is a bundled scene's name (loaded in that process, at `size`) or a
    core.Scene (pickled for it, at its own resolution). Returns the image, the worker's
    timings and notes, and the whole process's wall time.

    Keep pyluxcore out of any process that goes on to do other work: importing it loads
    TBB's malloc proxy, and memory allocated before then and freed after has aborted
    such a process ("free(): invalid pointer")."""
    import subprocess
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "image.npy"
        cmd = [sys.executable, str(Path(__file__).resolve())]
        if isinstance(scene, str):
            w, h = size or (480, 270)
            cmd += [scene, "--width", str(w), "--height", str(h)]
        else:
            src = Path(tmp) / "scene.pickle"
            with open(src, "wb") as f:
                pickle.dump((scene, {} if max_depth is None else {"max_depth": max_depth}), f)
            cmd += [str(src)]
        if max_depth is not None:
            cmd += ["--max-depth", str(max_depth)]
        if halt_time:
            cmd += ["--halt-time", str(halt_time)]
        else:
            cmd += ["--spp", str(spp)]
        cmd += ["--threads", str(threads), "--shadows", shadows, "--seed", str(seed),
                "--light-strategy", light_strategy, "--out", str(out)]
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        wall = time.perf_counter() - start
        if done.returncode != 0 or not out.exists():
            raise RuntimeError(f"LuxCore worker failed ({done.returncode}): "
                               f"{(done.stderr or done.stdout)[-2000:]}")
        info = json.loads(done.stdout.strip().splitlines()[-1])
        return np.load(out), info, wall


class _CoreUnpickler(pickle.Unpickler):
    """Reads a scene pickled where this checkout is imported as the add-on `whitted` (a
    Blender process: the accuracy headline's export of the demo) as this process's `core`,
    so that the converter's isinstance checks see its own classes."""

    def find_class(self, module: str, name: str):
        if module == "whitted.core" or module.startswith("whitted.core."):
            module = module[len("whitted."):]
        return super().find_class(module, name)


def main(argv=None) -> None:
    """The worker: load a bundled scene, render it, print one JSON line of timings and
    write the image (.npy, linear) where --out says."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", help="a bundled scene (bench/peers/scenes.py), a scene file, or "
                    "a .pickle of (core.Scene, its render defaults) at its own resolution")
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=270)
    ap.add_argument("--spp", type=int, default=None)
    ap.add_argument("--halt-time", type=float, default=None)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--max-depth", type=int, default=None, help="the scene file's by default")
    ap.add_argument("--shadows", choices=SHADOWS, default="filtered")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--light-strategy", default="LOG_POWER",
                    help="LuxCore's lightstrategy.type: LOG_POWER (its default), POWER, UNIFORM")
    ap.add_argument("--caustic-filter", type=int, choices=(0, 1), default=int(CAUSTIC_FILTER),
                    help="LuxCore's caustic filter (hybridbackforward, partition 1)")
    ap.add_argument("--out", type=Path, default=None, help="where the .npy image goes")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    from bench.peers.scenes import SCENES, load
    if args.scene in SCENES:
        scene, defaults = load(args.scene, args.width, args.height)
    elif args.scene.endswith(".pickle"):
        # (core.Scene, RenderSettings defaults) pickled by the caller, resolution and all
        # (luxcore_check.py's variants, tests/bench/test_luxcore.py's scenes).
        with open(args.scene, "rb") as f:
            scene, defaults = _CoreUnpickler(f).load()
    else:
        from core.io.scenefile import load_scene_with_settings
        scene, defaults = load_scene_with_settings(args.scene)
        scene.camera = scene.camera.with_resolution(args.width, args.height)
    depth = (args.max_depth if args.max_depth is not None
             else defaults.get("max_depth", core.RenderSettings().max_depth))
    t_load = time.perf_counter() - start
    image, info = render(scene, depth, spp=args.spp if args.spp or args.halt_time else 16,
                         halt_time=args.halt_time, threads=args.threads,
                         shadows=args.shadows, seed=args.seed,
                         light_strategy=args.light_strategy,
                         caustic_filter=bool(args.caustic_filter))
    info["seconds"]["load"] = t_load
    info["seconds"]["in_process"] = time.perf_counter() - start
    info["max_depth"] = depth
    if args.out is not None:
        np.save(args.out, image)
    print(json.dumps(info), flush=True)
    # LuxCore's threads may still call the log handler while the interpreter shuts down,
    # which aborts Python; nothing is left to flush.
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
