"""Embree behind one small interface, from whichever Embree this process can use safely.

Two ways in. The NumPy reference back end queries batches from Python: through embreex's
`run()` (Embree 4), or, where the process already has Embree 3 loaded, as Blender builds
that link it for Cycles do (Debian's Blender 3.4), through Embree 3's stream queries
(rtcIntersect1M / rtcOccluded1M): both libraries export the same `rtc*` symbol names, so
embreex's calls would land in Embree 3 and crash. WHITTED_EMBREE=embreex|embree3 forces a
choice (tests use it).

The compiled back end builds a NativeScene through Embree's C API with ctypes (which
releases the GIL for every call, the BVH build included) and traces it from inside its
kernels (core/kernels/embree.py): Embree 4 from the library the embreex wheel ships, or
the Embree 3 the process links.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
from pathlib import Path

import numpy as np

BACKENDS = ("embreex", "embree3")


def loaded_embree3() -> str | None:
    """Path of an Embree 3 library mapped into this process, if any (Linux only)."""
    maps = Path("/proc/self/maps")
    if not maps.exists():
        return None
    for line in maps.read_text().splitlines():
        if "libembree3" in line:
            return line.split()[-1]
    return None


def backend_name() -> str:
    forced = os.environ.get("WHITTED_EMBREE", "")
    if forced:
        if forced not in BACKENDS:
            raise RuntimeError(f"WHITTED_EMBREE must be one of {BACKENDS}, got {forced!r}")
        return forced
    return "embree3" if loaded_embree3() else "embreex"


def new_scene():
    """An empty robust (watertight) scene of the backend this process should use."""
    return NativeScene(3) if backend_name() == "embree3" else EmbreexScene()


class EmbreexScene:
    def __init__(self):
        from embreex import rtcore_scene
        self._scene = rtcore_scene.EmbreeScene()

    def add_triangles(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        from embreex.mesh_construction import TriangleMesh
        TriangleMesh(self._scene, np.ascontiguousarray(vertices, np.float32),
                     np.ascontiguousarray(triangles, np.int32))

    def commit(self) -> None:
        # embreex commits on the first query: do it now, before threads share the scene.
        self._scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))

    def intersect(self, o, d, tfar) -> dict:
        return self._scene.run(o, d, dists=tfar, output=1)

    def occluded(self, o, d, tfar) -> np.ndarray:
        return self._scene.run(o, d, dists=tfar, query="OCCLUDED") == 0


# -- Embree's C API through ctypes ---------------------------------------------------------
_RAY = [("org", "<f4", 3), ("tnear", "<f4"), ("dir", "<f4", 3), ("time", "<f4"),
        ("tfar", "<f4"), ("mask", "<u4"), ("id", "<u4"), ("flags", "<u4")]
_HIT = [("Ng", "<f4", 3), ("u", "<f4"), ("v", "<f4"), ("primID", "<u4"), ("geomID", "<u4"),
        ("instID", "<u4")]
RAY_DTYPE = np.dtype(_RAY)             # struct RTCRay, 48 bytes
RAYHIT_DTYPE = np.dtype(_RAY + _HIT)   # struct RTCRayHit, 80 bytes
INVALID_ID = 0xFFFFFFFF
GEOMETRY_TYPE_TRIANGLE = 0
GEOMETRY_TYPE_INSTANCE = 121
FORMAT_FLOAT3X4_ROW_MAJOR = 0x9134
# Embree 3's RTCIntersectContext: flags, filter, then (one instance level, as Debian builds
# it) instID[0] at byte 16, which must start invalid or instances are never entered.
CONTEXT_INST_ID = 16
BUFFER_TYPE_INDEX, BUFFER_TYPE_VERTEX = 0, 1
FORMAT_UINT3, FORMAT_FLOAT3 = 0x5003, 0x9003
SCENE_FLAG_ROBUST = 1 << 2
# Embree 3 calls an RTCIntersectContext's filter (core/kernels/crossings.py) only in scenes
# built with this flag; Embree 4 is asked per query instead.
SCENE_FLAG_CONTEXT_FILTER = 1 << 3
ERROR_OUT_OF_MEMORY = 4          # RTC_ERROR_OUT_OF_MEMORY (rtcore_device.h)
_BUILD_CALLS = [
    ("rtcNewDevice", "vp", ["char_p"]),
    ("rtcGetDeviceError", "int", ["vp"]),
    ("rtcNewScene", "vp", ["vp"]),
    ("rtcSetSceneFlags", None, ["vp", "int"]),
    ("rtcNewGeometry", "vp", ["vp", "int"]),
    ("rtcSetSharedGeometryBuffer", None, ["vp", "int", "u32", "int", "vp", "size", "size",
                                          "size"]),
    ("rtcSetGeometryInstancedScene", None, ["vp", "vp"]),
    ("rtcSetGeometryTransform", None, ["vp", "u32", "int", "vp"]),
    ("rtcCommitGeometry", None, ["vp"]),
    ("rtcAttachGeometry", "u32", ["vp", "vp"]),
    ("rtcReleaseGeometry", None, ["vp"]),
    ("rtcCommitScene", None, ["vp"]),
    ("rtcReleaseScene", None, ["vp"])]
# Only Embree 3 has the stream queries; Embree 4 is traced one ray at a time from kernels.
_STREAM_CALLS = [("rtcIntersect1M", None, ["vp", "vp", "vp", "u32", "size"]),
                 ("rtcOccluded1M", None, ["vp", "vp", "vp", "u32", "size"])]
_C = {"vp": ctypes.c_void_p, "char_p": ctypes.c_char_p, "int": ctypes.c_int,
      "u32": ctypes.c_uint, "size": ctypes.c_size_t, None: None}
_libraries: dict = {}
_devices: dict = {}


def native_version() -> int:
    """The Embree major version the compiled back end traces: 3 where the process links
    Embree 3 (or WHITTED_EMBREE=embree3), else the embreex wheel's Embree 4."""
    return 3 if backend_name() == "embree3" else 4


