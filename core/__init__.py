"""Whitted core: a wavefront Whitted-style ray tracer on NumPy and Embree. No Blender here."""
import sys as _sys

if _sys.argv[:1] == ["-m"] and "core" in getattr(_sys, "orig_argv", ()):
    # `python -m core` while this package is still importing (NumPy, Numba): nothing is
    # written yet, so Ctrl-C is one line and 130 (core/cli/main.py takes over from here).
    import os as _os
    import signal as _signal

    def _cancelled(signum, frame):
        _os.write(2, b"cancelled\n")
        _os._exit(130)

    _signal.signal(_signal.SIGINT, _cancelled)

from .errors import SceneError, SceneWarning, SettingsError
from .integrator.presets import PRESET_NAMES, preset_settings
from .integrator.calibration import calibrate
from .integrator.predict import predict
from .integrator.render import RenderResult
from .integrator.target import render
from .io.bundle import load_bundle, save_bundle
from .io.scenefile import load_scene, save_scene
from .scene.camera import Camera
from .scene.environment import EnvironmentTexture
from .scene.lights import AreaLight, PointLight, SpotLight, SunLight
from .scene.material import CheckerTexture, ImageTexture, Material
from .scene.scene import Scene, World
from .scene.volume import Volume
from .settings import RenderSettings

__all__ = [
    "AreaLight", "Camera", "CheckerTexture", "EnvironmentTexture", "ImageTexture", "Material", "PRESET_NAMES", "PointLight",
    "RenderResult", "RenderSettings", "Scene", "SceneError", "SceneWarning", "SettingsError", "SpotLight",
    "SunLight", "Volume", "World", "calibrate", "load_bundle", "load_scene", "predict", "preset_settings", "render",
    "save_bundle", "save_scene",
]

