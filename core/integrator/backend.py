"""Which back end runs the wavefront's stages: compiled Numba kernels (the default) or the
NumPy reference (core/reference/stages.py).

`WHITTED_BACKEND=numba|numpy` chooses one (tests and benchmarks use it). Without it, Numba
is used when it imports; when it does not (not installed, or a mismatched numba/llvmlite
pair that another Blender extension installed over ours), the NumPy back end renders the
same images more slowly, and `warning()` says why once, for the render report and stderr.
Kernels compile on first use and are cached on disk (core/kernels/); `prepare()` does it
up front, once per process, and times it.
"""
from __future__ import annotations

import os
import sys
import threading
import time

BACKENDS = ("numba", "numpy")
_lock = threading.RLock()
_state: dict = {"numba_error": None, "probed": False, "prepared": False, "complete": False,
                "seconds": 0.0,
                "compiled": False, "warned": False}


def numba_error() -> str | None:
    """Why Numba cannot be used here, or None if it can."""
    with _lock:
        if not _state["probed"]:
            _state["probed"] = True
            try:
                import llvmlite  # noqa: F401
                import numba  # noqa: F401  (numba checks its llvmlite on import)
            except Exception as exc:    # any failure to import means: not usable
                _state["numba_error"] = f"{type(exc).__name__}: {exc}"
        return _state["numba_error"]


def backend_name() -> str:
    forced = os.environ.get("WHITTED_BACKEND", "")
    if forced:
        if forced not in BACKENDS:
            raise RuntimeError(f"WHITTED_BACKEND must be one of {BACKENDS}, got {forced!r}")
        if forced == "numba" and numba_error():
            raise RuntimeError(f"WHITTED_BACKEND=numba, but Numba cannot be imported "
                               f"({numba_error()})")
        return forced
    return "numpy" if numba_error() else "numba"


def warning() -> str | None:
    """A line for the render report when the renderer fell back to NumPy on its own."""
    if os.environ.get("WHITTED_BACKEND") or not numba_error():
        return None
    return (f"Numba is not usable ({numba_error()}); rendering with the slower NumPy "
            f"back end")


def stages_class():
    """The class whose methods are the stages (core/reference/stages.py defines the interface)."""
    if backend_name() == "numba":
        from ..kernels.compiled import NumbaStages
        return NumbaStages
    from ..reference.stages import NumpyStages
    return NumpyStages


def prepare(warm_up, notify=None, complete: bool = False) -> dict:
    """Compile (or load from the cache) every kernel before the first render, once per
    process, by calling `warm_up(complete)` (core/integrator/warmup.py: tiny renders, which
    is why the caller hands it over rather than this module importing the renderer);
    `notify(text)` hears about it first. `complete` loads every kernel even where the cache
    is known to be warm, as an interactive session wants (no load in the middle of a
    level); once per process too. Returns what it cost."""
    name = backend_name()
    with _lock:
        text = warning()
        if text and not _state["warned"]:
            _state["warned"] = True
            print(f"Whitted: {text}", file=sys.stderr)
        if name == "numba" and (not _state["prepared"] or complete and not _state["complete"]):
            _state["prepared"] = True      # before warming up: it renders
            _state["complete"] = _state["complete"] or complete
            if notify is not None:
                notify("Whitted: compiling kernels, once per install")
            start = time.perf_counter()
            try:
                _state["compiled"] = warm_up(complete)
            except Exception as exc:     # a broken cache or compiler must not stop renders
                if os.environ.get("WHITTED_BACKEND") == "numba":
                    raise
                _state["numba_error"] = f"its kernels failed ({type(exc).__name__}: {exc})"
                return prepare(warm_up, notify, complete)
            _state["seconds"] = time.perf_counter() - start
        return {"backend": name, "kernel_seconds": _state["seconds"],
                "kernels_compiled": _state["compiled"], "backend_warning": text}
