"""Run by Blender (`blender -b --factory-startup --python build_scene.py -- out.blend`):
the demo scene saved with the factory UI, so that opening it shows a 3D view."""
import sys
from pathlib import Path

import bpy

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
import demo  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
demo.load_addon()
scene = demo.build(width=320, height=180)
scene.whitted.viewport_samples = 4
scene.whitted.viewport_start_divider = 8
# The final render the viewport is compared with: the viewport's last level's settings.
scene.whitted.samples = 1
scene.whitted.adaptive_threshold = 0.02
scene.whitted.max_samples = 4
bpy.ops.wm.save_as_mainfile(filepath=out)
