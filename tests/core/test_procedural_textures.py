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


def pattern_program(code, sub, k, *operands, vector=None):
    """One texture op on the position (or `vector(builder)`), its other operands constant."""
    b = ProgramBuilder()
    v = b.input(c.IN_POSITION) if vector is None else vector(b)
    return b.finish(b.op(code, sub, [v] + [K(x) for x in operands], k))


def floored_cells(b):
    """floor(4 · position): White Noise hashes float bits, so only inputs both renderers
    compute exactly (integers) can agree."""
    scaled = b.op(c.VMATH, c.VMATH_OPS.index("SCALE"), [b.input(c.IN_POSITION)] * 3 + [K(4.0)])
    return b.op(c.VMATH, c.VMATH_OPS.index("FLOOR"), [scaled] * 3 + [K(1.0)])


WAVE = c.WAVE_STEP
# (program, channel, Cycles' values on the diagonal, tolerance)
CYCLES_PATTERNS = [
    ("gradient radial", lambda: pattern_program(c.GRADIENT, 6, 0), 0,
     [0.87499, 0.87498, 0.87495, 0.37505, 0.37502, 0.37501], 1e-3),
    ("gradient quadratic sphere", lambda: pattern_program(c.GRADIENT, 5, 0), 0,
     [0.0, 0.04182, 0.53998, 0.53998, 0.04182, 0.0], 1e-3),
    ("gradient easing", lambda: pattern_program(c.GRADIENT, 2, 0), 0,
     [0.0, 0.0, 0.0, 0.09234, 0.59335, 0.98879], 1e-3),
    ("wave rings spherical saw", lambda: pattern_program(
        c.WAVE, 1 + WAVE * (3 + WAVE * 1), 0, (1.0, 3.0, 2.5), (1.0, 0.5, 0.5)), 0,
     [0.33318, 0.64904, 0.89091, 0.0068, 0.69616, 0.2941], 3e-3),
    ("wave rings z tri", lambda: pattern_program(
        c.WAVE, 2 + WAVE * (2 + WAVE * 1), 0, (0.7, 1.0, 2.0), (2.0, 0.5, 0.0)), 0,
     [0.16549, 0.39768, 0.84003, 0.75157, 0.47772, 0.0417], 3e-3),
    ("magic depth 2 colour", lambda: pattern_program(c.MAGIC, 2, 0, (1.0, 1.5, 0)), 1,
     [1.0, 0.05106, 0.74888, 0.74888, 0.05106, 1.0], 3e-3),
    ("magic depth 0 fac", lambda: pattern_program(c.MAGIC, 0, c.MAGIC_FAC, (1.0, 0.0, 0)), 0,
     [1.16605, 0.56943, 0.93297, 0.93297, 0.56943, 1.16605], 1e-3),
    ("white noise 3D colour", lambda: pattern_program(
        c.WHITE_NOISE, 3, c.NOISE_COLOR, 0.0, vector=floored_cells), 1,
     [0.73528, 0.82964, 0.62776, 0.04462, 0.5059, 0.25594], 1e-6),
    ("white noise 2D colour", lambda: pattern_program(
        c.WHITE_NOISE, 2, c.NOISE_COLOR, 0.0, vector=floored_cells), 1,
     [0.53743, 0.57488, 0.4871, 0.26635, 0.66244, 0.41466], 1e-6),
    ("white noise 4D colour", lambda: pattern_program(
        c.WHITE_NOISE, 4, c.NOISE_COLOR, 0.25, vector=floored_cells), 1,
     [0.14223, 0.42975, 0.9085, 0.37653, 0.921, 0.72053], 1e-6),
    ("white noise 3D value", lambda: pattern_program(
        c.WHITE_NOISE, 3, 0, 0.0, vector=floored_cells), 0,
     [0.35615, 0.70347, 0.27967, 0.25902, 0.75174, 0.56097], 1e-6),
]


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("name, make, channel, expected, tol", CYCLES_PATTERNS,
                         ids=[case[0] for case in CYCLES_PATTERNS])
def test_patterns_match_cycles_at_known_points(name, make, channel, expected, tol, backend):
    got = evaluate(make(), diagonal_points(), backend)
    assert np.allclose(got[:, channel], expected, atol=tol + 1e-5), got[:, channel]


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_white_noise_1d_reads_w_alone(backend):
    got = evaluate(pattern_program(c.WHITE_NOISE, 1, c.NOISE_COLOR, 0.25), diagonal_points(),
                   backend)
    assert np.allclose(got[:, 1], 0.75773, atol=1e-5)       # Cycles, at every pixel


