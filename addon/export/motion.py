"""Blender's motion blur → core Motion: the shutter, and what moves at its instants.

The shutter, as Cycles reads it: `render.motion_blur_shutter` frames long, opening at the
frame (Start), around it (Center) or closing at it (End), weighted by the Shutter Curve
(sampled at CURVE_POINTS instants, as Cycles tabulates it; a flat curve is a box). The
instants are the core's time slices (core/scene/motion.py): the scene is evaluated at each
(scene.frame_set, or the render engine's frame_set, with its subframe) and the matrices
of the camera and of every geometry instance read; then the frame is set back. Objects
whose matrix changes become core instances with those matrices (exporter: MeshCollector's
moving uses). An object with Cycles' Motion Blur turned off (Object → Motion Blur) stays
sharp, as in Cycles.

Deformation (animated shape keys or mesh data, an Armature modifier, an animated
modifier) of a mesh object: its evaluated mesh is read at each instant too, and the core
interpolates its vertices and normals (core Motion.meshes), unless Object → Motion Blur →
Deformation is off. Not simulated, and reported by name: the deformation of other kinds of
object (curves, text) or of a mesh whose topology changes over the shutter (its vertices
as at the frame's instant), and rolling shutter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...core.scene.motion import Motion
from .mesh import GEOMETRY_TYPES, read_mesh
from .report import ExportReport

CURVE_POINTS = 256        # Cycles' shutter table (RAMP_TABLE_SIZE) has as many
POSITION_START = {"START": 0.0, "CENTER": -0.5, "END": -1.0}   # × shutter length, in frames


@dataclass
class SampledMotion:
    """What the export needs: the core Motion, and the steps of each moving instance."""
    motion: Motion
    moving: dict = field(default_factory=dict)     # instance key → (S, 4, 4)
    # instance key → ((S, C, 3) corner positions, (S, C, 3) corner normals), object space
    deforming: dict = field(default_factory=dict)


def shutter(scene) -> tuple[float, float] | None:
    """(first frame offset, length in frames) of the open shutter, None without blur."""
    render = scene.render
    if not render.use_motion_blur or render.motion_blur_shutter <= 0:
        return None
    length = float(render.motion_blur_shutter)
    position = getattr(render, "motion_blur_position", None)
    if position is None:                          # before 4.x: Cycles' own property
        position = getattr(getattr(scene, "cycles", None), "motion_blur_position", "CENTER")
    return POSITION_START.get(position, -0.5) * length, length


def shutter_curve(render) -> np.ndarray | None:
    """The curve's openness at CURVE_POINTS instants, None when flat (a box)."""
    mapping = render.motion_blur_shutter_curve
    mapping.initialize()
    curve = mapping.curves[0]
    x = np.linspace(0.0, 1.0, CURVE_POINTS)
    values = np.maximum(np.array([mapping.evaluate(curve, float(v)) for v in x]), 0.0)
    if np.allclose(values, values[0], atol=1e-6) and values[0] > 0:
        return None
    return values if values.max() > 0 else None


def instance_key(inst) -> tuple:
    """One geometry instance, the same at every subframe."""
    if inst.is_instance:
        parent = inst.parent.original.name if inst.parent is not None else ""
        return (inst.object.original.name, parent, tuple(inst.persistent_id))
    return (inst.object.original.name,)


def sample_motion(depsgraph, slices: int, report: ExportReport,
                  frame_set=None) -> SampledMotion | None:
    """The camera's and the geometry's matrices at the `slices` instants of the shutter
    (module docstring); None when motion blur is off or nothing moves."""
    scene = depsgraph.scene
    opening = shutter(scene)
    if opening is None:
        return None
    start, length = opening
    curve = shutter_curve(scene.render)
    # Two instants at least, so that one slice (one sample) still sits at the shutter's
    # weighted middle, between them, and not at the frame.
    times = Motion(times=[0.0], curve=curve).slice_times(max(2, slices))
    frame_set = frame_set or scene.frame_set
    frame, subframe = scene.frame_current, scene.frame_subframe
    deforms = {o.name for o in scene.objects if _deforms(o)}
    camera, objects, shapes = [], {}, {}
    try:
        for t in times:
            at = frame + subframe + start + float(t) * length
            whole = math.floor(at)
            frame_set(int(whole), subframe=at - whole)
            camera.append(_camera_matrix(scene, depsgraph))
            for inst in depsgraph.object_instances:
                obj = inst.object
                if obj.type in GEOMETRY_TYPES and _blurs(obj):
                    key = instance_key(inst)
                    objects.setdefault(key, []).append(
                        np.array(inst.matrix_world, dtype=np.float64))
                    if obj.type == "MESH" and not inst.is_instance and \
                            obj.original.name in deforms:
                        shapes.setdefault(key, []).append(read_mesh(obj.data, obj.name))
    finally:
        frame_set(frame, subframe=subframe)
    moving = {k: np.array(m) for k, m in objects.items()
              if len(m) == len(times) and _changes(np.array(m))}
    deforming, not_sampled = _deformations(shapes, len(times))   # not_sampled: faces change
    stacks = np.array(camera) if camera[0] is not None else None
    camera_moves = stacks is not None and _changes(stacks)
    read = {k[0] for k in shapes}
    report_not_blurred(scene, report, {n for n in deforms if n not in read}, not_sampled)
    if not moving and not camera_moves and not deforming:
        return None
    return SampledMotion(Motion(times=times, camera=stacks if camera_moves else None,
                                curve=curve), moving, deforming)


