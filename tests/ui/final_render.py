"""Run by Blender (`blender -b scene.blend --python final_render.py -- W H out.png`): the
scene's final render at W x H, the camera frame's size in the window test's viewport, so
that the two compare pixel for pixel."""
import sys
from pathlib import Path

import bpy

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scenes"))
import demo  # noqa: E402

width, height, out = sys.argv[sys.argv.index("--") + 1:][:3]
demo.load_addon()
scene = bpy.context.scene
scene.render.resolution_x, scene.render.resolution_y = int(width), int(height)
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
