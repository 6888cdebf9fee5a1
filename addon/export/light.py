"""Light objects → core lights, in the units of DESIGN.md (those of Cycles).

Power is the light's Power (W) times 2^Exposure where Blender has exposure; an area light
whose "Normalize" is off gives power per unit area, so it is scaled by the area here.
The light's local -Z is where it points; an area light's X and Y axes, scaled by the
object, carry its size. The object's Ray Visibility (camera, glossy, transmission) says
which rays see an area light or a point or spot light with a radius (core/wavefront/seen_lights.py).
"""
from __future__ import annotations

import math

from ...core import AreaLight, PointLight, SpotLight, SunLight
from .report import ExportReport

SHAPE_AREA = {"SQUARE": 1.0, "RECTANGLE": 1.0, "DISK": math.pi / 4, "ELLIPSE": math.pi / 4}


def export_light(obj, matrix, report: ExportReport):
    """One core light for a light object instance, or None for a light type we cannot do."""
    light = obj.data
    color = tuple(float(c) for c in light.color)
    power = float(light.energy) * 2.0 ** float(getattr(light, "exposure", 0.0))
    common = dict(color=color, cast_shadow=_casts_shadow(light), name=obj.name)
    sun_common = dict(common)
    common.update(_ray_visibility(obj))
    position = tuple(matrix.translation)
    direction = tuple(-matrix.col[2].xyz)
    if getattr(light, "use_temperature", False):
        report.warn(f"light {obj.name!r}", "colour temperature is not supported; its colour "
                    "is used")
    if light.type == "POINT":
        return PointLight(position=position, power=power, radius=light.shadow_soft_size,
                          **common)
    if light.type == "SPOT":
        return SpotLight(position=position, direction=direction, power=power,
                         radius=light.shadow_soft_size, spot_size=light.spot_size,
                         blend=light.spot_blend, **common)
    if light.type == "SUN":
        _hard_sun(obj, light, report)
        return SunLight(direction=direction, strength=power, **sun_common)
    if light.type == "AREA":
        return _area_light(obj, light, matrix, position, direction, power, common)
    report.warn(f"light {obj.name!r}", f"{light.type.lower()} lights are not supported; "
                f"this one is left out")
    return None


def _hard_sun(obj, light, report: ExportReport) -> None:
    """Whitted's lamp sun is a direction: Cycles' soft edge of an Angle above 0 is named."""
    angle = float(getattr(light, "angle", 0.0))
    if angle > 1e-6:
        report.warn(f"light {obj.name!r}", f"its Angle ({math.degrees(angle):.2f}°) is not "
                    f"simulated: its shadows are hard, where Cycles softens their edges over "
                    f"{math.degrees(angle):.2f}° (set Angle to 0 to match)")


def _area_light(obj, light, matrix, position, direction, power, common) -> AreaLight:
    scale_x = matrix.col[0].xyz.length
    scale_y = matrix.col[1].xyz.length
    size_x = light.size * scale_x
    stretched = light.shape in ("RECTANGLE", "ELLIPSE")
    size_y = (light.size_y if stretched else light.size) * scale_y
    if not getattr(light, "normalize", True):
        power *= size_x * size_y * SHAPE_AREA[light.shape]
    return AreaLight(position=position, direction=direction,
                     axis_u=tuple(matrix.col[0].xyz.normalized()), size_x=size_x,
                     size_y=size_y, shape=light.shape, power=power, **common)


def _ray_visibility(obj) -> dict:
    """Which rays see the light's shape: the object's Ray Visibility (Cycles: camera off,
    glossy and transmission on for a new light)."""
    return {"visible_camera": bool(getattr(obj, "visible_camera", False)),
            "visible_glossy": bool(getattr(obj, "visible_glossy", True)),
            "visible_transmission": bool(getattr(obj, "visible_transmission", True))}


def _casts_shadow(light) -> bool:
    """Cycles before 4.0 kept the switch in light.cycles; later Blender in light.use_shadow."""
    cycles = getattr(light, "cycles", None)
    if cycles is not None and hasattr(cycles, "cast_shadow"):
        return bool(cycles.cast_shadow)
    return bool(getattr(light, "use_shadow", True))
