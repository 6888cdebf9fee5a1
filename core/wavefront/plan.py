"""The effect plan: what a scene can call for, decided before any ray is traced.

Each field switches a stage of the integrator on or off, or bounds it, from the scene and
the settings alone, so that no ray is traced that cannot change the picture:

- lights are the scene's, one mesh light made of every emissive mesh triangle
  (core/scene/emitters.py) and the world where it is a light (a black world traces no
  ray for it); a light that is black delivers nothing; it needs shadow rays only
  if it casts shadows and something could stand between it and a lit point (a lone plane or a lone sphere,
  being convex, cannot shade itself);
- reflection and refraction stages exist only if some material reflects or transmits;
- the camera's thin lens (depth of field) is sampled only if it has an aperture;
- the recursion depth is the settings' limit, unless less provably suffices: a single
  convex mirror (sphere or plane) and nothing else specular sends every mirror ray on to
  non-specular surfaces, so one bounce is all; mirrors alone, of reflectance at most r,
  stop mattering once r^depth falls below the cutoff.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..scene.emitters import emissive_triangles, emitting_analytic_shapes, scene_lights
from ..scene.scene import Scene
from ..scene.world_light import WorldLight
from ..settings import RenderSettings
from .seen_lights import seen_by_some_ray
from .volume import MediumTable


@dataclass
class EffectPlan:
    shadow_lights: list = field(default_factory=list)    # lights that need shadow rays
    lit_lights: list = field(default_factory=list)       # lights that deliver any light
    reflection: bool = False
    refraction: bool = False
    highlights: bool = False           # some material has a Phong highlight (`specular`)
    rough_highlights: bool = False     # lights show in some rough reflection's GGX lobe
    max_depth: int = 0
    depth_reason: str = ""
    smooth_normals: bool = False
    textures: bool = False
    area_sampling: bool = False
    transparent_shadows: bool = False   # some clear material lets shadow rays through
    depth_of_field: bool = False        # the camera has a lens aperture: rays start on it
    emissive_triangles: int = 0         # mesh triangles sampled as a light (the last light)
    seen_lights: list = field(default_factory=list)   # lights that rays can see (seen_lights.py)
    volumes: bool = False       # some medium absorbs or emits along rays (wavefront/volume.py)
    scattering: bool = False    # some medium scatters lamps' light (wavefront/inscatter.py)
    # the lit lights that media scatter: all but the world (inscatter.py samples lamps)
    scatter_lights: list = field(default_factory=list)
    notes: list = field(default_factory=list)         # what the scene lacks, said in the report

    def as_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> str:
        """One line for a status bar: which effects run, and how deep."""
        effects = [name for name in ("reflection", "refraction", "highlights",
                                     "rough_highlights", "textures",
                                     "area_sampling", "transparent_shadows", "depth_of_field",
                                     "volumes", "scattering")
                   if getattr(self, name)]
        shadows = f"shadows from {len(self.shadow_lights)}/{len(self.lit_lights)} lights"
        if self.emissive_triangles:
            shadows += f" (one of them {self.emissive_triangles} emissive triangles)"
        if self.seen_lights:
            effects.append(f"{len(self.seen_lights)} lights seen by rays")
        return (f"{shadows}; {', '.join(effects).replace('_', ' ') or 'direct light only'}; "
                f"depth {self.max_depth}" + (f" ({self.depth_reason})" if self.depth_reason
                                             else "") + "".join(f"; {n}" for n in self.notes))


def _shape_materials(scene: Scene) -> list[set]:
    """The set of materials of each shape (mesh, sphere, plane), with its kind."""
    shapes = [("mesh", set(np.unique(m.materials).tolist())) for m in scene.meshes]
    shapes += [("mesh", set(table.tolist())) for _, _, table, *_ in scene.instances.groups()
               if table is not None]       # instances whose materials replace their mesh's
    shapes += [("sphere", {s.material}) for s in scene.spheres]
    shapes += [("plane", {p.material}) for p in scene.planes]
    return shapes


def _useful_depth(scene: Scene, settings: RenderSettings) -> tuple[int, str]:
    mats = scene.materials
    specular = {i for i, m in enumerate(mats) if m.is_specular}
    if not specular:
        return 0, "nothing reflects or transmits"
    limit = settings.max_depth
    if any(np.any(mats[i].transmit > 0) for i in specular):
        return limit, ""
    specular_shapes = [(kind, ms) for kind, ms in _shape_materials(scene) if ms & specular]
    if len(specular_shapes) == 1 and specular_shapes[0][0] in ("sphere", "plane"):
        return min(limit, 1), "one convex mirror"
    r = max(float(np.max(mats[i].reflect)) for i in specular)
    if 0 < settings.cutoff and r < 1:
        needed = math.ceil(math.log(settings.cutoff) / math.log(r)) if r > 0 else 1
        if needed < limit:
            return needed, f"mirrors of reflectance ≤ {r:g} fall below the cutoff"
    return limit, ""


def _notes(scene: Scene, lit: list) -> list[str]:
    """Why a scene may render darker than expected, for the render report."""
    notes = []
    if not lit:
        notes.append("no lights and no emissive meshes: only emission and the world are seen"
                     if scene.lights or scene.meshes else "no lights and no emissive meshes")
    glowing = emitting_analytic_shapes(scene)
    if glowing:
        glow = ("sphere or plane glows but lights" if glowing == 1 else
                "spheres or planes glow but light")
        notes.append(f"{glowing} emissive {glow} nothing (only meshes are sampled as lights)")
    return notes


def make_plan(scene: Scene, settings: RenderSettings) -> EffectPlan:
    mats = scene.materials
    mesh_light = emissive_triangles(scene)
    lights = scene_lights(scene)      # the world light last, where it lights
    lit = [i for i, light in enumerate(lights) if not light.is_black]
    shapes = len(scene.meshes) + len(scene.spheres) + len(scene.planes)
    table = MediumTable(scene)
    # A medium's shadow rays may cross even a lone sphere's surface (leaving it).
    can_occlude = bool(scene.meshes) or shapes > 1 or table.active
    reflection = any(m.is_specular for m in mats)
    refraction = any(np.any(m.transmit > 0) for m in mats)
    depth, reason = _useful_depth(scene, settings)
    # highlights come from lights other than the world: what a shiny or rough surface
    # reflects of the world, its reflection and glossy rays see
    lamp_lights = [i for i in lit if not isinstance(lights[i], WorldLight)]
    lamps = bool(lamp_lights)
    return EffectPlan(
        shadow_lights=[i for i in lit if lights[i].cast_shadow and can_occlude],
        lit_lights=lit,
        reflection=reflection,
        refraction=refraction,
        highlights=lamps and any(np.any(m.specular > 0) for m in mats),
        rough_highlights=lamps and any(m.has_rough_highlight for m in mats),
        max_depth=depth,
        depth_reason=reason,
        smooth_normals=any(m.normals is not None for m in scene.meshes),
        textures=any(m.texture is not None for m in mats),
        area_sampling=any(lights[i].has_extent for i in lit),
        transparent_shadows=any(np.any(m.transmit > 0) and (
            m.ior == 1.0 or settings.transmissive_shadows == "filtered") for m in mats),
        depth_of_field=scene.camera is not None and scene.camera.has_lens,
        emissive_triangles=len(mesh_light) if mesh_light is not None else 0,
        seen_lights=[i for i in lit if seen_by_some_ray(lights[i], reflection, refraction)],
        volumes=table.active,
        scattering=table.scatters and lamps,
        scatter_lights=lamp_lights if table.scatters else [],
        notes=_notes(scene, lit) + _volume_notes(scene)
        + _world_scatter_note(table.scatters and len(lamp_lights) < len(lit)),
    )


def _world_scatter_note(world_in_fog: bool) -> list[str]:
    """The world light is not scattered in media (only lamps are): the report says so."""
    return (["the world's light is not scattered in volumes (only lamps' light is)"]
            if world_in_fog else [])


def _volume_notes(scene: Scene) -> list[str]:
    """Volumes on materials that no ray enters: they change nothing, and the report says so."""
    unseen = [m.name or f"#{i}" for i, m in enumerate(scene.materials)
              if m.volume is not None and not m.volume.is_empty and not np.any(m.transmit > 0)]
    if not unseen:
        return []
    return [f"volume of {', '.join(unseen)} not rendered: rays enter only a material that "
            f"transmits"]
