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
    "description": "Whitted-style recursive ray tracer on Embree and Numba kernels",
    "category": "Render",
}


def register():
    from .addon import register as register_addon
    register_addon()
    # As an extension the package is bl_ext.<repo>.whitted: `import whitted` in a
    # --python-expr (export_bundles below) should find it under its short name too.
    import sys
    sys.modules.setdefault("whitted", sys.modules[__name__])


def export_bundles(frames=None, out="//bundles"):
    """One core scene bundle per frame (addon/bundles.py; docs/distributed.md)."""
    from .addon.bundles import export_bundles as export
    return export(frames=frames, out=out)


def unregister():
    from .addon import unregister as unregister_addon
    unregister_addon()
    import sys
    if __name__ != "whitted" and sys.modules.get("whitted") is sys.modules[__name__]:
        del sys.modules["whitted"]      # the alias register() made, and only that
