"""Run inside Blender (the bpy wheel) by test_blender.py: an animated scene written as
bundles two ways (export_bundles and the Render-menu operator), and, for each frame, the
core's render of the scene exported in memory, to compare the bundles with."""
import sys
import tempfile
from pathlib import Path

import bpy
import numpy as np

out = Path(sys.argv[sys.argv.index("--") + 1])
link = Path(tempfile.mkdtemp(prefix="whitted-link-"))
(link / "whitted").symlink_to(Path(__file__).resolve().parents[2], target_is_directory=True)
sys.path.insert(0, str(link))
import whitted  # noqa: E402

whitted.register()
try:
    from whitted.addon.export import export_scene
    from whitted.core import render

    bpy.ops.wm.read_factory_settings(use_empty=False)      # cube, light, camera
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 40, 30
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = 1, 2
    cube = bpy.data.objects["Cube"]
    for frame, x in ((1, -0.5), (2, 0.8)):
        cube.location.x = x
        cube.keyframe_insert("location", frame=frame)
    whitted.export_bundles(frames="1-2", out=str(out / "api"))
    assert bpy.ops.render.whitted_export_bundles(directory=str(out / "operator")) == {"FINISHED"}
    for frame in (1, 2):
        scene.frame_set(frame)
        exported = export_scene(bpy.context.evaluated_depsgraph_get())
        settings = scene.whitted.render_settings(threads=1, chunk_size=65536)
        np.save(out / f"memory_{frame}.npy", render(exported.scene, settings).image)
finally:
    whitted.unregister()       # bpy 4.5 hangs at exit while an engine is registered