def library_path(version: int) -> str:
    """Where Embree `version`'s shared library is: the one mapped into this process or
    installed (3), or the one inside the installed embreex wheel (4)."""
    if version == 3:
        path = loaded_embree3() or ctypes.util.find_library("embree3")
        if path is None:
            raise RuntimeError("WHITTED_EMBREE=embree3, but no Embree 3 library is installed")
        return path
    from importlib.metadata import PackageNotFoundError, distribution
    try:
        wheel = distribution("embreex")
    except PackageNotFoundError:
        raise RuntimeError("the embreex package is not installed: it carries Embree 4") from None
    for f in wheel.files or []:
        name = Path(str(f)).name
        if name.startswith(("libembree4", "embree4")) and (".so" in name or
                                                          name.endswith((".dll", ".dylib"))):
            return str(wheel.locate_file(f))
    raise RuntimeError("the installed embreex wheel has no Embree 4 library in it")


def library(version: int):
    """Embree `version`'s C API through ctypes, loaded once per process."""
    if version not in _libraries:
        lib = ctypes.CDLL(library_path(version))
        for name, res, args in _BUILD_CALLS + (_STREAM_CALLS if version == 3 else []):
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = _C[res], [_C[a] for a in args]
        _libraries[version] = lib
    return _libraries[version]


def _device(version: int):
    if version not in _devices:
        _devices[version] = library(version).rtcNewDevice(None)
    return _devices[version]


def _aligned(count: int, dtype: np.dtype) -> np.ndarray:
    """A zeroed record array whose first byte is 16-byte aligned, as Embree requires."""
    raw = np.zeros(count * dtype.itemsize + 16, dtype=np.uint8)
    start = (-raw.ctypes.data) % 16
    return raw[start:start + count * dtype.itemsize].view(dtype)


