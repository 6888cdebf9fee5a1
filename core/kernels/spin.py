"""Pure compute without the GIL, for measuring how many cores this process gets now
(core/integrator/cores.py): no memory, no Python, nothing shared between threads."""
import math

from . import kernel


@kernel
def spin(n):
    x = 0.0
    for i in range(n):
        x += math.sin(i * 1e-3) * 1e-9
    return x
