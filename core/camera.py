"""Pinhole (perspective) and orthographic cameras; pixel row 0 is the top of the image."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .checks import number, positive_int, unit3, vec3
from .errors import SceneError

PROJECTIONS = ("perspective", "orthographic")


@dataclass
class Camera:
    """A camera frame plus its view plane.

    fov_y is the full vertical field of view in degrees (perspective); ortho_height the
    vertical extent of the view in scene units (orthographic). shift_x/shift_y move the
    view plane in units of its larger side, as Blender's lens shift does. Rays start at
    clip_start and end at clip_end, measured along the view axis.
    """
    position: tuple = (0.0, -8.0, 3.0)
    forward: tuple = (0.0, 1.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    fov_y: float = 40.0
    width: int = 640
    height: int = 480
    projection: str = "perspective"
    ortho_height: float = 10.0
    shift_x: float = 0.0
    shift_y: float = 0.0
    clip_start: float = 0.0
    clip_end: float = math.inf

    def __post_init__(self):
        self.position = vec3(self.position, "camera: position")
        self.forward = unit3(self.forward, "camera: forward")
        up = vec3(self.up, "camera: up")
        right = np.cross(self.forward, up)
        if np.linalg.norm(right) < 1e-12 * max(1.0, np.linalg.norm(up)):
            raise SceneError(f"camera: up {up.tolist()} is parallel to the view direction "
                             f"{self.forward.tolist()}")
        self.right = right / np.linalg.norm(right)
        self.up = np.cross(self.right, self.forward)
        self.width = positive_int(self.width, "camera: width")
        self.height = positive_int(self.height, "camera: height")
        if self.projection not in PROJECTIONS:
            raise SceneError(f"camera: projection must be one of {PROJECTIONS}, "
                             f"got {self.projection!r}")
        self.fov_y = number(self.fov_y, "camera: fov_y", low=0, low_open=True)
        if self.fov_y >= 180:
            raise SceneError(f"camera: fov_y must be < 180 degrees, got {self.fov_y}")
        self.ortho_height = number(self.ortho_height, "camera: ortho_height", low=0, low_open=True)
        self.shift_x = number(self.shift_x, "camera: shift_x")
        self.shift_y = number(self.shift_y, "camera: shift_y")
        self.clip_start = number(self.clip_start, "camera: clip_start", low=0)
        # Unbounded by default: inf is the one non-finite value that means something here.
        self.clip_end = (math.inf if self.clip_end == math.inf
                         else number(self.clip_end, "camera: clip_end", low=0))
        if not self.clip_end > self.clip_start:
            raise SceneError(f"camera: clip_end ({self.clip_end}) must exceed clip_start "
                             f"({self.clip_start})")

    @classmethod
    def look_at(cls, eye, target, up=(0.0, 0.0, 1.0), fov_y=40.0, width=640, height=480,
                **kwargs) -> "Camera":
        eye = vec3(eye, "camera: eye")
        target = vec3(target, "camera: target")
        if np.array_equal(eye, target):
            raise SceneError(f"camera: eye and target are the same point {eye.tolist()}")
        return cls(position=eye, forward=target - eye, up=up, fov_y=fov_y, width=width,
                   height=height, **kwargs)

    def with_resolution(self, width: int, height: int) -> "Camera":
        return replace(self, width=width, height=height)

    @property
    def view_half_extent(self) -> tuple[float, float]:
        """Half width and half height of the view plane (at distance 1 for perspective)."""
        half_h = (math.tan(math.radians(self.fov_y) / 2) if self.projection == "perspective"
                  else self.ortho_height / 2)
        return half_h * self.width / self.height, half_h

    def project(self, point) -> tuple[float, float, float] | None:
        """Where a world point lands on the film, in pixels (x right, y down), and how many
        pixels one scene unit there spans; None behind a perspective camera."""
        v = np.asarray(point, dtype=np.float64) - self.position
        z = float(v @ self.forward)
        if self.projection == "perspective" and z <= 0:
            return None
        scale = 1.0 / z if self.projection == "perspective" else 1.0
        half_w, half_h = self.view_half_extent
        shift = 2 * max(half_w, half_h)
        sx = (v @ self.right) * scale - self.shift_x * shift
        sy = (v @ self.up) * scale - self.shift_y * shift
        px = (sx / half_w + 1) / 2 * self.width
        py = (1 - sy / half_h) / 2 * self.height
        return float(px), float(py), scale / half_h * self.height / 2

    def generate_rays(self, px: np.ndarray, py: np.ndarray):
        """Rays through film positions (px right, py down, in pixels).

        Returns origins, unit directions and the distance along each ray at which the far
        clip plane lies.
        """
        half_w, half_h = self.view_half_extent
        shift_scale = 2 * max(half_w, half_h)
        sx = (2 * px / self.width - 1) * half_w + self.shift_x * shift_scale
        sy = (1 - 2 * py / self.height) * half_h + self.shift_y * shift_scale
        offset = sx[:, None] * self.right + sy[:, None] * self.up
        n = len(px)
        if self.projection == "perspective":
            d = self.forward + offset
            d /= np.sqrt(np.einsum("ij,ij->i", d, d))[:, None]
            o = np.broadcast_to(self.position, (n, 3))
            along_axis = d @ self.forward
        else:
            d = np.broadcast_to(self.forward, (n, 3)).copy()
            o = self.position + offset
            along_axis = np.ones(n)
        t_start = self.clip_start / along_axis
        t_end = self.clip_end / along_axis
        return o + t_start[:, None] * d, d, t_end - t_start
