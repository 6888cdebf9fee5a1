"""The GGX lobe as a BRDF and Multiscatter GGX's energy compensation, on scalars
(core/reference/microfacet.py compiled). The albedo tables are module constants, which
Numba freezes into the compiled code."""
import math

from ..reference.ggx_albedo_table import ALBEDO, AVERAGE
from ..reference.microfacet import SMALLEST_COS, TABLE_SIZE
from . import kernel
from .glossy import _lambda


@kernel
def _lerp_index(x):
    f = min(max(x, 0.0), 1.0) * (TABLE_SIZE - 1)
    i = min(int(math.floor(f)), TABLE_SIZE - 2)
    return i, f - i


@kernel
def albedos(cos_o, alpha):
    """(E(cos θo, √α), E_avg(√α)), bilinear in the tables."""
    r, wr = _lerp_index(math.sqrt(alpha))
    m, wm = _lerp_index(max(cos_o, SMALLEST_COS))
    low = ALBEDO[r, m] * (1 - wm) + ALBEDO[r, m + 1] * wm
    high = ALBEDO[r + 1, m] * (1 - wm) + ALBEDO[r + 1, m + 1] * wm
    return low * (1 - wr) + high * wr, AVERAGE[r] * (1 - wr) + AVERAGE[r + 1] * wr


@kernel
def compensation(E, E_avg, fss):
    """Multiscatter GGX's factor on a single-scatter lobe of mean Fresnel fss, from the
    albedos (1 where fss is negative: single scatter)."""
    if fss < 0:
        return 1.0
    f = min(fss, 1.0)
    fms = f * E_avg / (1.0 - f * (1.0 - E_avg))
    return 1.0 + fms * (1.0 - E) / E


@kernel
def ggx_lobe(cos_o, cos_i, cos_h, alpha):
    """D(h) · G2(wo, wi) / (4 cos θo cos θi), cosines already clamped."""
    a2 = alpha * alpha
    t = cos_h * cos_h * (a2 - 1.0) + 1.0
    D = a2 / (math.pi * t * t)
    G2 = 1.0 / (1.0 + _lambda(cos_o, alpha) + _lambda(cos_i, alpha))
    return D * G2 / (4.0 * cos_o * cos_i)
