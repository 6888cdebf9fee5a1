"""The final render (F12, `blender -b … -f`) and the material/light/world thumbnails:
export the evaluated scene, trace it with core, fill the render result."""
from __future__ import annotations

import threading
import time
import traceback
import warnings

import bpy

from ..core import render as core_render
from ..core.errors import BudgetWarning, SceneError, SceneWarning, SettingsError
from ..core.integrator.presets import preset_settings
from ..core.integrator.render import prepare_backend
from ..core.integrator.shutter import slice_count
from ..core.integrator.time_limit import check_time
from ..core.wavefront.plan import EffectPlan
from ..core.wavefront.stats import time_split_text
from . import data_passes, first_run, kernel_compile
from .export import ExportCancelled, export_scene
from .export.compositor import compositor_warnings
from .result import RowWriter, core_passes

# Rays per batch: small enough that a chunk finishes (and Esc is seen) well within 0.5 s.
CHUNK_RAYS = 16384
# Figures of the last finished render: shown in the panel, read by tests and benchmarks.
LAST_STATS: dict = {}
# Each thumbnail render (material, light and world previews), newest last: seconds in
# all and exporting, pixels and triangles.
PREVIEWS: list = []


def rays_text(rays: dict) -> str:
    return " | ".join(f"{kind} {count:,}" for kind, count in rays.items() if count)


def stats_line(done: int, total: int, rays: dict) -> str:
    return f"Whitted: tracing pixel {done:,}/{total:,} | rays: {rays_text(rays)}"


def render(engine, depsgraph) -> None:
    """RenderEngine.render: every failure ends as a report line, never a traceback."""
    try:
        if engine.is_preview:
            _render_preview(engine, depsgraph)
        else:
            _render(engine, depsgraph)
    except ExportCancelled:
        engine.update_stats("", "Whitted: cancelled while exporting")
    except (SceneError, SettingsError) as err:
        engine.report({"ERROR"}, f"Whitted: {err}")
    except Exception as err:     # never let a bug take Blender down with it
        traceback.print_exc()
        engine.report({"ERROR"}, f"Whitted: internal error ({type(err).__name__}: {err}); "
                                 f"the console has the details")


def _trace(engine, depsgraph, exported, settings):
    """Trace the exported scene into the render result, row by row as chunks finish."""
    scene = depsgraph.scene
    camera = exported.scene.camera
    window = exported.window or (0, 0, camera.width, camera.height)
    writer = RowWriter(engine, window, depsgraph.view_layer.name,
                       opaque=not scene.render.film_transparent)
    stop = threading.Event()
    total = writer.width * writer.height

    def on_chunk(first_pixel, rgba, rays):
        writer.add(first_pixel, rgba)
        done = first_pixel + len(rgba)
        engine.update_progress(done / total)
        engine.update_stats("", stats_line(done, total, rays))
        if engine.escape_pressed():
            stop.set()

    render_thread = threading.get_ident()

    def cancel() -> bool:
        """Polled between BVH builds and before each chunk; Blender's Esc test only on
        the thread Blender called render() on, the pool's threads read the flag."""
        if threading.get_ident() == render_thread and engine.escape_pressed():
            stop.set()
        return stop.is_set()

    passes = core_passes(depsgraph.view_layer, scene.whitted.effect_passes)
    passes = tuple(dict.fromkeys(passes + tuple(data_passes.core_passes(depsgraph.view_layer))))
    # An absurd request is refused before the kernels load (core.render checks it again).
    check_time(exported.scene, settings, writer.width * writer.height)
    # Every kernel before the first chunk, as an interactive session wants, not only those
    # this scene uses (what core.render alone would load); from the cache that the
    # background compile fills, once it is done.
    say = lambda text: engine.update_stats("", text)  # noqa: E731
    if not kernel_compile.wait(say, cancel):
        engine.update_stats("", "Whitted: cancelled while the kernels compiled")
        return
    prepare_backend(say, complete=True)
    result = core_render(exported.scene, settings, cancel=cancel, on_chunk=on_chunk,
                         window=exported.window, passes=passes,
                         notify=lambda text: engine.update_stats("", text))
    if "error" not in passes:    # a target reads it; the view layer did not ask for it
        result.passes.pop("error", None)
    result.passes.update(data_passes.blender_arrays(result.passes, depsgraph.view_layer))
    if not result.stats["cancelled"]:
        # Pixels refined, or passes of a target averaged: the rows shown are not the image.
        passes_run = len((result.stats.get("target") or {}).get("passes", ()))
        slices = (result.stats.get("time_slices") or {}).get("count", 1)
        writer.finish(result.image, result.passes, cancel=engine.escape_pressed,
                      changed=result.stats["refined_pixels"] > 0 or passes_run > 1
                      or slices > 1)
    elif writer.rows_written == 0:
        # Cancelled before any row was shown: Blender 5.x crashes saving a still whose
        # engine never began a result, so hand it one (black) row.
        writer.write_first_row(result.image)
    return result


