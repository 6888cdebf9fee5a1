"""The Voronoi Texture (core/nodes/voronoi.py) at known points: values read off Cycles
renders of the bpy 4.5 wheel, set up as in test_procedural_textures.py (an emission plane,
Object coordinates, a 0.01-pixel box filter), and the compiled interpreter against the
NumPy reference with every input varying per hit."""
import numpy as np
import pytest

from core.nodes import ProgramBuilder
from core.nodes import codes as c
from core.nodes.voronoi import FEATURES, METRICS, OUTPUTS
from test_procedural_textures import K, diagonal_points, evaluate

DEFAULTS = {"Scale": 5.0, "Detail": 0.0, "Roughness": 0.5, "Lacunarity": 2.0,
            "Smoothness": 1.0, "Exponent": 0.5, "Randomness": 1.0}


def voronoi_sub(dims, feature, metric):
    step = c.VORONOI_STEP
    return dims + step * (FEATURES.index(feature) + step * METRICS.index(metric))


def voronoi_program(dims, feature="F1", metric="EUCLIDEAN", normalize=False,
                    output="Distance", **inputs):
    a = {**DEFAULTS, **inputs}
    b = ProgramBuilder()
    k = (c.VORONOI_NORMALIZE if normalize else 0) | (OUTPUTS.index(output) << 1)
    ins = [b.input(c.IN_POSITION), K((a["Scale"], a["Detail"], a["Roughness"])),
           K((a["Lacunarity"], a["Smoothness"], a["Exponent"])), K((a["Randomness"], 0, 0))]
    return b.finish(b.op(c.VORONOI, voronoi_sub(dims, feature, metric), ins, k))


# (node settings, Cycles' RGB on the diagonal pixels)
CYCLES_VORONOI = [
    (dict(dims=3, Scale=5.0), [0.59342, 0.72004, 0.43737, 0.31271, 0.3364, 0.06798]),
    (dict(dims=3, Scale=5.0, output="Color"),
     [(0.53636, 0.83689, 0.5291), (0.84469, 0.23346, 0.25512), (0.27967, 0.62776, 0.21938),
      (0.89642, 0.99431, 0.6977), (0.08236, 0.379, 0.93713), (0.73272, 0.34512, 0.96052)]),
    (dict(dims=3, Scale=5.0, output="Position"),
     [(-0.89273, 0.96738, 0.10582), (-0.63106, 0.44669, 0.05102), (-0.14407, 0.12555, 0.04388),
      (0.17928, -0.20114, -0.06046), (0.61647, -0.5242, -0.01257), (0.94654, -0.93098, -0.0079)]),
    (dict(dims=3, feature="F2", metric="MANHATTAN", Scale=3.0, Randomness=0.7),
     [1.16809, 0.9024, 1.14845, 0.99941, 0.76669, 0.67028]),
    (dict(dims=2, metric="CHEBYCHEV", Scale=4.0, output="Color"),
     [(0.645, 0.53743, 0.95132), (0.03466, 0.45239, 0.62102), (0.41469, 0.4871, 0.49297),
      (0.59861, 0.26635, 0.32737), (0.07572, 0.66244, 0.85216), (0.02026, 0.41466, 0.24594)]),
    (dict(dims=2, feature="DISTANCE_TO_EDGE", Scale=3.0),
     [0.12676, 0.08862, 0.42783, 0.47746, 0.09238, 0.01172]),
    (dict(dims=3, feature="DISTANCE_TO_EDGE", Scale=2.5, Detail=2.5, Roughness=0.6),
     [0.02024, 0.09153, 0.05259, 0.04565, 0.01676, 0.02948]),
    (dict(dims=3, metric="MINKOWSKI", Scale=3.0, Exponent=1.5, Detail=1.7, Roughness=0.4,
          Lacunarity=2.3), [1.09359, 1.03199, 0.5245, 1.05169, 0.69322, 0.7005]),
    (dict(dims=2, feature="F2", normalize=True, Scale=2.0, Detail=2.0, output="Color"),
     [(0.74885, 0.61635, 0.52517), (0.37532, 0.43429, 0.46215), (0.36053, 0.54287, 0.65794),
      (0.37178, 0.68765, 0.43405), (0.27099, 0.31658, 0.25563), (0.50268, 0.66697, 0.63462)]),
    (dict(dims=3, feature="SMOOTH_F1", Scale=3.0, Smoothness=0.6),
     [0.61242, 0.53297, 0.27808, 0.53646, 0.35244, 0.29683]),
    (dict(dims=2, normalize=True, Scale=3.0, Detail=1.5, Randomness=0.8, output="Position"),
     [(-0.90707, 0.98465, 0.0), (-0.57909, 0.46781, 0.0), (-0.24982, 0.1582, 0.0),
      (0.12622, -0.19787, 0.0), (0.46102, -0.62199, 0.0), (1.00692, -0.94408, 0.0)]),
]


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("settings, expected", CYCLES_VORONOI)
def test_voronoi_matches_cycles_at_known_points(settings, expected, backend):
    got = evaluate(voronoi_program(**settings), diagonal_points(), backend)
    expected = np.array(expected, dtype=float)
    expected = expected if expected.ndim == 2 else np.repeat(expected[:, None], 3, axis=1)
    # The filter's jitter moves a distance by a few 1e-4; a wrong hash, cell or octave
    # changes the cell, the colour by 0.1 or more.
    assert np.allclose(got, expected, atol=2e-3), got


