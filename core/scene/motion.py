"""Motion over the shutter: transforms at step times, and the instants a render samples.

Cook, Porter and Carpenter 1984 spread a pixel's samples over the time the shutter is
open. Whitted buckets them: the render is `time_slices` renders of the scene as it stands
at one instant each, every slice taking its share of the samples (its own seed, so its
pixel jitter is not the others'), averaged by their sample counts
(core/integrator/shutter.py). Every ray of a sample, shadow and mirror rays included, so
sees the one instant its camera ray saw.

Time is the shutter's own: 0 when it opens, 1 when it closes. The shutter curve (how far
open it is at each moment, Blender's Shutter Curve) weighs the instants: slice k sits at
the curve's inverse CDF at (k + 1/2) / K, the midpoint of its equal-weight stratum (a
fixed point, not a jittered one: the same seed gives the same picture, and an exporter can
ask for its transforms at exactly those instants, so that none is interpolated).

What moves is given at step times: the camera's camera-to-world matrix, instances'
object-to-world matrices (Blender's convention: the camera looks down its -Z, +Y is up),
and meshes' vertices (deformation: shape keys, armatures), with their normals. Between
steps a transform is interpolated as Cycles does (transform_motion_decompose): translation
and stretch linearly, rotation by quaternion slerp, so that a turning cube keeps its size;
vertices linearly, normals linearly and renormalised. Lights do not move.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import SceneError
from ..limits import MAX_COORDINATE, MAX_MOTION_STEPS
from .instances import _matrices

CURVE_POINTS_MAX = 4096


@dataclass
class Motion:
    times: np.ndarray                 # (S,) step times in [0, 1], increasing
    camera: np.ndarray | None = None  # (S, 4, 4) camera-to-world per step, or None
    instances: dict = field(default_factory=dict)   # instance index → (S, 4, 4)
    # The shutter's openness at len(curve) evenly spaced instants from 0 to 1, linear
    # between them; None: fully open throughout (a box, Blender's default curve).
    curve: np.ndarray | None = None
    # mesh index → (S, N, 3) vertices per step (deformation), and optionally their normals
    meshes: dict = field(default_factory=dict)
    mesh_normals: dict = field(default_factory=dict)

    def __post_init__(self):
        self.times = _step_times(self.times)
        s = len(self.times)
        if self.camera is not None:
            self.camera = _steps(self.camera, s, "motion: camera")
        if not isinstance(self.instances, dict):
            raise SceneError(f"motion: instances must map instance indices to (S, 4, 4) "
                             f"matrices, got {type(self.instances).__name__}")
        checked = {}
        for key, value in self.instances.items():
            if isinstance(key, bool) or not isinstance(key, (int, np.integer)) or key < 0:
                raise SceneError(f"motion: instances key {key!r} must be an instance index "
                                 f"(a whole number >= 0)")
            checked[int(key)] = _steps(value, s, f"motion: instances[{int(key)}]")
        self.instances = checked
        self.meshes = _vertex_steps(self.meshes, s, "meshes")
        self.mesh_normals = _vertex_steps(self.mesh_normals, s, "mesh_normals")
        stray = set(self.mesh_normals) - set(self.meshes)
        if stray:
            raise SceneError(f"motion: mesh_normals[{min(stray)}] has no meshes[{min(stray)}] "
                             f"(vertices) to go with")
        if self.curve is not None:
            self.curve = _curve(self.curve)

    @property
    def moves(self) -> bool:
        """Whether anything changes over the shutter (else the render is one instant)."""
        stacks = ([self.camera] if self.camera is not None else []) + \
            list(self.instances.values()) + list(self.meshes.values())
        return any(not np.allclose(m, m[0], rtol=0.0, atol=1e-12 * max(1.0, np.abs(m).max()))
                   for m in stacks)

    def check_against(self, scene) -> None:
        """Raise SceneError if an instance index names no instance of `scene`."""
        count = len(scene.instances)
        for k in self.instances:
            if k >= count:
                raise SceneError(f"motion: instances[{k}] names no instance: the scene has "
                                 f"{count} (core/scene/instances.py)")
        for name, table in (("meshes", self.meshes), ("mesh_normals", self.mesh_normals)):
            for k, steps in table.items():
                if k >= len(scene.meshes):
                    raise SceneError(f"motion: {name}[{k}] names no mesh: the scene has "
                                     f"{len(scene.meshes)}")
                n = len(scene.meshes[k].vertices)
                if steps.shape[1] != n:
                    raise SceneError(f"motion: {name}[{k}] gives {steps.shape[1]} vertices a "
                                     f"step; mesh {k} has {n}")

    def slice_times(self, count: int) -> np.ndarray:
        """(count,) instants of the slices: the curve's inverse CDF at stratum midpoints."""
        u = (np.arange(count) + 0.5) / count
        if self.curve is None:
            return u
        return inverse_cdf(self.curve, u)

    def scene_at(self, scene, t: float):
        """A copy of `scene` as it stands at shutter time t (the meshes are shared)."""
        moved = copy.copy(scene)
        moved.motion = None
        if self.camera is not None:
            m = interpolate(self.times, self.camera, t)
            moved.camera = replace(scene.camera, position=m[:3, 3], forward=-m[:3, 2],
                                   up=m[:3, 1])
        if self.instances:
            matrices = scene.instances.columns.matrix.copy()
            for k, steps in self.instances.items():
                matrices[k] = interpolate(self.times, steps, t)
            moved.instances = scene.instances.moved(matrices)
        if self.meshes:
            moved.meshes = list(scene.meshes)
            for k, steps in self.meshes.items():
                normals = self.mesh_normals.get(k)
                moved.meshes[k] = replace(
                    scene.meshes[k], vertices=lerp_steps(self.times, steps, t),
                    normals=(scene.meshes[k].normals if normals is None
                             else unit_rows(lerp_steps(self.times, normals, t))))
        return moved


