"""Scene bundles from Blender: one core bundle per frame, rendered later by workers that
have the core and no Blender (docs/distributed.md).

    blender -b file.blend --python-expr \
        "import whitted; whitted.export_bundles(frames='1-250', out='//bundles')"

or Render → Export Whitted Bundles… for the scene's frame range.
"""
from pathlib import Path

import bpy

from ..core import RenderSettings, SceneError, save_bundle
from ..core.integrator.shutter import slice_count
from ..core.io.pathcheck import check_output_folder
from .export import export_scene


def frame_numbers(text: str) -> list:
    """'1-250', '7' or '1,5,10-20' → the frame numbers, in order."""
    numbers = []
    for part in str(text).replace(" ", "").split(","):
        first, _, last = part.partition("-")
        try:
            a, b = int(first), int(last or first)
        except ValueError:
            raise SceneError(f"frames {text!r}: expected a list such as 1-250 or 1,5,10-20") from None
        if b < a:
            raise SceneError(f"frames {text!r}: {part} runs backwards")
        numbers += range(a, b + 1)
    return numbers


def bundle_folder(out: str) -> Path:
    """The folder `out` names, checked as every output is (core/io/pathcheck.py) before
    any frame is exported: a file, a loop or an over-long name is refused here."""
    path = bpy.path.abspath(out)
    if path.startswith("//"):
        raise SceneError(f"out {out!r} is relative to the .blend file, which is not saved yet; "
                         f"save it or give an absolute folder")
    return check_output_folder(path, "give a folder for the bundles")


def export_bundles(frames=None, out="//bundles", scene=None) -> list:
    """Write out/frame_####.whitted for each frame (default: the scene's frame range) with
    the scene's Whitted settings; returns the folders. The current frame is restored."""
    scene = scene or bpy.context.scene
    numbers = (frame_numbers(frames) if frames is not None
               else list(range(scene.frame_start, scene.frame_end + 1)))
    folder = bundle_folder(out)
    # Threads and chunk size are the rendering machine's to choose; they change no pixel.
    settings = scene.whitted.render_settings(threads=0, chunk_size=RenderSettings().chunk_size)
    current, written = scene.frame_current, []
    try:
        for number in numbers:
            scene.frame_set(number)
            exported = export_scene(bpy.context.evaluated_depsgraph_get(),
                                    time_slices=slice_count(settings))
            for warning in exported.warnings:
                print(f"Whitted: frame {number}: {warning}")
            if exported.window is not None:
                print(f"Whitted: frame {number}: the render border is not kept in bundles; "
                      f"the whole frame is written")
            written.append(save_bundle(exported.scene, folder / f"frame_{number:04d}.whitted",
                                       settings, frame=number))
            print(f"Whitted: frame {number} → {written[-1]}")
    finally:
        scene.frame_set(current)
    return written


class WHITTED_OT_export_bundles(bpy.types.Operator):
    """Write one Whitted scene bundle per frame of the frame range, for a render farm"""
    bl_idname = "render.whitted_export_bundles"
    bl_label = "Export Whitted Bundles"
    bl_options = {"REGISTER"}

    directory: bpy.props.StringProperty(name="Folder", subtype="DIR_PATH", default="//bundles")

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        try:
            written = export_bundles(out=self.directory, scene=context.scene)
        except SceneError as exc:
            self.report({"ERROR"}, f"Whitted: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"Whitted: {len(written)} bundle(s) in {bundle_folder(self.directory)}")
        return {"FINISHED"}


def _menu_entry(self, context):
    self.layout.operator(WHITTED_OT_export_bundles.bl_idname, text="Export Whitted Bundles…")


def register() -> None:
    bpy.utils.register_class(WHITTED_OT_export_bundles)
    bpy.types.TOPBAR_MT_render.append(_menu_entry)


def unregister() -> None:
    bpy.types.TOPBAR_MT_render.remove(_menu_entry)
    bpy.utils.unregister_class(WHITTED_OT_export_bundles)
