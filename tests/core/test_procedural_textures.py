"""Procedural textures (core/nodes/noise.py and friends) at known points: values read off
Cycles renders of the bpy 4.5 wheel (an emission plane, Object coordinates, a 0.01-pixel
box filter so each pixel is the texture at its centre), and the compiled interpreter
against the NumPy reference."""
import numpy as np
import pytest

from core.nodes import ProgramBuilder
from core.nodes import codes as c
from core.nodes.reference import run

K = ProgramBuilder.constant
DIAGONAL = (0, 3, 6, 9, 12, 15)      # pixels (i, i) of a 16×16 render of a 2×2 plane
NOISE_DEFAULTS = {"W": 0.0, "Scale": 5.0, "Detail": 2.0, "Roughness": 0.5,
                  "Lacunarity": 2.0, "Offset": 0.0, "Gain": 1.0, "Distortion": 0.0}


def diagonal_points():
    centre = (np.array(DIAGONAL) + 0.5) / 8.0 - 1.0
    return np.column_stack([centre, -centre, np.zeros(len(centre))])


def noise_program(dims, kind="FBM", normalize=True, output="Fac", vector=None, **inputs):
    a = {**NOISE_DEFAULTS, **inputs}
    b = ProgramBuilder()
    vector = b.input(c.IN_POSITION) if vector is None else vector(b)
    sub = dims + c.NOISE_TYPE_STEP * c.NOISE_TYPES.index(kind)
    flags = (c.NOISE_NORMALIZE if normalize else 0) | (c.NOISE_COLOR if output == "Color" else 0)
    ins = [vector, K((a["W"], a["Scale"], a["Detail"])),
           K((a["Roughness"], a["Lacunarity"], a["Offset"])), K((a["Gain"], a["Distortion"], 0))]
    return b.finish(b.op(c.NOISE, sub, ins, flags))


def evaluate(program, p, backend, n=None):
    uv = np.zeros((len(p), 2))
    n = np.zeros((len(p), 3)) if n is None else n
    if backend == "numpy":
        return run(program, uv, p, n)
    from core.kernels import nodes as knodes
    rho = np.full((len(p), 3), -7.0)
    knodes.evaluate(np.zeros(len(p), np.int32), 0, uv, p, n, np.zeros((len(p), 3)),
                    program.code, program.consts, program.registers, program.output,
                    *program.packed_images, rho)
    return rho


# (node settings, Cycles' values on the diagonal: Fac, or the Color's green channel)
CYCLES_NOISE = [
    (dict(dims=3, Detail=0.0), [0.60335, 0.55041, 0.56107, 0.47164, 0.50627, 0.43279]),
    (dict(dims=2, Detail=0.0), [0.39893, 0.68253, 0.52096, 0.56261, 0.29701, 0.67026]),
    (dict(dims=1, Detail=0.0, W=0.3), [0.78125] * 6),
    (dict(dims=4, Detail=0.0, W=0.7), [0.60691, 0.59881, 0.31867, 0.59065, 0.35078, 0.47721]),
    (dict(dims=3, Detail=3.5, Distortion=0.8, output="Color"),
     [0.51094, 0.6361, 0.37466, 0.41871, 0.52141, 0.59284]),
    (dict(dims=3, kind="RIDGED_MULTIFRACTAL", Detail=4.0, Offset=1.0, Gain=2.0),
     [1.23156, 1.56128, 1.68895, 1.30947, 1.55613, 1.39269]),
    (dict(dims=2, kind="HYBRID_MULTIFRACTAL", Detail=3.3, Offset=0.5, Gain=1.5),
     [0.41922, 1.45478, 0.74233, 0.77181, 0.06482, 0.78218]),
    (dict(dims=4, kind="HETERO_TERRAIN", Detail=2.7, Offset=0.4, W=1.3),
     [0.98869, 0.48085, 0.82064, 0.5143, 0.56677, 0.40776]),
    (dict(dims=3, kind="MULTIFRACTAL", Detail=2.5, Roughness=0.7),
     [0.89173, 0.95897, 1.12591, 1.06997, 0.99809, 0.84578]),
    (dict(dims=3, normalize=False, Detail=2.5),
     [0.03145, 0.03853, 0.12553, -0.01973, 0.0107, -0.14531]),
]


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("settings, expected", CYCLES_NOISE)
def test_noise_matches_cycles_at_known_points(settings, expected, backend):
    got = evaluate(noise_program(**settings), diagonal_points(), backend)
    channel = 1 if settings.get("output") == "Color" else 0
    # Cycles computes in float32 and its 0.01-pixel filter still jitters the point a
    # little; a wrong hash, gradient or octave sum is off by 0.1 or more.
    assert np.allclose(got[:, channel], expected, atol=6e-3), got[:, channel]


def varying_noise_program(dims, kind, flags):
    """Every parameter varies per hit: the vector and (W, scale, detail) from the position,
    (roughness, lacunarity, offset) and (gain, distortion) from the normal."""
    b = ProgramBuilder()
    pos, nrm = b.input(c.IN_POSITION), b.input(c.IN_NORMAL)
    ins = [pos, b.op(c.VMATH, 0, [pos, K((0.0, 5.0, 2.0)), pos, K(1)]),
           b.op(c.VMATH, 2, [nrm, K((0.5, 2.0, 0.7)), nrm, K(1)]),
           b.op(c.VMATH, 0, [nrm, K((1.0, 0.5, 0)), nrm, K(1)])]
    sub = dims + c.NOISE_TYPE_STEP * c.NOISE_TYPES.index(kind)
    return b.finish(b.op(c.NOISE, sub, ins, flags))


@pytest.mark.parametrize("flags", [0, c.NOISE_NORMALIZE, c.NOISE_NORMALIZE | c.NOISE_COLOR])
@pytest.mark.parametrize("kind", c.NOISE_TYPES)
@pytest.mark.parametrize("dims", [1, 2, 3, 4])
def test_compiled_noise_agrees_with_reference(dims, kind, flags):
    rng = np.random.default_rng(dims)
    p, n = rng.uniform(-3, 3, (200, 3)), rng.uniform(-2, 2, (200, 3))
    program = varying_noise_program(dims, kind, flags)
    ref = evaluate(program, p, "numpy", n)
    got = evaluate(program, p, "numba", n)
    assert np.all(np.isfinite(ref))
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9), np.abs(got - ref).max()