def bracket(times: np.ndarray, t: float) -> tuple[int, float]:
    """(i, w): t lies w of the way from step i to step i + 1; w is 0 at or before the
    first step, and i the last step (w 0) at or after it."""
    if len(times) == 1 or t <= times[0]:
        return 0, 0.0
    if t >= times[-1]:
        return len(times) - 1, 0.0
    i = int(np.searchsorted(times, t, side="right") - 1)
    return i, float((t - times[i]) / (times[i + 1] - times[i]))


def lerp_steps(times: np.ndarray, steps: np.ndarray, t: float) -> np.ndarray:
    """(N, 3) rows at time t, linear between the nearest two steps."""
    i, w = bracket(times, t)
    if w == 0.0:
        return steps[i].copy()
    return np.ascontiguousarray((1 - w) * steps[i] + w * steps[i + 1])


def unit_rows(v: np.ndarray) -> np.ndarray:
    """Rows made unit length; a zero row stays zero (the core then uses the face normal)."""
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return np.where(length > 0, v / np.where(length > 0, length, 1.0), 0.0)


def inverse_cdf(curve: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Where the piecewise-linear density `curve` over [0, 1] has accumulated u of its
    weight (within each piece the CDF is quadratic; solved exactly)."""
    n = len(curve) - 1
    x = np.linspace(0.0, 1.0, n + 1)
    pieces = 0.5 * (curve[:-1] + curve[1:]) / n
    cdf = np.concatenate([[0.0], np.cumsum(pieces)])
    target = np.asarray(u) * cdf[-1]
    i = np.clip(np.searchsorted(cdf, target, side="right") - 1, 0, n - 1)
    a, b = curve[i], curve[i + 1]
    need = target - cdf[i]                      # weight to cover inside piece i
    h = 1.0 / n
    slope = (b - a) / h
    # a·s + slope·s²/2 = need for s in [0, h]
    with np.errstate(divide="ignore", invalid="ignore"):
        quad = (-a + np.sqrt(np.maximum(a * a + 2.0 * slope * need, 0.0))) / slope
    linear = np.where(a > 0, need / np.where(a > 0, a, 1.0), 0.0)
    s = np.where(np.abs(slope) > 1e-12, quad, linear)
    return np.clip(x[i] + np.clip(s, 0.0, h), 0.0, 1.0)


def interpolate(times: np.ndarray, steps: np.ndarray, t: float) -> np.ndarray:
    """The 4x4 transform at time t between the nearest two steps (module docstring)."""
    i, w = bracket(times, t)
    if w == 0.0:
        return steps[i].copy()
    (r0, p0), (r1, p1) = polar(steps[i][:3, :3]), polar(steps[i + 1][:3, :3])
    out = np.eye(4)
    out[:3, :3] = quaternion_matrix(slerp(matrix_quaternion(r0), matrix_quaternion(r1), w)) \
        @ ((1 - w) * p0 + w * p1)
    out[:3, 3] = (1 - w) * steps[i][:3, 3] + w * steps[i + 1][:3, 3]
    return out


def polar(linear: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """linear = R @ P with R a proper rotation and P symmetric (negative for a mirror)."""
    u, s, vt = np.linalg.svd(linear)
    r = u @ vt
    p = vt.T @ np.diag(s) @ vt
    if np.linalg.det(r) < 0:        # a mirror: -R is a rotation in 3D, -P carries the flip
        r, p = -r, -p
    return r, p


def matrix_quaternion(r: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method: the largest diagonal first)."""
    trace = np.trace(r)
    cases = [trace, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(cases))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[m, m])
        q = [0.0] * 4
        q[0] = (r[m, j] - r[j, m]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + m] = (r[m, i] + r[i, m]) / s
    return np.array(q) / np.linalg.norm(q)


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def slerp(q0: np.ndarray, q1: np.ndarray, w: float) -> np.ndarray:
    """The shorter arc from q0 to q1 at fraction w."""
    dot = float(np.dot(q0, q1))
    if dot < 0:
        q1, dot = -q1, -dot
    if dot > 0.9995:                       # nearly parallel: lerp is exact enough
        q = (1 - w) * q0 + w * q1
        return q / np.linalg.norm(q)
    angle = np.arccos(dot)
    return (np.sin((1 - w) * angle) * q0 + np.sin(w * angle) * q1) / np.sin(angle)


