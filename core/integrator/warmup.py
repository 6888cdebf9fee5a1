"""Every kernel compiled (or loaded from Numba's cache) by one tiny render that reaches
every stage: each shape and light kind, glass, a mirror, rough glass and gloss, a texture, a see-through surface,
adaptive anti-aliasing. So a user's first render does not stall halfway through."""
from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numpy as np

from . import collection


def warm_scene():
    from ..scene.camera import Camera
    from ..scene.lights import AreaLight, PointLight, SpotLight, SunLight
    from ..scene.material import CheckerTexture, Material
    from ..scene.scene import Scene, World
    from ..scene.sun_disc import SunDisc
    scene = Scene()
    glass = scene.add_material(Material(diffuse=0, specular=1, transmit=1, ior=1.5))
    mirror = scene.add_material(Material(diffuse=0.1, reflect=0.8, texture=_warm_program()))
    veil = scene.add_material(Material(diffuse=0, transmit=0.5, ior=1.0))
    floor = scene.add_material(Material(texture=CheckerTexture(), emission=0.01,
                                        fresnel_reflect=1, roughness=0.3, multiscatter=0.9))
    frosted = scene.add_material(Material(diffuse=0, transmit=1, ior=1.3, roughness=0.4))
    quad = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    scene.add_mesh(quad + (0, 0, 0.5), np.array([[0, 1, 2], [0, 2, 3]]), material=veil,
                   normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uvs=quad[:, :2])
    scene.add_sphere(center=(0, 0, 1), radius=0.5, material=glass)
    scene.add_sphere(center=(1, 0, 1), radius=0.3, material=mirror)
    scene.add_sphere(center=(-1, 0, 1), radius=0.3, material=frosted)
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    scene.add_light(PointLight(position=(2, -2, 4), power=100))
    scene.add_light(PointLight(position=(-2, -2, 4), power=100, radius=0.2))
    scene.add_light(SpotLight(position=(0, -2, 4), direction=(0, 0.5, -1), power=100))
    scene.add_light(SunLight(direction=(-1, 1, -2), strength=1))
    scene.add_light(AreaLight(position=(0, 0, 3), size_x=0.5, power=100, shape="DISK"))
    scene.camera = Camera.look_at(eye=(0, -4, 2), target=(0, 0, 1), width=4, height=3)
    # A sun disc (a Nishita sky's) just above the horizon, in the camera's view: its kernel
    # compiles with the rest.
    scene.world = World(color=(0.05, 0.05, 0.05), sun_disc=SunDisc(
        direction=(0.0, 1.0, 0.1), size=0.3, elevation=0.1, bottom=(5.0, 4.0, 3.0),
        top=(6.0, 5.0, 4.0)))
    return scene


def _warm_program():
    """A shader program that reads the hit's UV and colour attribute: the node
    interpreter and the attribute kernel compile with the rest."""
    from ..nodes import ProgramBuilder, codes as c
    b = ProgramBuilder()
    mixed = b.op(c.MIX, c.BLEND_MODES.index("MULTIPLY"),
                 [b.constant(0.5), b.input(c.IN_UV), b.input(c.IN_ATTRIBUTE)])
    return b.finish(mixed, "warm-up")


def warm_up(render, complete: bool = False) -> bool:
    """Run the tiny renders, unless a previous process left the cache complete for these
    kernel sources and `complete` is not asked for (then each kernel loads from it on first
    use, in milliseconds, and only the kernels a scene needs load at all: what a one-off
    render wants). True if some kernel had to be compiled."""
    from .. import kernels
    from ..settings import RenderSettings
    stamp = _stamp_path()
    digest = _kernel_sources_digest(kernels)
    warmed_for = None if stamp is None else _read(stamp)
    if not complete and warmed_for == digest:
        return False
    if warmed_for is not None and warmed_for != digest:
        _drop_cached_kernels(os.path.dirname(stamp))
    with collection.collecting_while_compiling():
        render(warm_scene(), RenderSettings(samples=1, area_samples=4,
                                            adaptive_threshold=0.01, max_samples=4,
                                            threads=1))
        render(warm_scene(), RenderSettings(samples=2, area_samples=2, threads=1,
                                            fresnel="schlick", offset_epsilon=1e-4))
        # The prediction's probe of the cores (core/integrator/cores.py): compiled here
        # too, or the first CLI render after an install would compile it in its pilot.
        from ..kernels.spin import spin
        spin(10)
    compiled = any(sum(d.stats.cache_misses.values()) for d in dispatchers(kernels))
    if stamp is not None:
        _write(stamp, digest)
    return compiled


def _stamp_path():
    """A file beside Numba's cache of the kernels: it goes when the cache goes."""
    from ..kernels import trace
    folder = getattr(getattr(trace.closest, "_cache", None), "_cache_path", None)
    return None if folder is None else os.path.join(folder, "whitted-warm-up.stamp")


def _drop_cached_kernels(folder: str) -> None:
    """Forget every cached kernel of a cache warmed for other sources. Numba checks only
    the kernel's own file, so a kernel whose helper or decorator changed in another file
    would load as it was compiled before (a pull that changed core/kernels/__init__.py
    left every unchanged file's kernels as they were)."""
    for path in Path(folder).glob("*.nb[ic]"):
        try:
            path.unlink()
        except OSError:
            pass        # a read-only cache: Numba's own checks are all there is


def _kernel_sources_digest(kernels) -> str:
    """What the cache was warmed for: the kernels' sources with their modification times
    (Numba's own test of a cached kernel), and the compiler's versions."""
    import llvmlite
    import numba
    # The kernels' module name too: a cached kernel refers to the modules it was compiled
    # under (core.kernels from a checkout, whitted.core.kernels in Blender), and cannot be
    # loaded under another name.
    digest = hashlib.sha256(f"{numba.__version__} {llvmlite.__version__} "
                            f"{sys.version} {kernels.__name__}".encode())
    for path in sorted(Path(kernels.__file__).parent.glob("*.py")):
        digest.update(f"{path.name} {path.stat().st_mtime_ns}".encode() + b"\0"
                      + path.read_bytes())
    return digest.hexdigest()


def _read(path) -> str | None:
    try:
        with open(path, encoding="ascii") as f:
            return f.read(100).strip()
    except (OSError, UnicodeDecodeError):
        return None


def _write(path, text: str) -> None:
    try:
        with open(path, "w", encoding="ascii") as f:
            f.write(text + "\n")
    except OSError:
        pass        # a read-only cache folder: warm up again next time, as before


def dispatchers(package):
    import importlib
    import pkgutil
    for info in pkgutil.iter_modules(package.__path__):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        for value in vars(module).values():
            if hasattr(value, "stats") and hasattr(value, "py_func"):
                yield value
