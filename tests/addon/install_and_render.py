"""Run in a fresh bpy process by test_extension.py: install the built zip the way a user
does (Get Extensions → Install from Disk), render with it, and print what came out."""
import json
import os
import sys
from pathlib import Path

# This interpreter has an embreex of its own (the venv's). Put the folder where Blender
# installs an extension's wheels first on the path, so the render proves the bundled one
# (its Embree library is found through the installed embreex package's files).
WHEELS = (Path(os.environ["BLENDER_USER_RESOURCES"]) / "extensions" / ".local" / "lib"
          / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages")
WHEELS.mkdir(parents=True, exist_ok=True)
sys.path.insert(0, str(WHEELS))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

zip_path, out_dir = Path(sys.argv[1]), Path(sys.argv[2])
bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default",
                                         enable_on_install=True)
module = "bl_ext.user_default.whitted"
report = {"enabled": module in bpy.context.preferences.addons}
try:
    scene = bpy.context.scene                            # the default cube, light, camera
    scene.render.engine = "WHITTED"
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.filepath = str(out_dir / "installed.exr")
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(scene.render.filepath)
    pixels = np.empty(64 * 48 * 4, np.float32)
    image.pixels.foreach_get(pixels)
    report.update(mean=float(pixels.reshape(-1, 4)[:, :3].mean()),
                  finite=bool(np.isfinite(pixels).all()),
                  engine_module=sys.modules[module].__file__,
                  backend=sys.modules[f"{module}.addon.engine"].LAST_STATS["backend"],
                  numba_cache=os.environ.get("NUMBA_CACHE_DIR", ""),
                  # the Embree the kernels traced: the library inside the embreex wheel
                  embree_libraries=[lib._name for lib in
                                    sys.modules[f"{module}.core.embree.library"]
                                    ._libraries.values()],
                  **{name: sys.modules[name].__file__ for name in ("numba", "llvmlite")})
finally:
    bpy.ops.preferences.addon_disable(module=module)     # bpy 4.5 hangs at exit otherwise
print("RESULT " + json.dumps(report))