def _step_times(value) -> np.ndarray:
    try:
        t = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError("motion: times must be numbers in [0, 1]") from None
    if t.ndim != 1 or not 1 <= len(t) <= MAX_MOTION_STEPS:
        raise SceneError(f"motion: times must be a list of 1 to {MAX_MOTION_STEPS} step "
                         f"times, got shape {t.shape}")
    if not np.isfinite(t).all() or t.min() < 0 or t.max() > 1:
        raise SceneError(f"motion: times must lie in [0, 1] (0: the shutter opens, 1: it "
                         f"closes), got {t.tolist()}")
    if np.any(np.diff(t) <= 0):
        raise SceneError(f"motion: times must increase strictly, got {t.tolist()}")
    return t


def _steps(value, count: int, where: str) -> np.ndarray:
    try:
        m = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: must be {count} matrices of 4 rows of 4 numbers") from None
    if m.shape != (count, 4, 4):
        raise SceneError(f"{where}: expected shape ({count}, 4, 4), one matrix per step "
                         f"time, got {m.shape}")
    try:
        return _matrices(m, 0)
    except SceneError as error:                 # reworded with its own place
        raise SceneError(str(error).replace("instances[", f"{where}: step [", 1)) from None


def _vertex_steps(value, count: int, name: str) -> dict:
    """{mesh index: (count, N, 3) float64}, every entry checked."""
    if not isinstance(value, dict):
        raise SceneError(f"motion: {name} must map mesh indices to (S, N, 3) arrays, got "
                         f"{type(value).__name__}")
    out = {}
    for key, steps in value.items():
        if isinstance(key, bool) or not isinstance(key, (int, np.integer)) or key < 0:
            raise SceneError(f"motion: {name} key {key!r} must be a mesh index (a whole "
                             f"number >= 0)")
        where = f"motion: {name}[{int(key)}]"
        try:
            a = np.asarray(steps, dtype=np.float64)
        except (TypeError, ValueError):
            raise SceneError(f"{where}: must be {count} steps of N rows of 3 numbers") from None
        if a.ndim != 3 or a.shape[0] != count or a.shape[2] != 3:
            raise SceneError(f"{where}: expected shape ({count}, N, 3), one row per vertex "
                             f"per step time, got {a.shape}")
        if not np.isfinite(a).all():
            raise SceneError(f"{where}: values must be finite")
        if np.abs(a).max(initial=0.0) > MAX_COORDINATE:
            raise SceneError(f"{where}: a coordinate lies beyond ±{MAX_COORDINATE:g}, where "
                             f"float32 geometry breaks down")
        out[int(key)] = np.ascontiguousarray(a)
    return out


def _curve(value) -> np.ndarray:
    try:
        c = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SceneError("motion: curve must be numbers >= 0") from None
    if c.ndim != 1 or not 2 <= len(c) <= CURVE_POINTS_MAX:
        raise SceneError(f"motion: curve must list 2 to {CURVE_POINTS_MAX} values, got "
                         f"shape {c.shape}")
    if not np.isfinite(c).all() or c.min() < 0:
        raise SceneError(f"motion: curve values must be finite and >= 0, got min "
                         f"{float(np.nanmin(c)) if np.isfinite(c).any() else c[0]}")
    if c.max() <= 0:
        raise SceneError("motion: curve is 0 everywhere: the shutter never opens")
    return c
