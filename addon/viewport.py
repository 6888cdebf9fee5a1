"""The interactive viewport (Rendered shading): export on the main thread, refine in the
background, draw the newest level.

view_update (main thread) exports the scene the first time, later only what
depsgraph.updates says changed (addon/export/cache.py), and hands plain core objects to
core.integrator.progressive's render thread, which never touches bpy. view_draw (main thread) sees
view-matrix, lens and region-size changes first, so it restarts the thread for them
itself (debouncing resizes), and draws the newest finished level (addon/draw.py).
"""
from __future__ import annotations

import itertools
import time
import weakref
from dataclasses import dataclass
from functools import partial

from ..core.integrator.progressive import VIEWPORT_CHUNK, ProgressiveRenderer, levels
from ..core.integrator.render import prepare_backend
from . import kernel_compile
from .export import ExportCache, export_scene, read_changes
from .export.cache import Changes
from .export.view_camera import view_camera

# A region that keeps changing size (a dragged editor border) restarts the render only
# once it has kept one size this long; until then the last picture is stretched.
RESIZE_DEBOUNCE = 0.15
# The sessions alive now: the window test and the benchmark watch their levels here.
LIVE_SESSIONS: "weakref.WeakSet[ViewportSession]" = weakref.WeakSet()
_CREATED = itertools.count()


@dataclass(frozen=True)
class ViewState:
    """What view_draw reads off the region: everything that decides the view's camera."""
    view_matrix: tuple
    window_matrix: tuple
    width: int
    height: int

    @classmethod
    def of(cls, region, region_data) -> "ViewState":
        flat = lambda m: tuple(tuple(float(v) for v in row) for row in m)  # noqa: E731
        return cls(flat(region_data.view_matrix), flat(region_data.window_matrix),
                   int(region.width), int(region.height))

    def camera(self):
        return view_camera(self.view_matrix, self.window_matrix, self.width, self.height)


class ViewportSession:
    """One 3D view's Rendered shading; lives as long as Blender's engine instance."""

    def __init__(self, notify=lambda: None, clock=time.perf_counter):
        self.cache = ExportCache()
        self.opaque = True           # the film's alpha is 1 (Film > Transparent off)
        # Every kernel loaded before the first change, so that no level waits on a load.
        self.renderer = ProgressiveRenderer(notify,
                                            prepare=partial(prepare_backend, complete=True,
                                                            after=kernel_compile.DONE))
        self.clock = clock
        self.scene = None            # the newest exported core.Scene (view camera inside)
        self.plan = None             # the refinement levels of the current settings
        self.view: ViewState | None = None
        self._pending_size: tuple | None = None     # (ViewState, first seen at)
        self.export_seconds = 0.0
        self.export_counts: dict = {}
        self.restarts = 0
        self.draw_seconds: list = []           # view_draw's own time, newest last
        self.created = next(_CREATED)          # which of LIVE_SESSIONS is the newest
        LIVE_SESSIONS.add(self)

    # -- view_update ------------------------------------------------------------------------
    def update(self, depsgraph, changes: Changes | None = None,
               view: ViewState | None = None) -> bool:
        """Export what changed and restart the thread; False if nothing did. `view` is
        the region's view at the first update (later ones come through set_view)."""
        if self.view is None:
            self.view = view
        if self.scene is None:
            changes = Changes(full=True)
        elif changes is None:
            changes = read_changes(depsgraph.updates)
        if changes.empty:
            return False
        start = self.clock()
        self.cache.forget(changes)
        camera = self.view.camera() if self.view else None
        exported = export_scene(depsgraph, cache=self.cache, camera=camera)
        self.export_seconds = self.clock() - start
        self.export_counts = dict(self.cache.counts)
        self.scene = exported.scene
        self.plan = viewport_levels(depsgraph.scene)
        self.opaque = not depsgraph.scene.render.film_transparent
        self._restart()
        return True

    # -- view_draw --------------------------------------------------------------------------
    def set_view(self, view: ViewState) -> bool:
        """A new region view; True if the render restarted for it. A size change waits
        for RESIZE_DEBOUNCE of stillness (call again on the next draw)."""
        if view == self.view:
            self._pending_size = None
            return False
        now = self.clock()
        resized = self.view is not None and (view.width, view.height) != (
            self.view.width, self.view.height)
        if resized:
            if self._pending_size is None or self._pending_size[0] != view:
                self._pending_size = (view, now)
                return False
            if now - self._pending_size[1] < RESIZE_DEBOUNCE:
                return False
        self._pending_size = None
        self.view = view
        self._restart()
        return True

    @property
    def waiting_for_resize(self) -> bool:
        return self._pending_size is not None

    def _restart(self) -> None:
        if self.scene is None or self.view is None:
            return
        self.scene.camera = self.view.camera()
        self.renderer.submit(self.scene, self.scene.camera, self.plan, opaque=self.opaque)
        self.restarts += 1

    def status(self) -> str:
        frame, _ = self.renderer.buffer.latest()
        if self.renderer.buffer.error:
            return f"Whitted viewport: error: {self.renderer.buffer.error}"
        if frame is None or frame.generation != self.renderer.generation:
            level = frame.label if frame is not None else "starting"
            return f"Whitted viewport: {level} (refining after a change)"
        state = "done" if frame.final else "refining"
        return f"Whitted viewport: {frame.label}, {state} ({frame.seconds:.2f} s)"

    def close(self) -> None:
        self.renderer.close()

    def __del__(self):
        renderer = getattr(self, "renderer", None)
        if renderer is not None:
            renderer.close(timeout=0.5)


def viewport_levels(bl_scene):
    """The refinement plan of the scene's viewport settings (Sampling panel)."""
    settings = bl_scene.whitted
    base = settings.render_settings(threads=bl_scene.render.threads, chunk_size=VIEWPORT_CHUNK)
    return levels(base, settings.viewport_start_divider, settings.viewport_samples)
