"""Small scene builders for the hard-case suite."""
import numpy as np

import core
from core.scene.generators import box, uv_sphere
from core.wavefront.film import OPTIONAL_PASSES


def quad(center=(0, 0, 0), half=1.0, z=0.0):
    """Two triangles covering a square in the plane z, normal +z."""
    cx, cy, cz = center
    v = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]])
    v = v + np.array([cx, cy, cz + z])
    return v, np.array([[0, 1, 2], [0, 2, 3]], np.int32)


def add_box(scene, center, size, material=None, inward=False):
    v, t, _, _ = box(center, size)
    if inward:
        t = t[:, ::-1]
    return scene.add_mesh(v, t, material)


def add_mesh_sphere(scene, center, radius, material=None, segments=48, rings=24, smooth=True,
                    flip=False):
    v, t, n, uv = uv_sphere(center, radius, segments, rings, smooth)
    if flip:
        t = t[:, ::-1]
        n = None if n is None else -n
    return scene.add_mesh(v, t, material, normals=n, uvs=uv)


NO_ERROR_PASS = [p for p in OPTIONAL_PASSES if p != "error"]


def top_down(center=(0.0, 0.0, 0.0), size=2.0, pixels=32, height=3.0):
    cx, cy, cz = center
    return core.Camera(position=(cx, cy, cz + height), forward=(0, 0, -1), up=(0, 1, 0),
                       projection="orthographic", ortho_height=size, width=pixels,
                       height=pixels)


def render(scene, **settings):
    """One sample (the pixel centres) by default, and no error pass: at one sample it
    traces error probes of its own (core/integrator/error_probes.py), which ray counts
    here leave out."""
    settings.setdefault("samples", 1)
    settings.setdefault("threads", 1)
    return core.render(scene, core.RenderSettings(**settings), passes=NO_ERROR_PASS)


def srgb(image):
    from core.scene.image import linear_to_srgb
    return linear_to_srgb(np.clip(image[..., :3], 0, 1))