def varying_pattern_program(code, sub, k):
    """The op with every operand varying per hit (position, normal and their mixes)."""
    b = ProgramBuilder()
    pos, nrm = b.input(c.IN_POSITION), b.input(c.IN_NORMAL)
    pool = [pos, b.op(c.VMATH, 0, [nrm, K((1.0, 1.5, 2.0)), nrm, K(1)]),
            b.op(c.VMATH, 2, [nrm, K((1.0, 0.5, 0.3)), nrm, K(1)])]
    return b.finish(b.op(code, sub, pool[:c.ARITY[code]], k))


def brick_program(want_fac, settings, scale, mortar_size, mortar_smooth, bias, color1=0.8):
    b = ProgramBuilder()
    k = b.table(settings)
    ins = [b.input(c.IN_POSITION), K(color1), K(0.2), K(0.0),
           K((scale, mortar_size, mortar_smooth)), K((bias, 0.5, 0.25))]
    return b.finish(b.op(c.BRICK, int(want_fac), ins, k))


SQUASHED = (0.3, 3, 0.6, 2)           # offset, offset frequency, squash, squash frequency


@pytest.mark.parametrize("backend", ["numpy", "numba"])
@pytest.mark.parametrize("program, expected", [
    (lambda: brick_program(False, (0.5, 2, 1.0, 2), 2.0, 0.02, 0.1, 0.0),
     [0.27517, 0.38165, 0.71303, 0.43199, 0.53824, 0.25013]),
    (lambda: brick_program(True, SQUASHED, 1.5, 0.05, 0.5, 0.2),
     [0.0, 0.0, 0.83961, 1.0, 0.0, 1.0]),
    (lambda: brick_program(False, SQUASHED, 1.5, 0.05, 0.5, 0.2, (0.9, 0.2, 0.1)),
     [0.2, 0.72797, 0.10562, 0.0, 0.42236, 0.0])])
def test_brick_matches_cycles_at_known_points(program, expected, backend):
    got = evaluate(program(), diagonal_points(), backend)
    assert np.allclose(got[:, 0], expected, atol=6e-3), got[:, 0]


@pytest.mark.parametrize("want_fac", [False, True])
@pytest.mark.parametrize("settings", [(0.5, 2, 1.0, 2), SQUASHED, (0.7, 0, 1.0, 0)])
def test_compiled_brick_agrees_with_reference(want_fac, settings):
    rng = np.random.default_rng(5)
    p, n = rng.uniform(-3, 3, (300, 3)), rng.uniform(-1, 1, (300, 3))
    b = ProgramBuilder()
    k = b.table(settings)
    pos, nrm = b.input(c.IN_POSITION), b.input(c.IN_NORMAL)
    colour = b.op(c.VMATH, 15, [nrm, nrm, nrm, K(1)])           # |normal|: per hit
    sizes = b.op(c.VMATH, 0, [b.op(c.VMATH, 13, [colour] * 3 + [K(0.1)]), K((1.5, 0.02, 0.3)),
                              nrm, K(1)])
    ins = [pos, colour, K((0.1, 0.5, 0.9)), K(0.05), sizes, K((0.1, 0.5, 0.25))]
    program = b.finish(b.op(c.BRICK, int(want_fac), ins, k))
    ref = evaluate(program, p, "numpy", n)
    assert np.allclose(evaluate(program, p, "numba", n), ref, rtol=1e-9, atol=1e-9)


PATTERN_OPS = ([(c.WHITE_NOISE, d, k) for d in (1, 2, 3, 4) for k in (0, c.NOISE_COLOR)]
               + [(c.GRADIENT, t, 0) for t in range(7)]
               + [(c.WAVE, p + WAVE * (d + WAVE * t), 0)
                  for t in (0, 1) for d in range(4) for p in range(3)]
               + [(c.MAGIC, depth, k) for depth in range(11) for k in (0, c.MAGIC_FAC)])


@pytest.mark.parametrize("code, sub, k", PATTERN_OPS)
def test_compiled_patterns_agree_with_reference(code, sub, k):
    rng = np.random.default_rng(sub)
    p, n = rng.uniform(-3, 3, (200, 3)), rng.uniform(-2, 2, (200, 3))
    program = varying_pattern_program(code, sub, k)
    ref = evaluate(program, p, "numpy", n)
    got = evaluate(program, p, "numba", n)
    assert np.all(np.isfinite(ref))
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-9), np.abs(got - ref).max()
