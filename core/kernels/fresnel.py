"""Unpolarised dielectric Fresnel on scalars (core/optics.py compiled), shared by the spawn,
shadow and direct-light kernels."""
import math

from . import kernel

EXACT, SCHLICK = 0, 1


@kernel
def _cos_t(cos_i, eta):
    sin2_t = (1.0 - cos_i * cos_i) / (eta * eta)
    return math.sqrt(max(1.0 - sin2_t, 0.0))


@kernel
def fresnel(cos_i, eta, model):
    """Unpolarised dielectric reflectance (optics.fresnel_dielectric / fresnel_schlick)."""
    cos_i = min(max(cos_i, 0.0), 1.0)
    if (1.0 - cos_i * cos_i) > eta * eta:
        return 1.0
    if model == SCHLICK:
        r0 = ((eta - 1.0) / (eta + 1.0)) ** 2
        c = _cos_t(cos_i, eta) if eta < 1.0 else cos_i
        return r0 + (1.0 - r0) * (1.0 - c) ** 5
    if eta == 1.0:
        return 0.0      # no interface, even at grazing incidence
    cos_t = _cos_t(cos_i, eta)
    r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    f = 0.5 * (r_s * r_s + r_p * r_p)
    return 1.0 if math.isnan(f) else f
