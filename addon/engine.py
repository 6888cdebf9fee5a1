"""The WHITTED render engine: a thin class that forwards Blender's callbacks to the final
render (addon/final.py) or to the viewport session (addon/viewport.py), as Cycles' and
BlendLuxCore's engines do."""
from __future__ import annotations

import time
import traceback
import weakref

import bpy

from . import data_passes, final, kernel_cache, kernel_compile, light_passes
from .draw import ViewportTexture
from .final import CHUNK_RAYS, LAST_STATS  # noqa: F401 - read by tests and benchmarks
from .result import EFFECT_PASSES
from .viewport import ViewportSession, ViewState


class WhittedRenderEngine(bpy.types.RenderEngine):
    bl_idname = "WHITTED"
    bl_label = "Whitted"
    bl_use_shading_nodes_custom = False    # Cycles/EEVEE shader nodes show in the editors
    bl_use_preview = True                  # material, light and world thumbnails by Whitted
    bl_use_eevee_viewport = True           # Material Preview in the viewport draws with EEVEE

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._viewport: ViewportSession | None = None
        self._texture = ViewportTexture()

    def __del__(self):
        # Blender frees the engine when Rendered shading ends: stop the thread with it.
        # (If the RNA side is gone first, the session's own __del__ stops it.)
        try:
            viewport = getattr(self, "_viewport", None)
        except ReferenceError:
            return
        if viewport is not None:
            viewport.close()

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        if renderlayer.use_pass_z:
            self.register_pass(scene, renderlayer, "Depth", 1, "Z", "VALUE")
        if renderlayer.use_pass_normal:
            self.register_pass(scene, renderlayer, "Normal", 3, "XYZ", "VECTOR")
        settings = getattr(scene, "whitted", None)
        if settings is not None and settings.effect_passes:
            for name, channels, chan_id, kind in EFFECT_PASSES.values():
                self.register_pass(scene, renderlayer, name, channels, chan_id, kind)
        for name, channels, chan_id, kind in data_passes.registered(renderlayer):
            self.register_pass(scene, renderlayer, name, channels, chan_id, kind)
        for light in light_passes.wanted(renderlayer):     # Cycles' light passes
            self.register_pass(scene, renderlayer, light.name(bpy.app.version), 3, "RGB",
                               "COLOR")

    def escape_pressed(self) -> bool:
        """Blender's Esc test, called from the main thread only (between chunks)."""
        return self.test_break()

    def render(self, depsgraph):
        final.render(self, depsgraph)

    def view_update(self, context, depsgraph):
        try:
            if self._viewport is None:
                self._viewport = ViewportSession(notify=_redraw_later(self))
            self._viewport.update(depsgraph, view=ViewState.of(context.region,
                                                               context.region_data))
        except Exception as err:     # a bad scene shows in the status line, not as a crash
            self._viewport_failed(err)

    def view_draw(self, context, depsgraph):
        session = self._viewport
        if session is None:
            return
        start = time.perf_counter()
        try:
            session.set_view(ViewState.of(context.region, context.region_data))
            if session.waiting_for_resize:
                self.tag_redraw()            # come back when the size has settled
            frame, version = session.renderer.buffer.latest()
            scene = depsgraph.scene
            self._texture.upload(frame, version)
            self._texture.draw(self, scene, context.region.width, context.region.height)
            self.update_stats("", session.status())
        except Exception as err:
            self._viewport_failed(err)
        session.draw_seconds.append(time.perf_counter() - start)
        del session.draw_seconds[:-256]

    def _viewport_failed(self, err: Exception) -> None:
        if not isinstance(err, (final.SceneError, final.SettingsError)):
            traceback.print_exc()
        self.update_stats("", f"Whitted viewport: {err}")


def _redraw_later(engine):
    """The render thread's one call out of core: tag_redraw only sets a flag that the
    window manager polls. Through a weak reference, so that the thread does not keep a
    freed engine (and with it the session) alive."""
    engine_ref = weakref.ref(engine)

    def notify():
        alive = engine_ref()
        if alive is not None:
            alive.tag_redraw()
    return notify


def register() -> None:
    package = __package__.rsplit(".", 1)[0]
    kernel_cache.use_extension_cache(package)
    bpy.utils.register_class(WhittedRenderEngine)
    kernel_compile.start(package, bpy.app.background)


def unregister() -> None:
    kernel_compile.stop()
    bpy.utils.unregister_class(WhittedRenderEngine)
