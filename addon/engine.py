"""The WHITTED render engine: export the evaluated scene, trace it with core, fill the result."""
from __future__ import annotations

import threading
import time
import traceback

import bpy

from ..core import render as core_render
from . import kernel_cache
from ..core.plan import EffectPlan
from ..core.stats import time_split_text
from ..core.errors import SceneError, SettingsError
from .export import ExportCancelled, export_scene
from .result import EFFECT_PASSES, RowWriter, core_passes

# Rays per batch: small enough that a chunk finishes (and Esc is seen) well within 0.5 s.
CHUNK_RAYS = 16384
# Figures of the last finished render: shown in the panel, read by tests and benchmarks.
LAST_STATS: dict = {}


def rays_text(rays: dict) -> str:
    return " | ".join(f"{kind} {count:,}" for kind, count in rays.items() if count)


def stats_line(done: int, total: int, rays: dict) -> str:
    return f"Whitted: tracing pixel {done:,}/{total:,} | rays: {rays_text(rays)}"


class WhittedRenderEngine(bpy.types.RenderEngine):
    bl_idname = "WHITTED"
    bl_label = "Whitted"
    bl_use_shading_nodes_custom = False    # Cycles/EEVEE shader nodes show in the editors
    bl_use_preview = False
    bl_use_eevee_viewport = True           # Material Preview in the viewport draws with EEVEE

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

    def escape_pressed(self) -> bool:
        """Blender's Esc test, called from the main thread only (between chunks)."""
        return self.test_break()

    def render(self, depsgraph):
        try:
            self._render(depsgraph)
        except ExportCancelled:
            self.update_stats("", "Whitted: cancelled while exporting")
        except (SceneError, SettingsError) as err:
            self.report({"ERROR"}, f"Whitted: {err}")
        except Exception as err:     # never let a bug take Blender down with it
            traceback.print_exc()
            self.report({"ERROR"}, f"Whitted: internal error ({type(err).__name__}: {err}); "
                                   f"the console has the details")

    def _render(self, depsgraph):
        scene = depsgraph.scene
        start = time.perf_counter()
        self.update_stats("", "Whitted: exporting scene")
        exported = export_scene(depsgraph, self.escape_pressed)
        export_seconds = time.perf_counter() - start
        for warning in exported.warnings:
            self.report({"WARNING"}, f"Whitted: {warning}")
        settings = scene.whitted.render_settings(threads=scene.render.threads,
                                                 chunk_size=CHUNK_RAYS)
        camera = exported.scene.camera
        window = exported.window or (0, 0, camera.width, camera.height)
        writer = RowWriter(self, window, depsgraph.view_layer.name,
                           opaque=not scene.render.film_transparent)
        stop = threading.Event()

        total = writer.width * writer.height

        def on_chunk(first_pixel, rgba, rays):
            writer.add(first_pixel, rgba)
            done = first_pixel + len(rgba)
            self.update_progress(done / total)
            self.update_stats("", stats_line(done, total, rays))
            if self.escape_pressed():
                stop.set()

        render_thread = threading.get_ident()

        def cancel() -> bool:
            """Polled between BVH builds and before each chunk; Blender's Esc test only
            on the thread Blender called render() on, the pool's threads read the flag."""
            if threading.get_ident() == render_thread and self.escape_pressed():
                stop.set()
            return stop.is_set()

        passes = core_passes(depsgraph.view_layer, scene.whitted.effect_passes)
        result = core_render(exported.scene, settings, cancel=cancel, on_chunk=on_chunk,
                             window=exported.window, passes=passes,
                             notify=lambda text: self.update_stats("", text))
        if not result.stats["cancelled"]:
            writer.finish(result.image, result.passes, cancel=self.escape_pressed,
                          changed=result.stats["refined_pixels"] > 0)
        LAST_STATS.clear()
        LAST_STATS.update(result.stats, export_seconds=export_seconds,
                          objects=exported.objects, triangles=exported.triangles,
                          warnings=list(exported.warnings),
                          wall_seconds=time.perf_counter() - start)
        self.update_stats("", self.summary(result.stats, export_seconds))
        self.report({"INFO"}, f"Whitted plan: {exported_plan_summary(result.stats)}; "
                              f"rays: {rays_text(result.stats['rays'])}")
        self.report({"INFO"}, f"Whitted time {result.stats['seconds']['total']:.2f} s, "
                              f"{time_split_text(result.stats)}")
        self.report_backend(result.stats)

    def report_backend(self, stats: dict) -> None:
        """Which back end traced, and what compiling its kernels cost in this session."""
        if stats.get("backend_warning"):
            self.report({"WARNING"}, f"Whitted: {stats['backend_warning']}")
        if stats.get("kernel_seconds"):
            how = ("compiled (once per install)" if stats["kernels_compiled"]
                   else "loaded from the cache")
            self.report({"INFO"}, f"Whitted: kernels {how} in {stats['kernel_seconds']:.1f} s")

    @staticmethod
    def summary(stats: dict, export_seconds: float) -> str:
        state = "cancelled" if stats["cancelled"] else "done"
        return (f"Whitted {state} in {stats['seconds']['total']:.2f} s "
                f"(export {export_seconds:.2f} s, {stats['backend']} back end) | "
                f"rays: {rays_text(stats['rays'])} | "
                f"{stats['samples_per_pixel']:.1f} samples/pixel | "
                f"plan: {exported_plan_summary(stats)}")


def exported_plan_summary(stats: dict) -> str:
    return EffectPlan(**stats["plan"]).summary()


def register() -> None:
    kernel_cache.use_extension_cache(__package__.rsplit(".", 1)[0])
    bpy.utils.register_class(WhittedRenderEngine)


def unregister() -> None:
    bpy.utils.unregister_class(WhittedRenderEngine)
