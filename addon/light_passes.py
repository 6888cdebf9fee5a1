"""Cycles' light passes as Whitted writes them: which view-layer switch asks for each, and
its name in Blender 4 and in Blender 5 (which renamed them: DiffDir became Diffuse Direct).

The core keeps them all or none (core.render's passes=["light"], 144 bytes a pixel): one
switch on is enough to keep them, and only the passes switched on are registered and
written. What each holds in Whitted's terms: core/wavefront/light_passes.py and
docs/blender-mapping.md.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class LightPass:
    core: str          # the key of core.render's result.passes
    switch: str        # the view layer's property, on the view layer or its .cycles
    on_cycles: bool    # the switch lives in view_layer.cycles (Cycles' own settings)
    blender_4: str
    blender_5: str
    panel: str         # where the switch is, for the report

    def name(self, version) -> str:
        return self.blender_5 if tuple(version) >= (5, 0, 0) else self.blender_4

    def is_on(self, view_layer) -> bool:
        owner = getattr(view_layer, "cycles", None) if self.on_cycles else view_layer
        return bool(getattr(owner, self.switch, False))


def _light(core, switch, b4, b5, panel, on_cycles=False):
    return LightPass(core, switch, on_cycles, b4, b5, f"View Layer → Passes → {panel}")


LIGHT_PASSES = (
    _light("diffuse_direct", "use_pass_diffuse_direct", "DiffDir", "Diffuse Direct",
           "Light → Diffuse → Direct"),
    _light("diffuse_indirect", "use_pass_diffuse_indirect", "DiffInd", "Diffuse Indirect",
           "Light → Diffuse → Indirect"),
    _light("diffuse_color", "use_pass_diffuse_color", "DiffCol", "Diffuse Color",
           "Light → Diffuse → Color"),
    _light("glossy_direct", "use_pass_glossy_direct", "GlossDir", "Glossy Direct",
           "Light → Glossy → Direct"),
    _light("glossy_indirect", "use_pass_glossy_indirect", "GlossInd", "Glossy Indirect",
           "Light → Glossy → Indirect"),
    _light("glossy_color", "use_pass_glossy_color", "GlossCol", "Glossy Color",
           "Light → Glossy → Color"),
    _light("transmission_direct", "use_pass_transmission_direct", "TransDir",
           "Transmission Direct", "Light → Transmission → Direct"),
    _light("transmission_indirect", "use_pass_transmission_indirect", "TransInd",
           "Transmission Indirect", "Light → Transmission → Indirect"),
    _light("transmission_color", "use_pass_transmission_color", "TransCol",
           "Transmission Color", "Light → Transmission → Color"),
    _light("volume_direct", "use_pass_volume_direct", "VolumeDir", "Volume Direct",
           "Light → Volume → Direct", on_cycles=True),
    _light("volume_indirect", "use_pass_volume_indirect", "VolumeInd", "Volume Indirect",
           "Light → Volume → Indirect", on_cycles=True),
    _light("emission", "use_pass_emit", "Emit", "Emission", "Light → Other → Emission"),
    _light("environment", "use_pass_environment", "Env", "Environment",
           "Light → Other → Environment"),
)


def wanted(view_layer) -> list[LightPass]:
    """The light passes this view layer switches on."""
    return [p for p in LIGHT_PASSES if p.is_on(view_layer)]


def by_name(name: str) -> LightPass | None:
    """The light pass a Render Layers socket of this name shows (either Blender's name)."""
    return next((p for p in LIGHT_PASSES if name in (p.blender_4, p.blender_5)), None)


def blender_arrays(passes: dict, version) -> dict:
    """The core's light pass arrays under this Blender's names."""
    return {p.name(version): passes[p.core] for p in LIGHT_PASSES if p.core in passes}
