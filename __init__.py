"""Whitted: a Whitted-style ray tracing render engine for Blender (extension entry point).

Blender loads this repository root as the package `whitted`; everything Blender-facing
lives in addon/, the renderer itself in core/ (which also works without Blender).
"""
bl_info = {   # read by Blender before 4.2, which knows add-ons but not extensions
    "name": "Whitted",
    "author": "Whitted developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Render Properties > Render Engine > Whitted",
    "description": "Whitted-style recursive ray tracer on NumPy and Embree",
    "category": "Render",
}


def register():
    from .addon import register as register_addon
    register_addon()


def unregister():
    from .addon import unregister as unregister_addon
    unregister_addon()
