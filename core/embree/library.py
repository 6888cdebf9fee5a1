"""Embree behind one small interface, from whichever Embree this process can use safely.

embreex (Embree 4) is the default. A process that already has Embree 3 loaded, as
Blender builds that link it for Cycles do (Debian's Blender 3.4), cannot load embreex:
both libraries export the same `rtc*` symbol names, so embreex's calls would land in
Embree 3 and crash. There, Embree 3 itself is called through ctypes with the same
batched stream queries (rtcIntersect1M / rtcOccluded1M), which ctypes runs without the
GIL. WHITTED_EMBREE=embreex|embree3 forces a choice (tests use it).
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
    return Embree3Scene() if backend_name() == "embree3" else EmbreexScene()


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


# -- Embree 3 through ctypes -----------------------------------------------------------------
_RAY = [("org", "<f4", 3), ("tnear", "<f4"), ("dir", "<f4", 3), ("time", "<f4"),
        ("tfar", "<f4"), ("mask", "<u4"), ("id", "<u4"), ("flags", "<u4")]
_HIT = [("Ng", "<f4", 3), ("u", "<f4"), ("v", "<f4"), ("primID", "<u4"), ("geomID", "<u4"),
        ("instID", "<u4")]
RAY_DTYPE = np.dtype(_RAY)             # struct RTCRay, 48 bytes
RAYHIT_DTYPE = np.dtype(_RAY + _HIT)   # struct RTCRayHit, 80 bytes
INVALID_ID = 0xFFFFFFFF
GEOMETRY_TYPE_TRIANGLE = 0
BUFFER_TYPE_INDEX, BUFFER_TYPE_VERTEX = 0, 1
FORMAT_UINT3, FORMAT_FLOAT3 = 0x5003, 0x9003
SCENE_FLAG_ROBUST = 1 << 2
_lib = None


def _embree3():
    global _lib
    if _lib is None:
        path = loaded_embree3() or ctypes.util.find_library("embree3")
        if path is None:
            raise RuntimeError("WHITTED_EMBREE=embree3, but no Embree 3 library is installed")
        lib = ctypes.CDLL(path)
        vp, u32, size = ctypes.c_void_p, ctypes.c_uint, ctypes.c_size_t
        for name, res, args in [
                ("rtcNewDevice", vp, [ctypes.c_char_p]),
                ("rtcGetDeviceError", ctypes.c_int, [vp]),
                ("rtcNewScene", vp, [vp]),
                ("rtcSetSceneFlags", None, [vp, ctypes.c_int]),
                ("rtcNewGeometry", vp, [vp, ctypes.c_int]),
                ("rtcSetSharedGeometryBuffer", None, [vp, ctypes.c_int, u32, ctypes.c_int, vp,
                                                      size, size, size]),
                ("rtcCommitGeometry", None, [vp]),
                ("rtcAttachGeometry", u32, [vp, vp]),
                ("rtcReleaseGeometry", None, [vp]),
                ("rtcCommitScene", None, [vp]),
                ("rtcReleaseScene", None, [vp]),
                ("rtcIntersect1M", None, [vp, vp, vp, u32, size]),
                ("rtcOccluded1M", None, [vp, vp, vp, u32, size])]:
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = res, args
        _lib = lib
    return _lib


def _aligned(count: int, dtype: np.dtype) -> np.ndarray:
    """A zeroed record array whose first byte is 16-byte aligned, as Embree requires."""
    raw = np.zeros(count * dtype.itemsize + 16, dtype=np.uint8)
    start = (-raw.ctypes.data) % 16
    return raw[start:start + count * dtype.itemsize].view(dtype)


class Embree3Scene:
    _device = None

    def __init__(self):
        lib = _embree3()
        if Embree3Scene._device is None:
            Embree3Scene._device = lib.rtcNewDevice(None)
        self._lib = lib
        self._scene = lib.rtcNewScene(self._device)
        lib.rtcSetSceneFlags(self._scene, SCENE_FLAG_ROBUST)
        self._buffers = []    # Embree reads these in place: keep them alive with the scene
        # RTCIntersectContext: all-zero is "incoherent rays, no filter, no instance".
        self._context = ctypes.create_string_buffer(64)

    def __del__(self):
        if getattr(self, "_scene", None):
            self._lib.rtcReleaseScene(self._scene)

    def add_triangles(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        lib = self._lib
        # Embree may read 16 bytes at the last float3: one padding row.
        verts = np.zeros((len(vertices) + 1, 3), np.float32)
        verts[:-1] = vertices
        tris = np.ascontiguousarray(triangles, np.uint32)
        geom = lib.rtcNewGeometry(self._device, GEOMETRY_TYPE_TRIANGLE)
        lib.rtcSetSharedGeometryBuffer(geom, BUFFER_TYPE_VERTEX, 0, FORMAT_FLOAT3,
                                       verts.ctypes.data, 0, 12, len(vertices))
        lib.rtcSetSharedGeometryBuffer(geom, BUFFER_TYPE_INDEX, 0, FORMAT_UINT3,
                                       tris.ctypes.data, 0, 12, len(tris))
        lib.rtcCommitGeometry(geom)
        lib.rtcAttachGeometry(self._scene, geom)
        lib.rtcReleaseGeometry(geom)
        self._buffers += [verts, tris]

    def commit(self) -> None:
        self._lib.rtcCommitScene(self._scene)
        error = self._lib.rtcGetDeviceError(self._device)
        if error:
            raise RuntimeError(f"Embree 3 could not build the scene (error code {error})")

    def _rays(self, o, d, tfar, dtype):
        rays = _aligned(len(o), dtype)
        rays["org"], rays["dir"], rays["tfar"] = o, d, tfar
        rays["mask"] = INVALID_ID
        return rays

    def intersect(self, o, d, tfar) -> dict:
        rays = self._rays(o, d, tfar, RAYHIT_DTYPE)
        rays["geomID"] = rays["primID"] = INVALID_ID
        if len(rays):
            self._lib.rtcIntersect1M(self._scene, self._context, rays.ctypes.data, len(rays),
                                     RAYHIT_DTYPE.itemsize)
        geom = rays["geomID"].view(np.int32).copy()
        return {"geomID": geom, "primID": rays["primID"].view(np.int32).copy(),
                "tfar": rays["tfar"].copy(), "u": rays["u"].copy(), "v": rays["v"].copy()}

    def occluded(self, o, d, tfar) -> np.ndarray:
        rays = self._rays(o, d, tfar, RAY_DTYPE)
        if len(rays):
            self._lib.rtcOccluded1M(self._scene, self._context, rays.ctypes.data, len(rays),
                                    RAY_DTYPE.itemsize)
        return rays["tfar"] == -np.inf      # Embree marks a blocked ray with tfar = -inf
