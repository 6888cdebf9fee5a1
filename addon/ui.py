"""Whitted's own panels, and Blender's light, material, world, camera and output panels
opened to WHITTED through their COMPAT_ENGINES sets."""
from __future__ import annotations

import bpy

from . import kernel_compile
from .prediction import draw_prediction

ENGINE = "WHITTED"
# Panels written for Blender's internal engines that describe data Whitted reads too.
SHARED_ENGINES = {"BLENDER_RENDER", "BLENDER_EEVEE", "BLENDER_EEVEE_NEXT"}
SHARED_CONTEXTS = {"data", "material", "world", "output", "object", "view_layer"}
# Render-context panels of those engines are about their own sampling: not ours.
SHARED_RENDER_PANELS = {"RENDER_PT_format", "RENDER_PT_frame_range", "RENDER_PT_output",
                        "RENDER_PT_color_management", "RENDER_PT_color_management_curves",
                        "RENDER_PT_color_management_display_settings"}


class WhittedPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    COMPAT_ENGINES = {ENGINE}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class WHITTED_PT_sampling(WhittedPanel, bpy.types.Panel):
    bl_label = "Sampling"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.scene.whitted
        layout.prop(settings, "preset")
        layout.prop(settings, "samples")
        layout.prop(settings, "adaptive_threshold")
        row = layout.row()
        row.active = settings.adaptive_threshold > 0
        row.prop(settings, "max_samples")
        col = layout.column(heading="Viewport")
        col.prop(settings, "viewport_samples")
        col.prop(settings, "viewport_start_divider")
        draw_prediction(layout.column(heading="Final"), context.scene)
        if kernel_compile.STATE["status"]:
            layout.label(text=f"Whitted: {kernel_compile.STATE['status']}", icon="INFO")


class WHITTED_PT_light_paths(WhittedPanel, bpy.types.Panel):
    bl_label = "Light Paths"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.scene.whitted
        layout.prop(settings, "max_depth")
        layout.prop(settings, "cutoff")
        layout.prop(settings, "area_samples")
        layout.prop(settings, "glossy_samples")
        layout.prop(settings, "world_samples")
        layout.prop(settings, "volume_steps")
        layout.prop(settings, "transmissive_shadows")
        layout.prop(settings, "light_sampler")


class WHITTED_PT_passes(WhittedPanel, bpy.types.Panel):
    bl_label = "Whitted Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(context.scene.whitted, "effect_passes")
        # Cycles' data passes that EEVEE's panels, shown for Whitted, leave out; the AO
        # distance there is EEVEE's own, Whitted's (and Cycles') is the World's.
        layer = context.view_layer
        col = layout.column(heading="Indexes", align=True)
        col.prop(layer, "use_pass_object_index")
        col.prop(layer, "use_pass_material_index")
        layout.prop(layer, "use_pass_uv")
        world = context.scene.world
        if world is not None:
            row = layout.row()
            row.active = layer.use_pass_ambient_occlusion
            row.prop(world.light_settings, "distance", text="AO Distance")


class WHITTED_PT_motion_blur(WhittedPanel, bpy.types.Panel):
    """Blender's shutter (render.motion_blur_*), as Cycles' panel shows it."""
    bl_label = "Motion Blur"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context):
        self.layout.prop(context.scene.render, "use_motion_blur", text="")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        render = context.scene.render
        layout.active = render.use_motion_blur
        if hasattr(render, "motion_blur_position"):      # Blender 4.x; Cycles' before
            layout.prop(render, "motion_blur_position", text="Position")
        layout.prop(render, "motion_blur_shutter")
        layout.prop(context.scene.whitted, "time_samples")
        layout.template_curve_mapping(render, "motion_blur_shutter_curve")


CLASSES = (WHITTED_PT_sampling, WHITTED_PT_light_paths, WHITTED_PT_motion_blur,
           WHITTED_PT_passes)
_opened: list = []


def shared_panels():
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if not isinstance(engines, set) or not engines & SHARED_ENGINES:
            continue
        context = getattr(panel, "bl_context", "")
        if context in SHARED_CONTEXTS or panel.__name__ in SHARED_RENDER_PANELS:
            yield panel


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    for panel in shared_panels():
        if ENGINE not in panel.COMPAT_ENGINES:
            panel.COMPAT_ENGINES.add(ENGINE)
            _opened.append(panel)


def unregister() -> None:
    for panel in _opened:
        panel.COMPAT_ENGINES.discard(ENGINE)
    _opened.clear()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