class NativeScene:
    """A robust (watertight) Embree scene built through the C API. `handle` is the
    RTCScene that kernels trace; `version` (3 or 4) says which argument order
    rtcIntersect1 and rtcOccluded1 take. Batched queries from Python exist on Embree 3."""

    def __init__(self, version: int | None = None):
        self.version = native_version() if version is None else version
        lib = self._lib = library(self.version)
        self._device = _device(self.version)
        self.handle = lib.rtcNewScene(self._device)
        if not self.handle:         # Embree's only answer when it cannot allocate one
            raise MemoryError(f"Embree {self.version} could not make a scene (out of memory)")
        lib.rtcSetSceneFlags(self.handle, SCENE_FLAG_ROBUST |
                             (SCENE_FLAG_CONTEXT_FILTER if self.version == 3 else 0))
        self._buffers = []    # Embree reads these in place: keep them alive with the scene
        # RTCIntersectContext (Embree 3): all-zero is "incoherent rays, no filter", and no
        # instance entered yet.
        self._context = ctypes.create_string_buffer(64)
        ctypes.c_uint32.from_buffer(self._context, CONTEXT_INST_ID).value = INVALID_ID
        self._children = []   # the scenes this one instances: alive as long as it is

    def __del__(self):
        if getattr(self, "handle", None):
            self._lib.rtcReleaseScene(self.handle)

    def add_triangles(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        lib = self._lib
        # Embree may read 16 bytes at the last float3: one padding row.
        verts = np.zeros((len(vertices) + 1, 3), np.float32)
        verts[:-1] = vertices
        tris = np.ascontiguousarray(triangles, np.uint32)
        geom = lib.rtcNewGeometry(self._device, GEOMETRY_TYPE_TRIANGLE)
        if not geom:
            raise MemoryError(f"Embree {self.version} could not make a mesh (out of memory)")
        lib.rtcSetSharedGeometryBuffer(geom, BUFFER_TYPE_VERTEX, 0, FORMAT_FLOAT3,
                                       verts.ctypes.data, 0, 12, len(vertices))
        lib.rtcSetSharedGeometryBuffer(geom, BUFFER_TYPE_INDEX, 0, FORMAT_UINT3,
                                       tris.ctypes.data, 0, 12, len(tris))
        lib.rtcCommitGeometry(geom)
        lib.rtcAttachGeometry(self.handle, geom)
        lib.rtcReleaseGeometry(geom)
        self._buffers += [verts, tris]

    def add_instances(self, child: "NativeScene", matrices: np.ndarray) -> int:
        """Instances of the committed scene `child`, one per (3, 4) object-to-world matrix
        (float32 rows); returns the geometry ID of the first (the others follow). Embree
        copies each transform, so only the child scene is kept alive."""
        lib = self._lib
        xfm = np.ascontiguousarray(matrices, np.float32).reshape(-1, 3, 4)
        first = None
        for k in range(len(xfm)):
            geom = lib.rtcNewGeometry(self._device, GEOMETRY_TYPE_INSTANCE)
            lib.rtcSetGeometryInstancedScene(geom, child.handle)
            lib.rtcSetGeometryTransform(geom, 0, FORMAT_FLOAT3X4_ROW_MAJOR, xfm[k].ctypes.data)
            lib.rtcCommitGeometry(geom)
            gid = lib.rtcAttachGeometry(self.handle, geom)
            lib.rtcReleaseGeometry(geom)
            first = gid if first is None else first
        self._children.append(child)
        return first

    def commit(self) -> None:
        """Build the BVH; ctypes lets other Python threads run meanwhile."""
        self._lib.rtcCommitScene(self.handle)
        error = self._lib.rtcGetDeviceError(self._device)
        if error == ERROR_OUT_OF_MEMORY:
            raise MemoryError(f"Embree {self.version} ran out of memory building the BVH")
        if error:
            raise RuntimeError(f"Embree {self.version} could not build the scene "
                               f"(error code {error})")

    def _rays(self, o, d, tfar, dtype):
        if self.version != 3:
            raise RuntimeError("Embree 4 has no stream queries: trace it from the kernels")
        rays = _aligned(len(o), dtype)
        rays["org"], rays["dir"], rays["tfar"] = o, d, tfar
        rays["mask"] = INVALID_ID
        return rays

    def intersect(self, o, d, tfar) -> dict:
        rays = self._rays(o, d, tfar, RAYHIT_DTYPE)
        rays["geomID"] = rays["primID"] = INVALID_ID
        if len(rays):
            self._lib.rtcIntersect1M(self.handle, self._context, rays.ctypes.data, len(rays),
                                     RAYHIT_DTYPE.itemsize)
        geom = rays["geomID"].view(np.int32).copy()
        return {"geomID": geom, "primID": rays["primID"].view(np.int32).copy(),
                "tfar": rays["tfar"].copy(), "u": rays["u"].copy(), "v": rays["v"].copy()}

    def occluded(self, o, d, tfar) -> np.ndarray:
        rays = self._rays(o, d, tfar, RAY_DTYPE)
        if len(rays):
            self._lib.rtcOccluded1M(self.handle, self._context, rays.ctypes.data, len(rays),
                                    RAY_DTYPE.itemsize)
        return rays["tfar"] == -np.inf      # Embree marks a blocked ray with tfar = -inf
