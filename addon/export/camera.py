"""Scene camera and render settings → core.Camera plus the pixel window of a border render.

Blender's sensor fit decides which image side the sensor (or orthographic scale) spans;
its lens shift is measured in units of that side. core.Camera works with a vertical
field of view and shifts in units of the larger side, so both are converted here.

Depth of field is Cycles' thin lens: aperture radius = focal length / (2 · f-stop) (in
metres; 1 / (2 · f-stop) for an orthographic camera), focused at the focus distance or at
the focus object's depth along the view axis. Any other object used as the camera (an
Empty, say) has what Cycles gives it: Blender's defaults for a camera it cannot read.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

from ...core import Camera, SceneError
from .report import ExportReport

# What Cycles renders through an object that is not a camera (blender_camera_init):
# a 50 mm lens on a 36 × 24 mm sensor, fitted automatically, clipping 1e-5 to 1e5, no
# shift and no depth of field.
NON_CAMERA_DEFAULTS = SimpleNamespace(
    type="PERSP", lens=50.0, sensor_width=36.0, sensor_height=24.0, sensor_fit="AUTO",
    shift_x=0.0, shift_y=0.0, clip_start=1e-5, clip_end=1e5, ortho_scale=1.0,
    dof=SimpleNamespace(use_dof=False))


def output_size(render) -> tuple[int, int]:
    scale = render.resolution_percentage / 100.0
    return max(1, int(render.resolution_x * scale)), max(1, int(render.resolution_y * scale))


def border_window(render, width: int, height: int):
    """The border as a core window (row 0 at the top), or None for the whole frame.

    Blender truncates border fractions to whole pixels, with y measured from the bottom.
    """
    if not render.use_border:
        return None
    x0, x1 = int(render.border_min_x * width), int(render.border_max_x * width)
    y0, y1 = int(render.border_min_y * height), int(render.border_max_y * height)
    if x1 <= x0 or y1 <= y0:
        raise SceneError("render border holds no pixels: widen it (Output properties → "
                         "Format → Render Region) or turn it off")
    return (x0, height - y1, x1, height - y0)


def export_camera(scene, depsgraph, report: ExportReport) -> Camera:
    obj = scene.camera
    if obj is not None:
        # The evaluated camera: the original's matrix may never have been computed
        # (a script that set its rotation, then `blender -b … -f 1`).
        obj = obj.evaluated_get(depsgraph)
    if obj is None:
        raise SceneError("the scene has no active camera: add a camera and make it active "
                         "(Scene properties → Camera)")
    width, height = output_size(scene.render)
    if scene.render.pixel_aspect_x != scene.render.pixel_aspect_y:
        report.warn(f"camera {obj.name!r}", "non-square pixel aspect is not supported; "
                    "square pixels are rendered")
    cam = obj.data if obj.type == "CAMERA" else NON_CAMERA_DEFAULTS
    matrix = obj.matrix_world
    frame = dict(position=tuple(matrix.translation),
                 forward=tuple(-matrix.col[2].xyz), up=tuple(matrix.col[1].xyz),
                 width=width, height=height, clip_start=cam.clip_start, clip_end=cam.clip_end)
    frame.update(_lens(cam, obj, depsgraph, report))
    fit_is_x, sensor = _sensor_fit(cam, width, height)
    aspect = height / width
    # The fitted side as a share of the larger side: Blender's shift unit over core's.
    larger = max(1.0, aspect) if fit_is_x else max(1.0, 1.0 / aspect)
    shift = dict(shift_x=cam.shift_x / larger, shift_y=cam.shift_y / larger)
    if cam.type == "ORTHO":
        ortho_height = cam.ortho_scale * (aspect if fit_is_x else 1.0)
        return Camera(projection="orthographic", ortho_height=ortho_height, **frame, **shift)
    if cam.type != "PERSP":
        report.warn(f"camera {obj.name!r}", f"{cam.type.lower()} projection is not "
                    f"supported; rendered as perspective")
    half = sensor / (2.0 * cam.lens)
    half_h = half * aspect if fit_is_x else half
    return Camera(fov_y=math.degrees(2.0 * math.atan(half_h)), **frame, **shift)


def _lens(cam, obj, depsgraph, report: ExportReport) -> dict:
    """The thin lens of Blender's depth of field settings, as Cycles reads them."""
    dof = cam.dof
    if not dof.use_dof:
        return {}
    owner = f"camera {obj.name!r}"
    fstop = max(dof.aperture_fstop, 1e-5)         # Cycles' floor
    radius = 1.0 / (2 * fstop) if cam.type == "ORTHO" else cam.lens * 1e-3 / (2 * fstop)
    if dof.aperture_ratio != 1.0:
        report.warn(owner, "an anamorphic aperture (ratio ≠ 1) is not supported; a round "
                    "one is used")
    blades = dof.aperture_blades if dof.aperture_blades >= 3 else 0   # Cycles: < 3 is round
    focus = _focus_distance(dof, obj, depsgraph)
    if focus <= 0:
        report.warn(owner, "a focus distance of 0 is not supported; depth of field is off")
        return {}
    return dict(aperture_radius=radius, focus_distance=focus, aperture_blades=blades,
                aperture_rotation=math.degrees(dof.aperture_rotation))


def _focus_distance(dof, obj, depsgraph) -> float:
    """The focus distance, or the focus object's depth along the view axis (Cycles)."""
    target = dof.focus_object
    if target is None:
        return float(dof.focus_distance)
    target = target.evaluated_get(depsgraph)
    view = obj.matrix_world.col[2].xyz.normalized()
    return abs(view.dot(obj.matrix_world.translation - target.matrix_world.translation))


def report_motion_blur(scene, report: ExportReport) -> None:
    """An export of the frame's instant alone (a material preview, or a caller that asked
    for no time slices) while Motion Blur is on: say so when something is animated (an
    object, its data or its shape keys with an action or drivers: a cheap test that needs
    no frame change). A final render samples the shutter (addon/export/motion.py)."""
    if not scene.render.use_motion_blur:
        return
    moving = [o.name for o in scene.objects if _animated(o)]
    if moving:
        report.warn("render", f"motion blur is not simulated; {moving[0]!r}"
                    f"{f' and {len(moving) - 1} more' if len(moving) > 1 else ''} rendered at "
                    f"the frame's instant, sharp")


def _animated(obj) -> bool:
    """An action or drivers on the object, its data (a mesh, curve, armature, camera: not
    a light's, whose power or colour Cycles does not blur) or the data's shape keys."""
    data = obj.data if obj.type != "LIGHT" else None
    keys = getattr(data, "shape_keys", None) if data is not None else None
    for owner in (obj, data, keys):
        anim = getattr(owner, "animation_data", None) if owner is not None else None
        if anim is not None and (anim.action is not None or len(anim.drivers)):
            return True
    return False


def _sensor_fit(cam, width: int, height: int) -> tuple[bool, float]:
    """Whether the sensor spans the image width, and the sensor size along that side."""
    if cam.sensor_fit == "HORIZONTAL":
        return True, cam.sensor_width
    if cam.sensor_fit == "VERTICAL":
        return False, cam.sensor_height
    return width >= height, cam.sensor_width
