"""Scene camera and render settings → core.Camera plus the pixel window of a border render.

Blender's sensor fit decides which image side the sensor (or orthographic scale) spans;
its lens shift is measured in units of that side. core.Camera works with a vertical
field of view and shifts in units of the larger side, so both are converted here.
"""
from __future__ import annotations

import math

from ...core import Camera, SceneError
from .report import ExportReport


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
    if obj.type != "CAMERA":
        raise SceneError(f"the active camera {obj.name!r} is a {obj.type.lower()}, not a "
                         f"camera object")
    cam = obj.data
    matrix = obj.matrix_world
    frame = dict(position=tuple(matrix.translation),
                 forward=tuple(-matrix.col[2].xyz), up=tuple(matrix.col[1].xyz),
                 width=width, height=height, clip_start=cam.clip_start, clip_end=cam.clip_end)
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


def _sensor_fit(cam, width: int, height: int) -> tuple[bool, float]:
    """Whether the sensor spans the image width, and the sensor size along that side."""
    if cam.sensor_fit == "HORIZONTAL":
        return True, cam.sensor_width
    if cam.sensor_fit == "VERTICAL":
        return False, cam.sensor_height
    return width >= height, cam.sensor_width
