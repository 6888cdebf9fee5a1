"""The render budget: peak memory estimated before any work, held under a limit.

The estimate is a sum of parts measured with peak RSS on three_spheres.json (mirror, glass,
two lights, depth 8) plus an area light, on this machine (bench/robustness/robustness.py prints the
estimate beside the measured peak for several settings):

- the film (core/wavefront/film.py): 20 bytes per pixel for the colour and sample counts, 4 for
  depth, 12 for normals, 36 for the effect passes, 4 for ray counts, 24 for the samples'
  moments (the error pass), by the passes kept (all, 100, unless render() is told
  otherwise); with all kept, as the CLI does, ~50 more while an 8-bit PNG is encoded;
- each thread's chunk in flight, for the wavefront of rays, their hits, shading points and
  children: 560–790 bytes per ray measured with the NumPy back end (800 taken), 400–550
  with the compiled one (600 taken); and for each area-light shadow sample, since every
  shading point's area samples are traced together, 290–350 bytes per ray (NumPy; 360
  taken) or ~60 (compiled; 80 taken);
- the geometry: Embree's BVH and our copies, ~150 bytes per triangle of the unique meshes,
  and per instance (core/scene/instances.py) its transform and values plus Embree's
  instance geometry, INSTANCE_BYTES (~900 measured); the NumPy reference flattens
  instances, so there every drawn triangle counts;
- the textures: each decoded image once however many materials use it (float32, 4 bytes
  a channel), and for the compiled back end the float64 copy each shader program packs
  its images into (core/nodes/program.py packed_images, 8 bytes a channel). The decoded
  images are in the resident set already when the budget is checked, so they are taken
  out of "what the process holds" rather than counted twice;
- what the process holds already (its resident set now: the interpreter, the libraries,
  the scene, in Blender all of Blender), plus ~64 MiB when the compiled kernels
  (core/kernels/compiled.py) are yet to be loaded, and a 32 MiB margin.

When the estimate is over the limit, the chunk size is lowered until it fits (the image is
the same at any chunk size) and a BudgetWarning says so; when even the smallest chunk does
not fit, SettingsError names the knob to lower.
"""
from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import BudgetWarning, SettingsError
from ..scene.emitters import scene_lights
from ..settings import RenderSettings
from ..wavefront.film import NAMED_PASSES
from .backend import backend_name

BASE_BYTES = 64 * 2**20         # the process, where its resident set cannot be read
KERNEL_BYTES = 64 * 2**20       # Numba's compiled kernels, loaded on the first render
MARGIN_BYTES = 32 * 2**20
FILM_BYTES = {"colour": 20, "depth": 4, "normal": 12, "effects": 36, "rays": 4, "error": 24,
              # Cycles' light passes: 9 raw rows and 3 colours, float32; the position
              "light": 144, "position": 12,
              # Cycles' data passes (core/wavefront/data_passes.py): mist, the two indices, uv
              "mist": 4, "index": 8, "uv": 12, "ao": 4}
PNG_BYTES_PER_PIXEL = 50
RAY_BYTES = {"numpy": 800, "numba": 600}               # by back end (core/integrator/backend.py)
SHADOW_SAMPLE_BYTES = {"numpy": 360, "numba": 80}
TRIANGLE_BYTES = 150
# An instance's columns (core/scene/instances.py), the compiled geometry's arrays and
# Embree's instance geometry with its share of the top-level BVH: ~900 bytes measured
# (RSS growth over 200,000 instances of a small mesh, CompiledGeometry built).
INSTANCE_BYTES = 1000
MIN_CHUNK_SIZE = 1024
DEFAULT_SHARE = 0.75            # of physical memory, when no limit is given
GiB = 2**30


def size_text(n: int) -> str:
    return f"{n / GiB:.2f} GiB" if n >= GiB else f"{n / 2**20:.0f} MiB"


def physical_memory() -> int | None:
    """Bytes of RAM this process may use: the machine's, or its cgroup's if lower."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return None
    try:
        cgroup = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if cgroup.isdigit():
            total = min(total, int(cgroup))
    except OSError:
        pass
    return total


def address_space_room() -> int | None:
    """Where the process runs under an address-space limit (ulimit -v, RLIMIT_AS): that
    limit, less what is mapped and not resident now, so that it reads as a limit on the
    resident set the estimate counts in. None where there is no such limit."""
    try:
        import resource
        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft == resource.RLIM_INFINITY or soft <= 0:
            return None
        fields = Path("/proc/self/statm").read_text().split()
        page = os.sysconf("SC_PAGE_SIZE")
        mapped, resident = int(fields[0]) * page, int(fields[1]) * page
    except (ImportError, OSError, ValueError, IndexError, AttributeError):
        return None
    return max(soft - (mapped - resident), 0)


def memory_limit(settings: RenderSettings) -> int | None:
    """The limit given, or 75 % of physical memory; never above what ulimit -v leaves."""
    if settings.memory_limit:
        limit = settings.memory_limit
    else:
        total = physical_memory()
        limit = None if total is None else int(total * DEFAULT_SHARE)
    room = address_space_room()
    return room if limit is None else limit if room is None else min(limit, room)


def resident_bytes() -> int:
    """This process's resident set now (Linux), or BASE_BYTES where it cannot be read."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError, AttributeError):
        return BASE_BYTES


def process_bytes(backend: str) -> int:
    unloaded = backend == "numba" and "core.kernels.compiled" not in sys.modules
    return resident_bytes() + (KERNEL_BYTES if unloaded else 0) + MARGIN_BYTES


