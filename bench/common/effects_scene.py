"""The effects scene: three spheres on a checker floor, with effects added one step at a
time (bench/performance/effects.py measures each step; bench/accuracy/ studies steps 3 and 4)."""
from __future__ import annotations

import core

DIFFUSE = [(0.8, 0.3, 0.2), (0.3, 0.7, 0.3), (0.25, 0.35, 0.8)]
STEPS = ["diffuse only", "+ shadows", "+ mirror", "+ glass", "+ area light"]


def scene_at(step: int, width: int, height: int) -> core.Scene:
    scene = core.Scene()
    floor = core.Material(texture=core.CheckerTexture((0.8, 0.8, 0.8), (0.2, 0.2, 0.2), 1.0))
    scene.add_plane((0, 0, 0), (0, 0, 1), floor)
    mats = [core.Material(diffuse=c, specular=(0.2, 0.2, 0.2), shininess=80) for c in DIFFUSE]
    if step >= 2:
        mats[0] = core.Material(diffuse=(0, 0, 0), reflect=(0.9, 0.9, 0.9))
    if step >= 3:
        mats[1] = core.Material(diffuse=(0, 0, 0), transmit=(1, 1, 1), ior=1.5)
    for x, m in zip((-2.3, 0.0, 2.3), mats):
        scene.add_sphere((x, 0.3 if x else -0.4, 1.0), 1.0, m)
    shadows = step >= 1
    scene.add_light(core.PointLight(position=(4, -4, 6), power=1500.0, cast_shadow=shadows))
    scene.add_light(core.SunLight(direction=(-1, 1.5, -2), strength=1.0, cast_shadow=shadows))
    if step >= 4:
        scene.add_light(core.AreaLight(position=(-3, -2, 4), direction=(0.5, 0.3, -1),
                                       size_x=2.0, size_y=1.0, power=800.0))
    scene.world = core.World(color=(0.05, 0.06, 0.09))
    scene.camera = core.Camera.look_at(eye=(0, -8, 2.6), target=(0, 0, 0.9), fov_y=38,
                                       width=width, height=height)
    return scene
