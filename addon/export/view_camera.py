"""A 3D view's matrices → core.Camera: what the viewport renders (pure math, no bpy).

Blender hands view_draw the region's view matrix (world → eye, OpenGL convention: the eye
looks down -Z with +Y up) and its window matrix (eye → clip). The window matrix already
holds everything the view shows: the lens, a user view's zoom, and in camera view the
camera's sensor fit, shift and the view's zoom and pan of the camera frame. Reading the
camera back from both therefore covers perspective and orthographic user views and the
camera view (whose region shows the camera's frame and the border around it) alike.
"""
from __future__ import annotations

import math

import numpy as np

from ...core import Camera, SceneError


def _matrix(m, name: str) -> np.ndarray:
    arr = np.array([list(row) for row in m], dtype=np.float64)
    if arr.shape != (4, 4) or not np.isfinite(arr).all():
        raise SceneError(f"viewport: the {name} is not a finite 4x4 matrix")
    return arr


def view_camera(view_matrix, window_matrix, width: int, height: int) -> Camera:
    """The core camera whose width x height image is exactly the region's picture."""
    view = _matrix(view_matrix, "view matrix")
    proj = _matrix(window_matrix, "window matrix")
    eye = np.linalg.inv(view)                       # eye → world
    frame = dict(position=eye[:3, 3], forward=-eye[:3, 2], up=eye[:3, 1],
                 width=int(width), height=int(height))
    if proj[3, 3] == 0.0:
        return _perspective(proj, frame)
    return _orthographic(proj, frame)


def _shift(centre_x: float, centre_y: float, half_w: float, half_h: float) -> dict:
    """core's shift: the view plane's centre offset in units of its larger side."""
    larger = 2.0 * max(half_w, half_h)
    return dict(shift_x=centre_x / larger, shift_y=centre_y / larger)


def _perspective(proj: np.ndarray, frame: dict) -> Camera:
    # At distance 1 in front of the eye: x_ndc = P00 x - P02, so the half extent is 1/P00
    # and the view's centre sits at P02/P00 (an off-centre window: shift, camera view pan).
    half_w, half_h = 1.0 / proj[0, 0], 1.0 / proj[1, 1]
    near = proj[2, 3] / (proj[2, 2] - 1.0)
    far = proj[2, 3] / (proj[2, 2] + 1.0)
    return Camera(fov_y=math.degrees(2.0 * math.atan(half_h)),
                  clip_start=max(near, 0.0), clip_end=far if far > near else math.inf,
                  **_shift(proj[0, 2] * half_w, proj[1, 2] * half_h, half_w, half_h), **frame)


def _orthographic(proj: np.ndarray, frame: dict) -> Camera:
    # x_ndc = P00 x + P03: half extent 1/P00, centre at -P03/P00.
    half_w, half_h = 1.0 / proj[0, 0], 1.0 / proj[1, 1]
    near = (proj[2, 3] + 1.0) / proj[2, 2]
    far = (proj[2, 3] - 1.0) / proj[2, 2]
    near, far = min(near, far), max(near, far)
    # A user ortho view puts its near plane behind the eye (negative): core starts rays at
    # the eye, so move the eye back to the near plane instead.
    frame = dict(frame, position=frame["position"] + near * frame["forward"])
    return Camera(projection="orthographic", ortho_height=2.0 * half_h,
                  clip_start=0.0, clip_end=far - near,
                  **_shift(-proj[0, 3] * half_w, -proj[1, 3] * half_h, half_w, half_h),
                  **frame)