def _deformations(shapes: dict, count: int) -> tuple[dict, set]:
    """The meshes read at every instant with the same corners, whose corners move, as
    stacks; and the names of those whose topology changed (not blurred)."""
    out, changed = {}, set()
    for key, meshes in shapes.items():
        if len(meshes) != count or any(m is None for m in meshes) or \
                len({len(m.positions) for m in meshes}) != 1 or \
                any(not np.array_equal(m.triangles, meshes[0].triangles) for m in meshes):
            changed.add(key[0])
            continue
        positions = np.array([m.positions for m in meshes])
        if _changes(positions):
            out[key] = (positions, np.array([m.normals for m in meshes]))
    return out, changed


def _camera_matrix(scene, depsgraph):
    if scene.camera is None:
        return None
    return np.array(scene.camera.evaluated_get(depsgraph).matrix_world, dtype=np.float64)


def _changes(stack: np.ndarray) -> bool:
    scale = max(1.0, float(np.abs(stack).max()))
    return not np.allclose(stack, stack[0], rtol=0.0, atol=1e-9 * scale)


def _blurs(obj) -> bool:
    """Cycles' per-object Motion Blur switch (on unless turned off), read on the original:
    an evaluated copy keeps an add-on's properties as they were at its last update."""
    settings = getattr(getattr(obj, "original", obj), "cycles", None)
    return bool(getattr(settings, "use_motion_blur", True))


def report_not_blurred(scene, report: ExportReport, not_read: set = frozenset(),
                       topology: set = frozenset()) -> None:
    """What of the deformation and the shutter is not simulated: name it. `not_read`:
    deforming objects whose meshes were not read at the instants (not meshes: curves,
    text; or drawn only as instances); `topology`: meshes whose faces changed."""
    plain = sorted(not_read - set(topology))
    if plain:
        more = f" and {len(plain) - 1} more" if len(plain) > 1 else ""
        report.warn("render", f"deformation motion blur of curves, text and instanced "
                    f"meshes is not simulated; {plain[0]!r}{more} deformed as at the "
                    f"frame's instant")
    for name in sorted(topology):
        report.warn(f"object {name!r}", "its faces change over the shutter: deformation "
                    "motion blur is not simulated; deformed as at the frame's instant")
    rolling = getattr(getattr(scene, "cycles", None), "rolling_shutter_type", "NONE")
    if rolling != "NONE":
        report.warn("render", "rolling shutter is not simulated; the whole frame opens "
                    "and closes at once")


def _deforms(obj) -> bool:
    """Animated shape keys or mesh data, an armature modifier, or a modifier with
    animation (a cheap test that needs no frame change)."""
    if obj.type not in GEOMETRY_TYPES or not _blurs(obj):
        return False
    if not getattr(getattr(obj.original, "cycles", None), "use_deform_motion", True):
        return False
    data = obj.data
    keys = getattr(data, "shape_keys", None) if data is not None else None
    for owner in (data, keys):
        anim = getattr(owner, "animation_data", None) if owner is not None else None
        if anim is not None and (anim.action is not None or len(anim.drivers)):
            return True
    if any(m.type == "ARMATURE" and m.object is not None for m in obj.modifiers):
        return True
    anim = obj.animation_data
    return anim is not None and any(
        d.data_path.startswith("modifiers[") for d in getattr(anim, "drivers", ())) or (
        anim is not None and anim.action is not None and any(
            c.data_path.startswith("modifiers[") for c in _fcurves(anim.action)))


def _fcurves(action):
    """An action's F-curves (4.4+ keeps them in layered slots; fcurves stays on older)."""
    curves = getattr(action, "fcurves", None)
    if curves is not None:
        return list(curves)
    out = []
    for layer in getattr(action, "layers", ()):
        for strip in layer.strips:
            for bag in getattr(strip, "channelbags", ()):
                out.extend(bag.fcurves)
    return out
