"""The effect plan: what a scene can call for, decided before any ray is traced."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .scene import Scene
from .settings import RenderSettings


@dataclass
class EffectPlan:
    shadow_lights: list = field(default_factory=list)    # lights that need shadow rays
    lit_lights: list = field(default_factory=list)       # lights that deliver any light
    reflection: bool = False
    refraction: bool = False
    highlights: bool = False
    max_depth: int = 0
    smooth_normals: bool = False
    textures: bool = False
    area_sampling: bool = False
    transparent_shadows: bool = False   # some clear IOR-1 material lets shadow rays through

    def as_dict(self) -> dict:
        return asdict(self)


def make_plan(scene: Scene, settings: RenderSettings) -> EffectPlan:
    mats = scene.materials
    lit = [i for i, light in enumerate(scene.lights) if not light.is_black]
    has_shapes = bool(scene.meshes or scene.spheres or scene.planes)
    reflection = any(np.any(m.reflect > 0) or np.any(m.transmit > 0) for m in mats)
    refraction = any(np.any(m.transmit > 0) for m in mats)
    return EffectPlan(
        shadow_lights=[i for i in lit if scene.lights[i].cast_shadow and has_shapes],
        lit_lights=lit,
        reflection=reflection,
        refraction=refraction,
        highlights=bool(lit) and any(np.any(m.specular > 0) for m in mats),
        max_depth=settings.max_depth if reflection else 0,
        smooth_normals=any(m.normals is not None for m in scene.meshes),
        textures=any(m.texture is not None for m in mats),
        area_sampling=any(scene.lights[i].has_extent for i in lit),
        transparent_shadows=any(np.any(m.transmit > 0) and m.ior == 1.0 for m in mats),
    )
