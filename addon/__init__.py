"""The Blender side of Whitted: engine, export, properties, panels. Imports bpy and core."""
from . import bundles, engine, properties, ui

_MODULES = (properties, engine, ui, bundles)


def register() -> None:
    for module in _MODULES:
        module.register()


def unregister() -> None:
    for module in reversed(_MODULES):
        module.unregister()
