"""Where Numba keeps the compiled kernels when Whitted runs as a Blender extension.

An installed extension's folder may be read-only and is replaced on every update, so the
kernels are cached in the extension's user folder instead, once per install (Blender's
rules forbid shipping byte code). This must happen before Numba is first imported: Numba
reads NUMBA_CACHE_DIR once. Loaded as a plain add-on (Blender before 4.2, or a linked
checkout) the cache goes to Blender's user data folder: Numba's default, the __pycache__
beside the kernels, is shared with `python -m core` in a checkout, and a cache written
under the module name `core` cannot be loaded under `whitted.core`.
"""
from __future__ import annotations

import os
import sys

import bpy


def extension_cache_dir(package: str) -> str | None:
    try:
        return bpy.utils.extension_path_user(package, path="numba", create=True)
    except (AttributeError, ValueError, OSError):   # not an extension, or Blender < 4.2
        pass
    try:
        return bpy.utils.user_resource("DATAFILES", path=f"{package}/numba", create=True)
    except (AttributeError, ValueError, OSError):
        return None


def use_extension_cache(package: str) -> str | None:
    """Point Numba's cache at the extension's user folder, unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return os.environ["NUMBA_CACHE_DIR"]
    path = extension_cache_dir(package)
    if path is None:
        return None
    os.environ["NUMBA_CACHE_DIR"] = path
    numba = sys.modules.get("numba")
    if numba is not None:       # another extension imported it first
        numba.config.CACHE_DIR = path
    return path
