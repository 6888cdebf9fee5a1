"""Small vector helpers on scalars, shared by the light and lobe kernels."""
import math

from . import kernel


@kernel
def _unit(vx, vy, vz):
    length = math.sqrt(vx * vx + vy * vy + vz * vz)
    s = length if length > 0 else 1.0
    return vx / s, vy / s, vz / s