def varying_voronoi_program(sub, k):
    """Every input varies per hit: the vector from the position, the parameters from the
    normal (scale 1-5, detail 0-3, roughness, lacunarity, smoothness, exponent 0.5-2.5,
    randomness)."""
    b = ProgramBuilder()
    pos, nrm = b.input(c.IN_POSITION), b.input(c.IN_NORMAL)
    unit = b.op(c.VMATH, c.VMATH_OPS.index("ABSOLUTE"), [nrm, nrm, nrm, K(1)])
    first = b.op(c.VMATH, 4, [unit, K((4.0, 3.0, 1.0)), K((1.0, 0.0, 0.0)), K(1)])
    second = b.op(c.VMATH, 4, [unit, K((2.0, 1.0, 2.0)), K((1.0, 0.0, 0.5)), K(1)])
    return b.finish(b.op(c.VORONOI, sub, [pos, first, second, unit], k))


VORONOI_OPS = [(voronoi_sub(d, f, m), (norm | (out << 1)))
               for d in (2, 3) for f in FEATURES for m in METRICS
               for norm in (0, c.VORONOI_NORMALIZE) for out in range(len(OUTPUTS))
               if not (f == "DISTANCE_TO_EDGE" and m != "EUCLIDEAN")]


@pytest.mark.parametrize("sub, k", VORONOI_OPS)
def test_compiled_voronoi_agrees_with_reference(sub, k):
    rng = np.random.default_rng(sub + 97 * k)
    p, n = rng.uniform(-3, 3, (60, 3)), rng.uniform(-1, 1, (60, 3))
    program = varying_voronoi_program(sub, k)
    ref = evaluate(program, p, "numpy", n)
    got = evaluate(program, p, "numba", n)
    assert np.all(np.isfinite(ref))
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9), np.abs(got - ref).max()


def test_detail_zero_is_one_octave_and_integer_detail_adds_none():
    """Detail 0 (or roughness 0) is plain F1; detail 2 and 2.0001 differ by a hair."""
    p = diagonal_points()
    base = evaluate(voronoi_program(3, Scale=2.0), p, "numpy")
    flat = evaluate(voronoi_program(3, Scale=2.0, Detail=3.0, Roughness=0.0), p, "numpy")
    assert np.array_equal(base, flat)
    two = evaluate(voronoi_program(3, Scale=2.0, Detail=2.0), p, "numpy")
    near = evaluate(voronoi_program(3, Scale=2.0, Detail=2.0001), p, "numpy")
    assert np.allclose(two, near, atol=1e-3) and not np.array_equal(two, base)
