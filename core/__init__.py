"""Whitted core: a wavefront Whitted-style ray tracer on NumPy and Embree. No Blender here."""
from .camera import Camera
from .errors import SceneError, SettingsError
from .lights import AreaLight, PointLight, SpotLight, SunLight
from .material import CheckerTexture, ImageTexture, Material
from .render import RenderResult, render
from .scene import Scene, World
from .settings import RenderSettings

__all__ = [
    "AreaLight", "Camera", "CheckerTexture", "ImageTexture", "Material", "PointLight",
    "RenderResult", "RenderSettings", "Scene", "SceneError", "SettingsError", "SpotLight",
    "SunLight", "World", "load_scene", "render", "save_scene",
]


def load_scene(path):
    from .scenefile import load_scene as _load
    return _load(path)


def save_scene(scene, path):
    from .scenefile import save_scene as _save
    return _save(scene, path)
