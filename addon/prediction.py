"""The Sampling panel's prediction: time and error of the final render, before it runs.

"Predict" exports the scene and traces the pilot (core/integrator/pilot.py: a few rows of
the frame, well under a second on the bundled scenes). The pilot is kept per scene with
the knobs it was traced with; while only the samples or the resolution change, the panel
extrapolates from it at every redraw, which costs nothing (core/integrator/predict.py's
extrapolate). Any other knob, or an edit of the scene, makes it stale: the panel says so
and offers Predict again.
"""
from __future__ import annotations

from dataclasses import asdict, replace

import bpy

from ..core.errors import SceneError, SettingsError
from ..core.integrator.calibration import load_calibration
from ..core.integrator.pilot import run_pilot
from ..core.integrator.predict import extrapolate
from . import first_run
from .export import ExportCancelled, export_scene

# scene name → (pilot, the knobs it was traced with but samples, the core scene's camera)
PILOTS: dict = {}
IGNORED_KNOBS = ("samples", "max_samples", "threads", "target_error", "time_budget",
                 "time_limit", "chunk_size")


def knob_signature(settings) -> tuple:
    return tuple(sorted((k, v) for k, v in asdict(settings).items() if k not in IGNORED_KNOBS))


def final_settings(scene):
    from .final import CHUNK_RAYS
    return scene.whitted.render_settings(threads=scene.render.threads, chunk_size=CHUNK_RAYS)


def current_prediction(scene):
    """The prediction at the knobs as they stand, or None if there is no fresh pilot."""
    kept = PILOTS.get(scene.name)
    if kept is None:
        return None
    pilot, signature, exported = kept
    settings = final_settings(scene)
    if knob_signature(settings) != signature or exported.camera is None:
        return None
    scale = scene.render.resolution_percentage / 100
    width = max(1, int(scene.render.resolution_x * scale))
    height = max(1, int(scene.render.resolution_y * scale))
    if (width, height) != (exported.camera.width, exported.camera.height):
        exported = replace(exported, camera=exported.camera.with_resolution(width, height))
    return extrapolate(pilot, exported, settings, load_calibration())


class WHITTED_OT_predict(bpy.types.Operator):
    bl_idname = "whitted.predict"
    bl_label = "Predict"
    bl_description = ("Trace a few rows of the frame to predict the final render's time "
                      "and error (they then follow the samples and resolution as you "
                      "change them)")

    def execute(self, context):
        scene = context.scene
        try:
            exported = export_scene(context.evaluated_depsgraph_get())
            settings = final_settings(scene)
            pilot = run_pilot(exported.scene, settings)
        except (SceneError, SettingsError, ExportCancelled) as err:
            self.report({"ERROR"}, f"Whitted: cannot predict: {err}")
            return {"CANCELLED"}
        except MemoryError:
            self.report({"ERROR"}, "Whitted: out of memory while predicting: lower the "
                                   "resolution or the light samples")
            return {"CANCELLED"}
        PILOTS[scene.name] = (pilot, knob_signature(settings), exported.scene)
        self.report({"INFO"}, f"Whitted: {current_prediction(scene).line()}")
        return {"FINISHED"}


def draw_prediction(layout, scene) -> None:
    """Rows of the Sampling panel: the target knobs and the prediction."""
    settings = scene.whitted
    layout.prop(settings, "target_error")
    layout.prop(settings, "time_budget")
    layout.prop(settings, "time_limit")
    predicted = current_prediction(scene)
    row = layout.row(align=True)
    if predicted is None:
        row.label(text="Prediction: none yet" if scene.name not in PILOTS
                  else "Prediction: knobs or scene changed")
    else:
        error = "?" if predicted.rmse is None else f"{predicted.rmse:.3f}"
        row.label(text=f"Predicted {predicted.seconds:.1f} s, RMSE ≈ {error}")
    row.operator(WHITTED_OT_predict.bl_idname, text="", icon="FILE_REFRESH")
    if first_run.STATE["status"] and first_run.STATE["status"] != "calibrated":
        layout.label(text=f"Whitted: {first_run.STATE['status']}")


@bpy.app.handlers.persistent
def forget_edited(scene, depsgraph) -> None:
    """An edit of anything but the scene's own settings makes its pilot stale."""
    if scene.name in PILOTS and any(not isinstance(u.id, bpy.types.Scene)
                                    for u in depsgraph.updates):
        del PILOTS[scene.name]


def register() -> None:
    bpy.utils.register_class(WHITTED_OT_predict)
    bpy.app.handlers.depsgraph_update_post.append(forget_edited)


def unregister() -> None:
    if forget_edited in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(forget_edited)
    bpy.utils.unregister_class(WHITTED_OT_predict)
    PILOTS.clear()
