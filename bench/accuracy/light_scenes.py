"""Two scenes where mesh lights are noisy (issue 22 item 6), as generators.

- `lamp_head`: an emissive ring (a torus of 2,304 triangles) inside a white reflector
  cup (a paraboloid, open at the top), seen from above at an angle, on a grey floor: the
  lamp head of a real file that sparkled at the default samples.
- `fifty_triangles`: 50 small emissive triangles of strengths spread over two decades, at
  random places and tilts above a floor, out of the camera's view.
"""
from __future__ import annotations

import math

import numpy as np

import core


def torus(center, major, minor, segments=96, sides=12):
    """A torus around the z axis: 2·segments·sides triangles."""
    u = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    v = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = major + minor * np.cos(vv)
    verts = np.stack([ring * np.cos(uu), ring * np.sin(uu), minor * np.sin(vv)], -1)
    verts = verts.reshape(-1, 3) + np.asarray(center, float)
    i, j = np.meshgrid(np.arange(segments), np.arange(sides), indexing="ij")
    a = i * sides + j
    b = ((i + 1) % segments) * sides + j
    c = ((i + 1) % segments) * sides + (j + 1) % sides
    d = i * sides + (j + 1) % sides
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                           np.stack([a, c, d], -1).reshape(-1, 3)])
    return verts, tris.astype(np.int32)


def paraboloid_cup(depth, rim, segments=64, rings=16):
    """z = depth·(ρ/rim)², ρ up to rim: a reflector open at the top, its base at z = 0."""
    rho = np.linspace(0, rim, rings + 1)[1:]
    phi = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    rr, pp = np.meshgrid(rho, phi, indexing="ij")
    ring_verts = np.stack([rr * np.cos(pp), rr * np.sin(pp), depth * (rr / rim) ** 2], -1)
    verts = np.concatenate([[[0.0, 0.0, 0.0]], ring_verts.reshape(-1, 3)])
    k = np.arange(segments)
    tris = [np.stack([np.zeros(segments, int), 1 + k, 1 + (k + 1) % segments], 1)]
    for r in range(rings - 1):
        a = 1 + r * segments + k
        b = 1 + r * segments + (k + 1) % segments
        tris += [np.stack([a, a + segments, b + segments], 1), np.stack([a, b + segments, b], 1)]
    return verts, np.concatenate(tris).astype(np.int32)


def lamp_head(width=96, height=72) -> core.Scene:
    scene = core.Scene()
    white = scene.add_material(core.Material(diffuse=(0.85, 0.85, 0.85)))
    grey = scene.add_material(core.Material(diffuse=(0.5, 0.5, 0.5)))
    glow = scene.add_material(core.Material(diffuse=(0, 0, 0), emission=(8.0, 7.2, 6.0)))
    scene.add_plane((0, 0, -0.02), (0, 0, 1), grey)
    scene.add_mesh(*paraboloid_cup(depth=1.0, rim=1.0), material=white)
    scene.add_mesh(*torus((0, 0, 0.35), major=0.45, minor=0.04), material=glow)
    scene.camera = core.Camera.look_at(eye=(0.0, -2.6, 3.4), target=(0, 0, 0.3),
                                       up=(0, 0, 1), fov_y=36, width=width, height=height)
    return scene


def fifty_triangles(width=96, height=72, seed=7) -> core.Scene:
    rng = np.random.default_rng(seed)
    scene = core.Scene()
    grey = scene.add_material(core.Material(diffuse=(0.7, 0.7, 0.7)))
    scene.add_plane((0, 0, 0), (0, 0, 1), grey)
    # A ceiling of small lamps above the camera, out of its view, over a bare floor seen
    # without its horizon: what the image shows is their light alone, not edges that
    # only more camera samples would smooth.
    centres = np.column_stack([rng.uniform(-3, 3, 50), rng.uniform(-2.5, 3.5, 50),
                               rng.uniform(1.6, 2.6, 50)])
    strengths = 10.0 ** rng.uniform(0.0, 2.0, 50)           # 1 to 100, two decades
    for c, s in zip(centres, strengths):
        corners = c + rng.normal(0, 0.1, (3, 3))
        glow = scene.add_material(core.Material(diffuse=(0, 0, 0),
                                                emission=(s, 0.9 * s, 0.8 * s)))
        scene.add_mesh(corners, [[0, 1, 2]], material=glow)
    scene.camera = core.Camera.look_at(eye=(0.0, -1.2, 1.4), target=(0, 0.6, 0.0),
                                       up=(0, 0, 1), fov_y=50, width=width, height=height)
    return scene


SCENES = {"emissive ring in a reflector": lamp_head, "50 emissive triangles": fifty_triangles}
