"""Volume shaders (the Volume socket of a material's or the World's output) → core.Volume.

Homogeneous media only, with Cycles' coefficients per metre:

    Volume Absorption     σa = density · (1 − colour)
    Volume Scatter        σs = density · colour, anisotropy g
    Principled Volume     σs = density · colour,
                          σa = density · max(1 − colour, 0) · max(1 − √absorption colour, 0),
                          emission = strength · emission colour
    Emission              emission = strength · colour (radiance per metre in a volume)
    Add Shader            the sum; Mix Shader with an unlinked factor: the blend

Whatever varies in space (a density, colour or strength fed by a texture or attribute),
blackbody emission, and other nodes fall back to their unlinked values, or to nothing, and
are named in the render report.
"""
from __future__ import annotations

import numpy as np

from ...core import Volume

_ZERO = np.zeros(3)


class _Medium:
    """Coefficients being summed: σa, σs, emission, and σs-weighted anisotropy."""

    def __init__(self, absorption=_ZERO, scattering=_ZERO, emission=_ZERO, g=0.0):
        self.absorption = np.asarray(absorption, np.float64)
        self.scattering = np.asarray(scattering, np.float64)
        self.emission = np.asarray(emission, np.float64)
        self.g_weight = float(np.mean(self.scattering)) * g     # Σ mean(σs)·g
        self.anisotropies = {round(g, 6)} if np.any(self.scattering > 0) else set()

    def scaled(self, w: float) -> "_Medium":
        out = _Medium(self.absorption * w, self.scattering * w, self.emission * w)
        out.g_weight, out.anisotropies = self.g_weight * w, set(self.anisotropies)
        return out

    def plus(self, other: "_Medium") -> "_Medium":
        out = _Medium(self.absorption + other.absorption, self.scattering + other.scattering,
                      self.emission + other.emission)
        out.g_weight = self.g_weight + other.g_weight
        out.anisotropies = self.anisotropies | other.anisotropies
        return out

    def volume(self) -> Volume:
        mean = float(np.mean(self.scattering))
        g = self.g_weight / mean if mean > 0 else 0.0
        return Volume(absorption=self.absorption, scattering=self.scattering,
                      emission=self.emission, anisotropy=float(np.clip(g, -0.99, 0.99)))


def export_volume(node, owner: str, report) -> Volume | None:
    """The medium `node` (what feeds an output's Volume socket) describes, or None when
    nothing in it maps to one; whatever is approximated is reported against `owner`."""
    medium = _Walk(owner, report).medium(node)
    if medium is None:
        return None
    if len(medium.anisotropies) > 1:
        report.warn(owner, f"volume scatterers of different anisotropies "
                    f"({', '.join(f'{g:g}' for g in sorted(medium.anisotropies))}) are "
                    f"mixed into one, their scattering-weighted mean")
    return medium.volume()      # empty (density 0, say) where it holds nothing


class _Walk:
    def __init__(self, owner: str, report):
        self.owner, self.report = owner, report

    def warn(self, message: str) -> None:
        self.report.warn(self.owner, message)

    def medium(self, node) -> _Medium | None:
        kind = node.bl_idname
        if kind == "NodeReroute":
            return self._linked(node.inputs[0])
        if kind == "ShaderNodeAddShader":
            parts = [self._linked(s) for s in node.inputs]
            parts = [p for p in parts if p is not None]
            return None if not parts else parts[0] if len(parts) == 1 else parts[0].plus(parts[1])
        if kind == "ShaderNodeMixShader":
            return self._mix(node)
        handler = _NODES.get(kind)
        if handler is None:
            self.warn(f"{_label(node)} in the volume is not simulated; it adds no medium")
            return None
        return handler(self, node)

    def _linked(self, socket) -> _Medium | None:
        if not socket.is_linked or socket.links[0].is_muted:
            return None
        return self.medium(socket.links[0].from_node)

    def _mix(self, node) -> _Medium | None:
        fac = node.inputs[0]
        if fac.is_linked:
            self.warn(f"{_label(node)}: a node feeding the volume Mix Shader's factor is not "
                      f"simulated (heterogeneous media); its unlinked value is used")
        f = float(np.clip(fac.default_value, 0.0, 1.0))
        a, b = self._linked(node.inputs[1]), self._linked(node.inputs[2])
        parts = [m.scaled(w) for m, w in ((a, 1 - f), (b, f)) if m is not None]
        return None if not parts else parts[0] if len(parts) == 1 else parts[0].plus(parts[1])

    def value(self, node, name: str) -> float:
        socket = node.inputs[name]
        self._constant(node, socket)
        return float(socket.default_value)

    def colour(self, node, name: str) -> np.ndarray:
        socket = node.inputs[name]
        self._constant(node, socket)
        return np.array(socket.default_value[:3], np.float64)

    def _constant(self, node, socket) -> None:
        if socket.is_linked:
            self.warn(f"{_label(node)}: its {socket.name} is fed by a node (a texture or "
                      f"attribute: a heterogeneous medium), which is not simulated; the "
                      f"unlinked value {_shown(socket.default_value)} is used")


def _absorption(walk: _Walk, node) -> _Medium:
    density = max(walk.value(node, "Density"), 0.0)
    return _Medium(absorption=density * np.maximum(1 - walk.colour(node, "Color"), 0.0))


def _scatter(walk: _Walk, node) -> _Medium:
    density = max(walk.value(node, "Density"), 0.0)
    phase = getattr(node, "phase", "HENYEY_GREENSTEIN")
    if phase != "HENYEY_GREENSTEIN":
        walk.warn(f"{_label(node)}: the {phase.replace('_', ' ').title()} phase function is "
                  f"not simulated; Henyey–Greenstein with its anisotropy is used")
    g = walk.value(node, "Anisotropy") if "Anisotropy" in node.inputs else 0.0
    return _Medium(scattering=density * walk.colour(node, "Color"), g=float(np.clip(g, -0.99, 0.99)))


def _principled(walk: _Walk, node) -> _Medium:
    density = max(walk.value(node, "Density"), 0.0)
    colour = walk.colour(node, "Color")
    tint = np.maximum(walk.colour(node, "Absorption Color"), 0.0)
    absorption = density * np.maximum(1 - colour, 0.0) * np.maximum(1 - np.sqrt(tint), 0.0)
    emission = (max(walk.value(node, "Emission Strength"), 0.0)
                * walk.colour(node, "Emission Color"))
    if walk.value(node, "Blackbody Intensity") > 1e-3:
        walk.warn(f"{_label(node)}: blackbody emission (Blackbody Intensity, Temperature) "
                  f"is not simulated; only its Emission Strength and Color glow")
    g = float(np.clip(walk.value(node, "Anisotropy"), -0.99, 0.99))
    return _Medium(absorption=absorption, scattering=density * colour, emission=emission, g=g)


def _emission(walk: _Walk, node) -> _Medium:
    strength = max(walk.value(node, "Strength"), 0.0)
    return _Medium(emission=strength * walk.colour(node, "Color"))


_NODES = {
    "ShaderNodeVolumeAbsorption": _absorption,
    "ShaderNodeVolumeScatter": _scatter,
    "ShaderNodeVolumePrincipled": _principled,
    "ShaderNodeEmission": _emission,
}


def _label(node) -> str:
    title = node.label or node.name
    kind = getattr(node, "bl_label", node.bl_idname)
    return repr(title) if title == kind else f"{title!r} ({kind})"


def _shown(value) -> str:
    try:
        return "(" + ", ".join(f"{float(v):g}" for v in list(value)[:3]) + ")"
    except TypeError:
        return f"{float(value):g}"
