"""The Blender side of Whitted: engine, export, properties, panels. Imports bpy and core."""
from . import bundles, engine, prediction, properties, ui

_MODULES = (properties, engine, prediction, ui, bundles)


def register() -> None:
    for module in _MODULES:
        module.register()


def unregister() -> None:
    for module in reversed(_MODULES):
        module.unregister()
