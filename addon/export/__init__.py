"""depsgraph → core.Scene: one exporter per kind of data, all polling for Esc."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core import Camera, Scene
from ...core.scene.motion import Motion
from ...core.nodes import ShaderProgram
from .cache import CachedMeshCollector, Changes, ExportCache, read_changes
from .camera import border_window, export_camera, report_motion_blur
from .emission import report_lighting
from .instances import add_instanced, add_moving
from .light import export_light
from .material import ObjectValuesFolded, export_material, image_to_texture, material_key
from .shader_nodes import context_of, object_random
from .shader_nodes.context import random_id_of
from .mesh import GEOMETRY_TYPES, MeshCollector
from .motion import instance_key, sample_motion
from .report import CancelPoll, ExportCancelled, ExportReport
from .world import export_world

__all__ = ["Changes", "ExportCache", "ExportCancelled", "Exported", "export_scene",
           "read_changes"]


@dataclass
class Exported:
    scene: Scene
    window: tuple | None         # core pixel window of a border render, None for all
    warnings: list
    objects: int                 # renderable instances exported
    triangles: int               # as drawn: an instanced mesh counts once per instance
    instances: int = 0           # core instances (meshes drawn more than once)


class _Materials:
    """Blender material → index in the core scene. A material is exported once (and, with
    the viewport's cache, kept exported across updates), unless its tree reads the object
    it shades (Object Info, object coordinates): then once per instance, and instances
    that come out the same share one core material."""

    def __init__(self, scene: Scene, report: ExportReport, cache: ExportCache):
        self.scene = scene
        self.report = report
        self.cache = cache
        self._index: dict = {}
        self._slots: dict = {}
        self._per_object: set = set()     # materials whose trees read the object
        self._folded: set = set()         # ... and fold Object Info (ObjectValuesFolded)
        self._variants: dict = {}         # content key → index, for per-object materials
        self._images: dict = {}
        # Colour attributes the trees read, in order; kept with the viewport's cache,
        # whose meshes were read with them.
        self.attribute_names: list = cache.attribute_names
        self._baked: dict = {}              # ramps and curves baked once per export

    def slots_of(self, obj, make_context) -> np.ndarray:
        """Scene material per slot of obj; make_context() describes this instance."""
        key = (obj.original.as_pointer(), obj.data.as_pointer() if obj.data else 0)
        if key not in self._slots:
            self._slots[key] = [slot.material for slot in obj.material_slots] or [None]
        return np.array([self.index(m, make_context) for m in self._slots[key]],
                        dtype=np.int64)

    def index(self, mat, make_context) -> int:
        key = mat.as_pointer() if mat is not None else None
        if key in self._index:
            return self._index[key]
        if key in self.cache.materials:      # the viewport kept it from an earlier export
            self._index[key] = self.scene.add_material(self.cache.materials[key])
            return self._index[key]
        context = make_context()
        material = self._export(mat, key, context)
        self.cache.counts["materials"] += 1
        if key in self._per_object or context.used:
            self._per_object.add(key)
            return self._variant(material)
        self.cache.materials[key] = material
        self._index[key] = self.scene.add_material(material)
        return self._index[key]

    def _export(self, mat, key, context):
        """Object Info read per hit (so that every object shares the material) where the
        tree allows it; else folded from `context`, as the trial said (and then always)."""
        if key not in self._folded:
            trial = ExportReport()
            try:
                material = export_material(mat, trial, context, self.image,
                                           self.attribute_names, self._baked,
                                           object_inputs=True)
            except ObjectValuesFolded:
                self._folded.add(key)
                context.used = False
            else:
                self.report.merge(trial)
                return material
        return export_material(mat, self.report, context, self.image, self.attribute_names,
                               self._baked)

    def _variant(self, material) -> int:
        key = material_key(material)
        if key not in self._variants:
            self._variants[key] = self.scene.add_material(material)
        return self._variants[key]

    def image(self, image):
        key = image.as_pointer()
        if key not in self._images:
            owner = f"image {image.name!r}"
            self._images[key] = image_to_texture(image, lambda m: self.report.warn(owner, m))
        return self._images[key]


def export_scene(depsgraph, test_break=None, *, cache: ExportCache | None = None,
                 camera: Camera | None = None, time_slices: int = 0,
                 frame_set=None) -> Exported:
    """Export the evaluated scene; raises ExportCancelled if test_break() turns True.

    `cache` (the viewport's) keeps meshes, materials, lights and the world of earlier
    exports that ExportCache.forget has not dropped; `camera` replaces the scene camera
    (the viewport's view), which then need not exist. `time_slices` > 0 (a final render
    with Motion Blur on) samples what moves at that many instants of the shutter,
    through `frame_set` (the render engine's; scene.frame_set by default), and sets the
    frame back (addon/export/motion.py); 0 renders the frame's instant.
    """
    bl_scene = depsgraph.scene
    report = ExportReport()
    poll = CancelPoll(test_break)
    cache = cache if cache is not None else ExportCache()
    cache.counts.clear()
    scene = Scene()
    window = None
    sampled = None
    if camera is None and time_slices > 0:
        sampled = sample_motion(depsgraph, time_slices, report, frame_set)
    elif camera is None:
        report_motion_blur(bl_scene, report)
    if camera is None:
        scene.camera = export_camera(bl_scene, depsgraph, report)
        window = border_window(bl_scene.render, scene.camera.width, scene.camera.height)
    else:
        scene.camera = camera
    scene.world, world_lights = _world(bl_scene.world, cache, report)
    for light in world_lights:
        scene.add_light(light)
    materials = _Materials(scene, report, cache)
    meshes = CachedMeshCollector(poll, cache)
    meshes.attribute_names = materials.attribute_names     # read as materials ask for them
    objects = 0
    # Since geometry sets (Blender 3.0), text, curves and metaballs hand their evaluated
    # mesh to the depsgraph as a mesh instance of their own; only older Blender needs
    # to_mesh() for them. Those wait until every instance has been seen.
    not_meshes, mesh_parents, lights_now = [], set(), {}
    for inst in depsgraph.object_instances:
        poll.tick()
        obj = inst.object
        if obj.type == "LIGHT":
            light = _light(obj, inst.matrix_world, cache, lights_now, report)
            if light is not None:
                scene.add_light(light)
        elif obj.type == "VOLUME" and _renders(inst):
            report.warn(f"object {obj.name!r}", "volume objects (OpenVDB grids, "
                        "heterogeneous density) are not simulated; not rendered")
        elif obj.type in GEOMETRY_TYPES and _renders(inst):
            if obj.type != "MESH" and not inst.is_instance:
                matrix = inst.matrix_world.copy()
                not_meshes.append((obj, matrix, _instance_context(inst)()))
                continue
            if inst.is_instance and inst.parent is not None and obj.type == "MESH":
                mesh_parents.add(inst.parent.original.as_pointer())
            key = instance_key(inst) if sampled is not None else None
            steps = sampled.moving.get(key) if sampled is not None else None
            deform = sampled.deforming.get(key) if sampled is not None else None
            objects += _add_geometry(meshes, materials, obj, inst.matrix_world, depsgraph,
                                     _instance_context(inst), _instance_values(inst), steps,
                                     deform)
    for obj, matrix, context in not_meshes:
        if obj.original.as_pointer() not in mesh_parents:
            objects += _add_geometry(meshes, materials, obj, matrix, depsgraph,
                                     lambda context=context: context,
                                     (context.random, tuple(obj.color), obj.pass_index))
    cache.lights = lights_now          # lights that went away are not kept
    merged = meshes.merged()
    if merged is not None:
        vertices, normals, uvs, triangles, material_ids, colors, pass_index, uv_mask = merged
        rows, of_triangle = (meshes.merged_objects() if reads_object_info(scene.materials)
                             else (None, None))
        scene.add_mesh(vertices, triangles, material_ids, normals=normals, uvs=uvs,
                       name="scene geometry", colors=colors, pass_index=pass_index,
                       uv_mask=uv_mask, objects=rows, triangle_objects=of_triangle)
    add_instanced(scene, meshes, poll)
    if sampled is not None:
        steps, shapes, normals = add_moving(scene, meshes, poll)
        scene.motion = Motion(times=sampled.motion.times, camera=sampled.motion.camera,
                              instances=steps, curve=sampled.motion.curve, meshes=shapes,
                              mesh_normals=normals)
    report_lighting(scene, report)
    return Exported(scene, window, report.warnings, objects, scene.drawn_triangle_count,
                    len(scene.instances))


def reads_object_info(materials) -> bool:
    """Whether a material's shader program reads Object Info per hit (the merged mesh then
    carries the Object Info of each object in it)."""
    programs = [p for m in materials
                for p in (m.texture, getattr(m.normal, "color", getattr(m.normal, "height", None)))]
    return any(isinstance(p, ShaderProgram) and p.reads_object for p in programs)


def _world(world, cache: ExportCache, report: ExportReport):
    key = world.as_pointer() if world is not None else None
    if cache.world is None or cache.world[0] != key:
        lights = []
        cache.world = (key, export_world(world, report, lights), lights)
        cache.counts["world"] += 1
    return cache.world[1], cache.world[2]


def _light(obj, matrix, cache: ExportCache, lights_now: dict, report: ExportReport):
    """A light instance, exported again only when it moved or the lights changed."""
    key = (obj.original.as_pointer(), tuple(v for row in matrix for v in row))
    if key not in cache.lights:
        cache.lights[key] = export_light(obj, matrix, report)
        cache.counts["lights"] += 1
    lights_now[key] = cache.lights[key]
    return lights_now[key]


def _add_geometry(meshes: MeshCollector, materials: _Materials, obj, matrix, depsgraph,
                  make_context, values, motion=None, deform=None) -> int:
    return int(meshes.add(obj, depsgraph, matrix, materials.slots_of(obj, make_context),
                          values, motion, deform))


def _instance_values(inst) -> tuple:
    """(Object Info Random, object colour, pass index) of the current instance."""
    obj = inst.object
    random = object_random(random_id_of(obj.name, inst.random_id if inst.is_instance
                                        else None))
    return random, tuple(obj.color), obj.pass_index


def _instance_context(inst):
    """A maker of the instance's ObjectContext, called only while `inst` is current (the
    depsgraph reuses it for the next instance) and only for materials that need one."""
    return lambda: context_of(inst.object, inst.matrix_world,
                              inst.random_id if inst.is_instance else None,
                              inst.parent if inst.is_instance else None)


def _renders(inst) -> bool:
    """Instancers (a particle emitter with "show emitter" off, say) are not drawn."""
    if inst.is_instance:
        return True
    return bool(getattr(inst, "show_self", True))
