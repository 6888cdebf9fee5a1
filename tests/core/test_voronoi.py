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
            "Smoothness": 1.0, "Exponent": 0.5, "Randomness": 1.0, "W": 0.0}


def voronoi_sub(dims, feature, metric):
    step = c.VORONOI_STEP
    return dims + step * (FEATURES.index(feature) + step * METRICS.index(metric))


def voronoi_program(dims, feature="F1", metric="EUCLIDEAN", normalize=False,
                    output="Distance", **inputs):
    a = {**DEFAULTS, **inputs}
    b = ProgramBuilder()
    k = (c.VORONOI_NORMALIZE if normalize else 0) | (OUTPUTS.index(output) << 1)
    ins = [b.input(c.IN_POSITION), K((a["Scale"], a["Detail"], a["Roughness"])),
           K((a["Lacunarity"], a["Smoothness"], a["Exponent"])), K((a["Randomness"], a["W"], 0))]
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
    # 1D reads W alone: one value over the whole plane.
    (dict(dims=1, Scale=5.0, W=0.37), [0.70164] * 6),
    (dict(dims=1, feature="F2", Scale=3.0, W=1.3, output="Color"),
     [(0.79373, 0.62768, 0.93408)] * 6),
    (dict(dims=1, feature="DISTANCE_TO_EDGE", Scale=4.0, W=0.77), [0.25931] * 6),
    (dict(dims=1, normalize=True, Scale=2.0, W=0.3, Detail=2.0, output="W"), [0.30702] * 6),
    (dict(dims=1, feature="N_SPHERE_RADIUS", Scale=3.0, W=0.45, output="Radius"),
     [0.28297] * 6),
    (dict(dims=1, feature="SMOOTH_F1", Scale=2.0, W=0.3, Smoothness=0.5), [0.01757] * 6),
    (dict(dims=4, Scale=3.0, W=0.6, output="Color"),
     [(0.97116, 0.07805, 0.93513), (0.14844, 0.37605, 0.56165), (0.03047, 0.31453, 0.28523),
      (0.45134, 0.72599, 0.86086), (0.26408, 0.28988, 0.50671), (0.379, 0.97127, 0.18912)]),
    (dict(dims=4, Scale=3.0, W=0.6, output="Position"),
     [(-1.00961, 1.02348, -0.06181), (-0.61719, 0.60605, 0.03099), (0.01016, 0.04881, -0.12353),
      (0.15045, -0.37971, 0.11031), (0.42136, -0.47475, 0.09663), (1.12633, -0.85999, -0.05869)]),
    (dict(dims=4, Scale=3.0, W=0.6, output="W"),
     [0.45826, 0.52055, 0.59289, 0.54461, 0.60002, 0.49311]),
    (dict(dims=4, feature="F2", metric="CHEBYCHEV", Scale=2.0, W=0.2, Detail=1.5),
     [0.95294, 0.72195, 0.86076, 0.82268, 1.0412, 0.82611]),
    (dict(dims=4, feature="DISTANCE_TO_EDGE", Scale=2.0, W=1.1),
     [0.14947, 0.23376, 0.03033, 0.07194, 0.07804, 0.05033]),
    (dict(dims=4, feature="SMOOTH_F1", Scale=2.0, W=0.3, Smoothness=0.5, output="Color"),
     [(0.47701, 0.92771, 0.20786), (0.46714, 0.81432, 0.41259), (0.60635, 0.73973, 0.5227),
      (0.3232, 0.17962, 0.51354), (0.50488, 0.32997, 0.61225), (0.83248, 0.53563, 0.6921)]),
    (dict(dims=3, feature="N_SPHERE_RADIUS", Scale=4.0, output="Radius"),
     [0.39195, 0.39717, 0.42983, 0.4388, 0.32802, 0.32486]),
    (dict(dims=2, feature="N_SPHERE_RADIUS", Scale=3.0, Randomness=0.6, output="Radius"),
     [0.40426, 0.2682, 0.44939, 0.39642, 0.33106, 0.43799]),
    (dict(dims=4, feature="N_SPHERE_RADIUS", Scale=2.0, W=0.4, output="Radius"),
     [0.28283, 0.4638, 0.4062, 0.34126, 0.48286, 0.39657]),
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
    normal (scale 1-5, detail 0-3, roughness, lacunarity 1-3, smoothness, exponent
    0.5-2.5, randomness, W -1.5-1.5)."""
    b = ProgramBuilder()
    pos, nrm = b.input(c.IN_POSITION), b.input(c.IN_NORMAL)
    unit = b.op(c.VMATH, c.VMATH_OPS.index("ABSOLUTE"), [nrm, nrm, nrm, K(1)])
    first = b.op(c.VMATH, 4, [unit, K((4.0, 3.0, 1.0)), K((1.0, 0.0, 0.0)), K(1)])
    second = b.op(c.VMATH, 4, [unit, K((2.0, 1.0, 2.0)), K((1.0, 0.0, 0.5)), K(1)])
    half_y = b.op(c.VMATH, c.VMATH_OPS.index("MULTIPLY"), [pos, K((0.0, 0.5, 0.0)), pos, K(1)])
    third = b.op(c.VMATH, 4, [unit, K((1.0, 0.0, 0.0)), half_y, K(1)])
    return b.finish(b.op(c.VORONOI, sub, [pos, first, second, third], k))


# Metrics matter to F1, F2 and Smooth F1 from 2D up; each case checks every output.
VORONOI_CASES = [(d, f, m) for d in (1, 2, 3, 4) for f in FEATURES for m in METRICS
                 if m == "EUCLIDEAN" or (d > 1 and f in ("F1", "F2", "SMOOTH_F1"))]


@pytest.mark.parametrize("dims, feature, metric", VORONOI_CASES)
def test_compiled_voronoi_agrees_with_reference(dims, feature, metric):
    sub = voronoi_sub(dims, feature, metric)
    rng = np.random.default_rng(sub)
    p, n = rng.uniform(-3, 3, (40, 3)), rng.uniform(-1, 1, (40, 3))
    for output in range(len(OUTPUTS)):
        k = (output << 1) | (METRICS.index(metric) + output) % 2      # normalize or not
        program = varying_voronoi_program(sub, k)
        ref = evaluate(program, p, "numpy", n)
        got = evaluate(program, p, "numba", n)
        assert np.all(np.isfinite(ref))
        assert np.allclose(got, ref, rtol=1e-9, atol=1e-9), (OUTPUTS[output],
                                                             np.abs(got - ref).max())


def test_detail_zero_is_one_octave_and_integer_detail_adds_none():
    """Detail 0 (or roughness 0) is plain F1; detail 2 and 2.0001 differ by a hair."""
    p = diagonal_points()
    base = evaluate(voronoi_program(3, Scale=2.0), p, "numpy")
    flat = evaluate(voronoi_program(3, Scale=2.0, Detail=3.0, Roughness=0.0), p, "numpy")
    assert np.array_equal(base, flat)
    two = evaluate(voronoi_program(3, Scale=2.0, Detail=2.0), p, "numpy")
    near = evaluate(voronoi_program(3, Scale=2.0, Detail=2.0001), p, "numpy")
    assert np.allclose(two, near, atol=1e-3) and not np.array_equal(two, base)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_linked_lacunarity_varies_per_hit_as_in_cycles(backend):
    """Lacunarity = 0.5·x + 2 from the position (Blender 4.5's Cycles honours the link;
    an older svm_voronoi read it from the Smoothness socket)."""
    b = ProgramBuilder()
    pos = b.input(c.IN_POSITION)
    x = b.op(c.SEPARATE, 0, [pos])
    lacunarity = b.op(c.MATH, c.MATH_OPS.index("MULTIPLY_ADD"), [x, K(0.5), K(2.0)])
    second = b.op(c.COMBINE, 0, [lacunarity, K(1.0), K(0.5)])
    program = b.finish(b.op(c.VORONOI, voronoi_sub(3, "F1", "EUCLIDEAN"),
                            [pos, K((2.0, 2.0, 0.5)), second, K((1.0, 0.0, 0.0))], 0))
    got = evaluate(program, diagonal_points(), backend)[:, 0]
    assert np.allclose(got, [0.98755, 0.69708, 0.66247, 0.98329, 0.76699, 0.33483],
                       atol=2e-3), got
