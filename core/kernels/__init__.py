"""Compiled per-ray kernels (Numba): the renderer's default back end.

Every kernel is `@kernel`: nopython, no GIL (so the render's thread pool scales), cached
on disk (compiled once per install), no fast-math (results match the NumPy reference
back end to about 1e-12), and NumPy's error model (x/0 is inf, not an exception), which
is what the reference computes too. Only core/integrator/backend.py imports this package,
after it has decided Numba is usable. May import: core.reference and every floor below it.

A `@kernel` creates no array: its caller hands it every array it writes, so it runs without
Numba's reference counting (NRT). With it, each array that a loop reaches through a tuple
or an inlined helper was counted up and down, atomically, on every iteration: the
direct-light loop spent 85 % of its time there (268 against 39 ns a shading point,
measured on three_spheres), and two threads fought over the same counters. A kernel that
must create arrays is `@allocating`; where it also loops over rays, it allocates and hands
the arrays to a `@kernel` that does the loop.
"""
from numba import njit

kernel = njit(nogil=True, cache=True, fastmath=False, error_model="numpy", _nrt=False)
allocating = njit(nogil=True, cache=True, fastmath=False, error_model="numpy")
# Helpers that take arrays are inlined by Numba itself: a call that LLVM leaves out of
# line passes each array as a struct of a dozen scalars, which cost the light kernel half
# its time.
helper = njit(nogil=True, cache=True, fastmath=False, error_model="numpy", inline="always")
