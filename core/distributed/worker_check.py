"""What a machine renders with: the core's source hash and the versions of what it runs on.

Two machines give the same bits only with the same core, the same NumPy, Embree binding
and Numba, the same back end switches (WHITTED_BACKEND, WHITTED_EMBREE) and CPU
architecture, so the client compares this on every worker
before the first task. This module imports nothing from core and only the standard
library at the top: it is shipped to workers by value (cloudpickle), so that it also
answers on a worker whose core is missing or broken.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.util
import os
import platform
from pathlib import Path

PACKAGES = ("numpy", "embreex", "numba", "llvmlite", "pillow", "openexr", "jsonschema", "dask",
            "distributed")
SWITCHES = ("WHITTED_BACKEND", "WHITTED_EMBREE")     # environment variables the core reads


def environment() -> dict:
    """{"core": source hash or "missing", package: version or "missing", …}."""
    env = {"python": platform.python_version(), "machine": platform.machine(),
           "core": core_source_hash()}
    env.update({name: os.environ.get(name, "") for name in SWITCHES})
    for name in PACKAGES:
        try:
            env[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            env[name] = "missing"
    return env


def core_source_hash() -> str:
    """SHA-256 over the core package's .py files (paths and contents), or "missing"."""
    spec = importlib.util.find_spec("core")
    if spec is None or not spec.submodule_search_locations:
        return "missing"
    root = Path(list(spec.submodule_search_locations)[0])
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def differences(expected: dict, actual: dict) -> list[str]:
    """'name: here X, there Y' for each entry that differs."""
    return [f"{key}: client {expected[key]}, worker {actual.get(key, 'missing')}"
            for key in expected if actual.get(key) != expected[key]]