@dataclass
class Estimate:
    film: int
    per_thread: int
    threads: int
    geometry: int
    process: int
    textures: int = 0

    @property
    def total(self) -> int:
        return (self.process + self.film + self.geometry + self.textures
                + self.per_thread * self.threads)


def _images(texture) -> list:
    """The ImageTextures a material's texture (an image, or a shader program's) reads."""
    if hasattr(texture, "pixels"):
        return [texture]
    return [t for t in getattr(texture, "images", ()) if hasattr(t, "pixels")]


def texture_bytes(scene, backend: str) -> tuple[int, int]:
    """(bytes of the decoded images, each once; bytes the render adds to them)."""
    decoded, added = {}, 0
    programs = {id(m.texture): m.texture for m in scene.materials
                if getattr(m.texture, "images", None)}
    for material in scene.materials:
        for image in _images(material.texture):
            decoded[id(image.pixels)] = image.pixels.nbytes
    env = getattr(scene.world, "texture", None)
    if env is not None:
        decoded[id(env.image.pixels)] = env.image.pixels.nbytes
    if backend == "numba":      # each program packs its images as float64 (once, cached)
        added = sum(2 * t.pixels.nbytes for p in programs.values() for t in _images(p))
    return sum(decoded.values()), added


def film_bytes_per_pixel(passes=None) -> int:
    """The film's bytes per pixel keeping `passes` (core.wavefront.film.OPTIONAL_PASSES; None: all,
    and a PNG encoded afterwards, as the CLI does)."""
    if passes is None:
        kept = sum(FILM_BYTES[name] for name in FILM_BYTES if name not in NAMED_PASSES)
        return kept + PNG_BYTES_PER_PIXEL
    return FILM_BYTES["colour"] + sum(FILM_BYTES[name] for name in passes)


def estimate(scene, settings: RenderSettings, pixels: int, passes=None) -> Estimate:
    """Peak bytes of a render of `pixels` pixels with `settings`, keeping `passes`."""
    deepest = max(settings.samples, settings.max_samples if settings.adaptive_threshold > 0
                  else 0)
    # A chunk holds whole pixels, so at least one pixel's samples.
    rays = max(settings.chunk_size, deepest)
    backend = backend_name()
    extended = any(getattr(light, "has_extent", False) for light in scene_lights(scene))
    shadow = SHADOW_SAMPLE_BYTES[backend] * settings.area_samples if extended else 0
    per_thread = rays * (RAY_BYTES[backend] + shadow)
    chunks = -(-pixels // max(1, settings.chunk_size // settings.samples))
    decoded, added = texture_bytes(scene, backend)
    return Estimate(film=pixels * film_bytes_per_pixel(passes), per_thread=per_thread,
                    threads=max(1, min(settings.thread_count, chunks)),
                     geometry=geometry_bytes(scene, backend),
                     process=max(process_bytes(backend) - decoded, MARGIN_BYTES),
                     textures=decoded + added)


def geometry_bytes(scene, backend: str) -> int:
    """What the traced geometry holds: unique meshes and instances, or, for the NumPy
    reference that flattens instances, every drawn triangle."""
    if backend == "numpy":
        return scene.drawn_triangle_count * TRIANGLE_BYTES
    return scene.triangle_count * TRIANGLE_BYTES + len(scene.instances) * INSTANCE_BYTES


def fit(scene, settings: RenderSettings, pixels: int, passes=None) -> RenderSettings:
    """`settings`, with a smaller chunk size if that is what it takes to fit the limit."""
    limit = memory_limit(settings)
    if limit is None:
        return settings
    first = estimate(scene, settings, pixels, passes)
    if first.total <= limit:
        return settings
    chunk = settings.chunk_size
    while chunk > MIN_CHUNK_SIZE:
        chunk = max(MIN_CHUNK_SIZE, chunk // 2)
        smaller = replace(settings, chunk_size=chunk)
        if estimate(scene, smaller, pixels, passes).total <= limit:
            warnings.warn(f"chunk size lowered from {settings.chunk_size:,} to {chunk:,} rays "
                          f"to fit the memory limit of {size_text(limit)} (estimated peak "
                          f"{size_text(first.total)} at {settings.chunk_size:,})",
                          BudgetWarning, stacklevel=3)
            return smaller
    raise SettingsError(_over_budget(estimate(scene, replace(settings, chunk_size=chunk),
                                              pixels, passes), settings, pixels, limit))


def _over_budget(est: Estimate, settings: RenderSettings, pixels: int, limit: int) -> str:
    parts = {"the resolution (film)": est.film,
             "threads, samples or area_samples (rays in flight)": est.per_thread * est.threads,
             "the triangle count (geometry)": est.geometry,
             "the textures' resolution (textures)": est.textures}
    biggest = max(parts, key=parts.get)
    return (f"render needs about {size_text(est.total)} at its peak, more than the memory "
            f"limit of {size_text(limit)}, even at chunk_size {MIN_CHUNK_SIZE}: film "
            f"{size_text(est.film)} for {pixels:,} pixels, {size_text(est.per_thread)} per "
            f"thread x {est.threads} threads (samples {settings.samples}, area_samples "
            f"{settings.area_samples}), geometry {size_text(est.geometry)}, textures "
            f"{size_text(est.textures)}, this process "
            f"{size_text(est.process)}; lower {biggest}, "
            f"or raise the limit ({_limit_knob(settings, limit)})")


def _limit_knob(settings: RenderSettings, limit: int) -> str:
    room = address_space_room()
    if room is not None and room <= limit:
        return "ulimit -v, the address-space limit this process runs under"
    return "--memory-limit, RenderSettings.memory_limit"