def _render_preview(engine, depsgraph) -> None:
    """A thumbnail from Blender's preview scene: the Draft preset, no report lines."""
    start = time.perf_counter()
    scene = depsgraph.scene
    exported = export_scene(depsgraph, engine.escape_pressed)
    export_seconds = time.perf_counter() - start
    base = scene.whitted.render_settings(threads=scene.render.threads, chunk_size=CHUNK_RAYS)
    result = _trace(engine, depsgraph, exported, preset_settings("draft", base))
    PREVIEWS.append(dict(seconds=time.perf_counter() - start, export_seconds=export_seconds,
                         trace_seconds=result.stats["seconds"]["total"],
                         pixels=result.stats["pixels"], triangles=exported.triangles))
    del PREVIEWS[:-64]


def _render(engine, depsgraph) -> None:
    scene = depsgraph.scene
    start = time.perf_counter()
    engine.update_stats("", "Whitted: exporting scene")
    settings = scene.whitted.render_settings(threads=scene.render.threads,
                                             chunk_size=CHUNK_RAYS, targets=True)
    # Motion blur: what moves, at the instants of the shutter the core renders.
    exported = export_scene(depsgraph, engine.escape_pressed,
                            time_slices=slice_count(settings), frame_set=engine.frame_set)
    # Only a final render is composited: its report also names the passes read in vain.
    exported.warnings.extend(compositor_warnings(scene, depsgraph.view_layer))
    exported.warnings.extend(data_passes.vector_warnings(scene, depsgraph.view_layer))
    export_seconds = time.perf_counter() - start
    for warning in exported.warnings:
        engine.report({"WARNING"}, f"Whitted: {warning}")
    with warnings.catch_warnings(record=True) as caught:     # the core's, for the report
        warnings.simplefilter("always", SceneWarning)
        warnings.simplefilter("always", BudgetWarning)
        result = _trace(engine, depsgraph, exported, settings)
    for warning in caught:
        if issubclass(warning.category, (SceneWarning, BudgetWarning)):
            exported.warnings.append(str(warning.message))
            engine.report({"WARNING"}, f"Whitted: {warning.message}")
    LAST_STATS.clear()
    LAST_STATS.update(result.stats, export_seconds=export_seconds,
                      objects=exported.objects, triangles=exported.triangles,
                      warnings=list(exported.warnings),
                      wall_seconds=time.perf_counter() - start)
    engine.update_stats("", summary(result.stats, export_seconds))
    engine.report({"INFO"}, f"Whitted plan: {exported_plan_summary(result.stats)}; "
                            f"rays: {rays_text(result.stats['rays'])}")
    engine.report({"INFO"}, f"Whitted time {result.stats['seconds']['total']:.2f} s, "
                            f"{time_split_text(result.stats)}")
    report_backend(engine, result.stats)
    line = prediction_line(result.stats)
    if line:
        engine.report({"INFO"}, line)
    first_run.start(bpy.app.background)


def prediction_line(stats: dict) -> str | None:
    """The target's plan against what came of it, and the picture's own error estimate."""
    parts = []
    if stats.get("predicted_seconds") is not None:
        parts.append(f"predicted {stats['predicted_seconds']:.2f} s, measured "
                     f"{stats['seconds']['total']:.2f} s")
    if stats.get("estimated_rmse") is not None:
        parts.append(f"estimated RMSE {stats['estimated_rmse']:.4f}")
    target = stats.get("target")
    if target:
        state = "reached" if target["reached"] else "not reached"
        parts.append(f"{sum(target['passes'])} samples in {len(target['passes'])} pass(es), "
                     f"target {state}")
    return f"Whitted: {'; '.join(parts)}" if parts else None


def report_backend(engine, stats: dict) -> None:
    """Which back end traced, and what compiling its kernels cost in this session."""
    if stats.get("backend_warning"):
        engine.report({"WARNING"}, f"Whitted: {stats['backend_warning']}")
    if stats.get("kernel_seconds"):
        how = ("compiled (once per install)" if stats["kernels_compiled"]
               else "loaded from the cache")
        engine.report({"INFO"}, f"Whitted: kernels {how} in {stats['kernel_seconds']:.1f} s")


def summary(stats: dict, export_seconds: float) -> str:
    state = "cancelled" if stats["cancelled"] else "done"
    return (f"Whitted {state} in {stats['seconds']['total']:.2f} s "
            f"(export {export_seconds:.2f} s, {stats['backend']} back end) | "
            f"rays: {rays_text(stats['rays'])} | "
            f"{stats['samples_per_pixel']:.1f} samples/pixel | "
            f"plan: {exported_plan_summary(stats)}")


def exported_plan_summary(stats: dict) -> str:
    return EffectPlan(**stats["plan"]).summary()
