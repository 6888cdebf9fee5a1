"""Pinhole (perspective) and orthographic cameras, optionally with a thin lens (depth of
field, as Cycles models it); pixel row 0 is the top of the image."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..checks import number, positive_int, unit3, vec3
from ..errors import SceneError
from ..sampling import stratified, uniform

PROJECTIONS = ("perspective", "orthographic")
MAX_BLADES = 64     # Blender's own limit for aperture blades
# Random-number dimensions of the lens sample (core/sampling.py keeps 0-15 for the camera):
# its two coordinates, and the random ranks that pair lens strata with pixel strata.
DIM_LENS_U, DIM_LENS_V, DIM_LENS_PAIRING = 2, 3, 4


@dataclass
class Camera:
    """A camera frame plus its view plane.

    fov_y is the full vertical field of view in degrees (perspective); ortho_height the
    vertical extent of the view in scene units (orthographic). shift_x/shift_y move the
    view plane in units of its larger side, as Blender's lens shift does. Rays start at
    clip_start and end at clip_end, measured along the view axis.

    Depth of field: a thin lens of aperture_radius (scene units; 0 is a pinhole) focused on
    the plane focus_distance along the view axis, its aperture a disk or, with
    aperture_blades >= 3, a regular polygon turned by aperture_rotation degrees.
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
    aperture_radius: float = 0.0
    focus_distance: float = 10.0
    aperture_blades: int = 0
    aperture_rotation: float = 0.0

    def __post_init__(self):
        self.position = vec3(self.position, "camera: position")
        self.forward = unit3(self.forward, "camera: forward")
        up = vec3(self.up, "camera: up")
        if np.any(up != 0):     # only its direction matters: [0, 0, 1e-300] is up
            up = unit3(up, "camera: up")
        right = np.cross(self.forward, up)
        if np.linalg.norm(right) < 1e-12:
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
        self._check_lens()

    def _check_lens(self) -> None:
        self.aperture_radius = number(self.aperture_radius, "camera: aperture_radius", low=0)
        self.focus_distance = number(self.focus_distance, "camera: focus_distance", low=0,
                                     low_open=True)
        blades = self.aperture_blades
        if isinstance(blades, bool) or not isinstance(blades, (int, np.integer)) or not (
                blades == 0 or 3 <= blades <= MAX_BLADES):
            raise SceneError(f"camera: aperture_blades must be 0 (a round aperture) or a whole "
                             f"number from 3 to {MAX_BLADES}, got {blades!r}")
        self.aperture_blades = int(blades)
        self.aperture_rotation = number(self.aperture_rotation, "camera: aperture_rotation")

    @property
    def has_lens(self) -> bool:
        """Whether the camera blurs what lies off its plane of focus."""
        return self.aperture_radius > 0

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

    def generate_rays(self, px: np.ndarray, py: np.ndarray, lens_u=None, lens_v=None):
        """Rays through film positions (px right, py down, in pixels), through the lens at
        the aperture samples (lens_u, lens_v) in [0, 1)² where the camera has a lens.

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
        if self.has_lens and lens_u is not None:
            o, d = self._through_lens(o, d, along_axis, lens_u, lens_v)
        return o + t_start[:, None] * d, d, t_end - t_start

    def _through_lens(self, o, d, along_axis, lens_u, lens_v):
        """Cycles' thin lens: the ray leaves a point of the aperture for the point where the
        pinhole ray meets the plane of focus. The clip distances stay those of the pinhole
        ray, measured along the new one (as Cycles does)."""
        ax, ay = aperture_point(lens_u, lens_v, self.aperture_blades,
                                math.radians(self.aperture_rotation))
        lens = (self.aperture_radius * ax)[:, None] * self.right + \
            (self.aperture_radius * ay)[:, None] * self.up
        focus = o + (self.focus_distance / along_axis)[:, None] * d
        o = o + lens
        d = focus - o
        return o, d / np.sqrt(np.einsum("ij,ij->i", d, d))[:, None]


def lens_samples(key: np.ndarray, which: np.ndarray, spp: int, seed: int):
    """Aperture samples in [0, 1)² for camera samples that come in whole pixels: spp in a
    row, `which` = 0..spp-1 each.

    They are stratified like the pixel samples, so that a pixel's spp samples cover the
    whole aperture, and each pixel pairs its lens strata with its pixel strata by a random
    permutation of its own (the rank of a random number per sample): a fixed pairing would
    tie lens position to film position and leave an error that no sample count removes.
    The disagreement of a blurred pixel's samples is then that of its whole circle of
    confusion, which is what the adaptive sampler looks at."""
    ranks = np.argsort(np.argsort(uniform(key, DIM_LENS_PAIRING, seed).reshape(-1, spp),
                                  axis=1, kind="stable"), axis=1, kind="stable").ravel()
    return stratified(ranks, spp, uniform(key, DIM_LENS_U, seed),
                      uniform(key, DIM_LENS_V, seed))


def aperture_point(u: np.ndarray, v: np.ndarray, blades: int, rotation: float):
    """A point of the unit aperture from (u, v) in [0, 1)²: Shirley's concentric map onto
    the disk, or, with blades >= 3, Cycles' uniform sampling of a regular polygon whose
    corners lie on the unit circle (one triangle per blade, the first turned by rotation)."""
    if blades == 0:
        a, b = 2 * u - 1, 2 * v - 1
        first = np.abs(a) > np.abs(b)
        r = np.where(first, a, b)
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(first, np.pi / 4 * b / a, np.pi / 2 - np.pi / 4 * a / b)
        phi = np.where(r == 0, 0.0, phi)
        return r * np.cos(phi), r * np.sin(phi)
    corner = np.floor(u * blades)
    s = np.sqrt(u * blades - corner)
    t = v * s
    s = 1 - s
    half = np.pi / blades
    x, y = (s + t) * np.cos(half), (s - t) * np.sin(half)
    turn = rotation + corner * 2 * np.pi / blades
    return np.cos(turn) * x - np.sin(turn) * y, np.sin(turn) * x + np.cos(turn) * y
