"""core/reference/bump.py's back-end operations with the Numba kernels (core/kernels/bump.py and
the compiled shader-program interpreter), for NumbaStages."""
from __future__ import annotations

import numpy as np

from ..reference.bump import MIN_FACING, PerturbOps
from . import bump as kbump, nodes as knodes


def _contiguous(a):
    return np.ascontiguousarray(a, dtype=np.float64)


def evaluate(program, uv, p, n, attr):
    out = np.zeros((len(uv), 3))
    knodes.evaluate(np.zeros(len(uv), np.int32), 0, _contiguous(uv), _contiguous(p),
                    _contiguous(n), knodes.hit_values_of(attr, len(uv)), program.code,
                    program.consts, program.registers, program.output, *program.packed_images, out)
    return out


def normal_map(color, strength, ns, wo, dpdu, dpdv, facing):
    out = np.empty((len(ns), 3))
    kbump.normal_map(_contiguous(color), float(strength), _contiguous(ns), _contiguous(wo),
                     _contiguous(dpdu), _contiguous(dpdv), _contiguous(facing), MIN_FACING, out)
    return out


def bump(heights, step, perturbation, ns, wo, dpdu, dpdv):
    out = np.empty((len(ns), 3))
    kbump.bump(_contiguous(heights), float(step), perturbation.signed_distance,
               perturbation.strength, _contiguous(ns), _contiguous(wo), _contiguous(dpdu),
               _contiguous(dpdv), MIN_FACING, out)
    return out


COMPILED_PERTURB_OPS = PerturbOps(evaluate, normal_map, bump)
