"""Whitted core: a wavefront Whitted-style ray tracer on NumPy and Embree. No Blender here."""
from .bundle import load_bundle, save_bundle
from .camera import Camera
from .environment import EnvironmentTexture
from .errors import SceneError, SceneWarning, SettingsError
from .lights import AreaLight, PointLight, SpotLight, SunLight
from .material import CheckerTexture, ImageTexture, Material
from .presets import PRESET_NAMES, preset_settings
from .render import RenderResult, render
from .scene import Scene, World
from .scenefile import load_scene, save_scene
from .settings import RenderSettings

__all__ = [
    "AreaLight", "Camera", "CheckerTexture", "EnvironmentTexture", "ImageTexture", "Material", "PRESET_NAMES", "PointLight",
    "RenderResult", "RenderSettings", "Scene", "SceneError", "SceneWarning", "SettingsError", "SpotLight",
    "SunLight", "World", "load_bundle", "load_scene", "preset_settings", "render", "save_bundle", "save_scene",
]

