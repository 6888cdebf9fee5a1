"""The kernels' first compile, started in the background as soon as the add-on is enabled.

After an install Numba's cache is empty, and the first render would compile every kernel
in Blender's own process: 40-60 s on 2 cores, holding the GIL that Blender's Python UI
needs. Instead, register() starts addon/compile_kernels.py in a process of its own, with
the same cache folder (addon/kernel_cache.py) and module name, and a thread here reads its
progress lines. The Sampling panel shows them; a render that starts meanwhile waits for it
(saying so, Esc still works) and then loads the kernels from the cache in a fraction of a
second. Where the cache is warm already the process finds the warm-up stamp and exits in
about half a second. Headless sessions (`blender -b`) skip it: they render at once and
compile in the render, as before; so does WHITTED_NO_BACKGROUND_COMPILE=1 (the add-on
tests, which share one cache). If the process fails, renders compile themselves, as before.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import bpy

RUNNER = Path(__file__).with_name("compile_kernels.py")
ROOT = Path(__file__).resolve().parents[1]       # the add-on's package folder
STATE = {"process": None, "reader": None, "total": 0, "done": 0, "status": "",
         "seconds": None, "compiled": None}
# Set while no compile process runs: the viewport's render thread waits on it through
# core's prepare_backend(after=), running no add-on code itself.
DONE = threading.Event()
DONE.set()


def wanted(background: bool) -> bool:
    return not (background or os.environ.get("WHITTED_NO_BACKGROUND_COMPILE")
                or os.environ.get("WHITTED_BACKEND") == "numpy" or running())


def running() -> bool:
    process = STATE["process"]
    return process is not None and process.poll() is None


def start(package: str, background: bool) -> subprocess.Popen | None:
    """Start the compile process for `package` (the add-on's module name) if wanted."""
    if not wanted(background):
        return None
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    try:
        process = subprocess.Popen([sys.executable, str(RUNNER), package, str(ROOT)],
                                   stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                   stdin=subprocess.DEVNULL, text=True, env=env)
    except OSError as err:
        STATE["status"] = f"background compile not started ({err.strerror})"
        return None
    DONE.clear()
    STATE.update(process=process, total=0, done=0, seconds=None, compiled=None,
                 status="checking the kernels' cache")
    reader = threading.Thread(target=_read, args=(process,), name="whitted-compile",
                              daemon=True)
    STATE["reader"] = reader
    reader.start()
    bpy.app.timers.register(_redraw_while_running, first_interval=0.5)
    return process


def _read(process) -> None:
    """The process's lines into STATE (the module docstring of compile_kernels.py). DONE
    is set however this ends: a render waiting on it must never wait for nothing."""
    try:
        for line in process.stdout:
            _take(line)
        process.wait()
        if STATE["seconds"] is None and not STATE["status"].startswith("background compile"):
            STATE["status"] = (f"background compile stopped (exit {process.returncode}); "
                               "renders compile instead")
    except (OSError, ValueError) as err:          # a broken pipe or undecodable output
        STATE["status"] = f"background compile unreadable ({err}); renders compile instead"
    finally:
        DONE.set()


def _take(line: str) -> None:
    """One progress line into STATE; a line that is not one (a stray print) is skipped."""
    word, _, rest = line.strip().partition(" ")
    try:
        if word == "total":
            STATE["total"] = int(rest)
        elif word == "compiled":
            STATE["done"] = int(rest)
            STATE["status"] = f"compiling kernels in the background, {progress_text()}"
        elif word == "done":
            how, _, seconds = rest.partition(" ")
            STATE.update(compiled=how == "compiled", seconds=float(seconds), status="")
        elif word == "failed":
            STATE["status"] = f"background compile failed ({rest}); renders compile instead"
    except ValueError:
        pass


def progress_text() -> str:
    total = max(STATE["total"], 1)
    return f"{min(STATE['done'], total)}/{total} ({100 * min(STATE['done'] / total, 1):.0f} %)"


def wait(notify=None, cancel=None, poll: float = 0.25) -> bool:
    """Block a render's thread (never the UI's) until the compile is over: True when it
    is, False if cancel() said stop first. notify(text) hears its progress."""
    while not DONE.is_set():
        if cancel is not None and cancel():
            return False
        if notify is not None:
            notify(f"Whitted: waiting for the kernels' background compile, {progress_text()}")
        DONE.wait(timeout=poll)
    reader = STATE["reader"]
    if reader is not None:
        reader.join(timeout=5)
    return True


def _redraw_while_running():
    """Timer: redraw the Properties editors so that the panel's progress moves."""
    for window in getattr(bpy.context.window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == "PROPERTIES":
                area.tag_redraw()
    return 0.5 if running() else None


def stop() -> None:
    """unregister(): the process is only a cache warmer, so it may simply go."""
    if running():
        STATE["process"].terminate()
