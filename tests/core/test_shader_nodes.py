"""Shader node programs (core/nodes): known answers of the ops, folding, and the compiled
interpreter against the NumPy reference, op by op and in a render."""
import math

import numpy as np
import pytest

import core
from core.nodes import ProgramBuilder, ShaderProgram
from core.nodes import codes as c
from core.nodes.reference import run

K = ProgramBuilder.constant


def fold(code, sub, *values, k=0, builder=None):
    """The folded value of one op over constant operands."""
    b = builder or ProgramBuilder()
    out = b.op(code, sub, [K(v) for v in values], k)
    assert out.is_const
    return np.array(out.const)


def math_op(name, a, b=0.0, cc=0.0):
    return fold(c.MATH, c.MATH_OPS.index(name), a, b, cc)[0]


@pytest.mark.parametrize("name, args, expected", [
    ("ADD", (2, 3), 5), ("DIVIDE", (1, 0), 0), ("POWER", (-8, 1 / 3), 0), ("POWER", (2, 10), 1024),
    ("LOGARITHM", (8, 2), 3), ("SQRT", (-4,), 0), ("INVERSE_SQRT", (4,), 0.5),
    ("COMPARE", (1.0, 1.05, 0.1), 1), ("WRAP", (5.5, 2, 0), 1.5), ("SNAP", (7.3, 2), 6),
    ("PINGPONG", (3.5, 2), 0.5), ("FLOORED_MODULO", (-1, 3), 2), ("MODULO", (-1, 3), -1),
    ("SMOOTH_MIN", (1, 1, 1), 1 - 1 / 6), ("TRUNC", (-1.7,), -1), ("ROUND", (2.5,), 3),
    ("ARCTAN2", (1, 1), math.pi / 4), ("SIGN", (-3,), -1), ("DEGREES", (math.pi,), 180)])
def test_math_known_answers(name, args, expected):
    assert math_op(name, *args) == pytest.approx(expected)


def test_math_clamp_flag():
    assert fold(c.MATH, c.MATH_OPS.index("ADD"), 0.8, 0.7, 0, k=1)[0] == 1.0


@pytest.mark.parametrize("name, a, b, expected", [
    ("CROSS_PRODUCT", (1, 0, 0), (0, 1, 0), (0, 0, 1)),
    ("PROJECT", (1, 1, 0), (2, 0, 0), (1, 0, 0)),
    ("REFLECT", (1, -1, 0), (0, 2, 0), (1, 1, 0)),
    ("DOT_PRODUCT", (1, 2, 3), (4, 5, 6), (32, 32, 32)),
    ("LENGTH", (3, 4, 0), (0, 0, 0), (5, 5, 5)),
    ("NORMALIZE", (0, 0, 0), (0, 0, 0), (0, 0, 0)),
    ("DIVIDE", (1, 2, 3), (2, 0, 3), (0.5, 0, 1))])
def test_vector_math_known_answers(name, a, b, expected):
    got = fold(c.VMATH, c.VMATH_OPS.index(name), a, b, 0, 1)
    assert np.allclose(got, expected)


BLUE, YELLOW = (0.1, 0.2, 0.8), (0.9, 0.8, 0.1)


@pytest.mark.parametrize("mode, expected", [
    ("MIX", (0.5, 0.5, 0.45)), ("MULTIPLY", (0.1 * 0.95, 0.2 * 0.9, 0.8 * 0.55)),
    ("ADD", (0.55, 0.6, 0.85)), ("SUBTRACT", (-0.35, -0.2, 0.75)),
    ("SCREEN", (1 - 0.55 * 0.9, 1 - 0.6 * 0.8, 1 - 0.95 * 0.2)),
    ("DIFFERENCE", (0.1 * 0.5 + 0.8 * 0.5, 0.2 * 0.5 + 0.6 * 0.5, 0.8 * 0.5 + 0.7 * 0.5)),
    ("LINEAR_LIGHT", (0.1 + 0.4, 0.2 + 0.3, 0.8 - 0.4)),
    ("DARKEN", (0.1, 0.2, 0.45)), ("LIGHTEN", (0.5, 0.5, 0.8))])
def test_blend_modes_known_answers(mode, expected):
    got = fold(c.MIX, c.BLEND_MODES.index(mode), 0.5, BLUE, YELLOW)
    assert np.allclose(got, expected)


def test_value_blend_keeps_hue_and_takes_brightness():
    got = fold(c.MIX, c.BLEND_MODES.index("VALUE"), 1.0, (0.4, 0.2, 0.2), (0.8, 0.8, 0.8))
    assert np.allclose(got, (0.8, 0.4, 0.4))


def test_hue_saturation_value():
    red = (1.0, 0.0, 0.0)
    assert np.allclose(fold(c.HSV, 0, (0.5 + 1 / 3, 1, 1), 1.0, red), (0, 1, 0))
    assert np.allclose(fold(c.HSV, 0, (0.5, 0, 0.5), 1.0, red), (0.5, 0.5, 0.5))


def test_ramp_table_lookup():
    b = ProgramBuilder()
    at = b.table(np.linspace(0, 1, c.TABLE_SIZE)[:, None] * np.array([1.0, 0.5, 0.0]))
    got = fold(c.TABLE, c.TABLE_INTERPOLATE, 0.25, k=at, builder=b)
    assert np.allclose(got, (0.25, 0.125, 0.0))
    constant = fold(c.TABLE, 0, 0.2515, k=at, builder=b)     # no interpolation: a step
    assert np.allclose(constant, (64 / 255, 32 / 255, 0))


def test_mapping_point_rotates_then_moves():
    got = fold(c.MAPPING, 0, (1, 0, 0), (0, 0, 1), (0, 0, math.pi / 2), (2, 2, 2))
    assert np.allclose(got, (0, 2, 1))
    back = fold(c.MAPPING, 1, got, (0, 0, 1), (0, 0, math.pi / 2), (2, 2, 2))
    assert np.allclose(back, (1, 0, 0))     # TEXTURE undoes POINT


def test_checker_parity_as_cycles():
    # Cycles paints color1 where floor(x)+floor(y) is odd (z in cell 0).
    assert fold(c.CHECKER, 0, (0.5, 0.5, 0), (1, 0, 0), (0, 0, 1), 1.0)[2] == 1.0
    assert fold(c.CHECKER, 0, (1.5, 0.5, 0), (1, 0, 0), (0, 0, 1), 1.0)[0] == 1.0
    assert fold(c.CHECKER, 1, (0.25, 0.5, 0), 0, 0, 4.0)[0] == 1.0    # cells (1, 2)
    assert fold(c.CHECKER, 1, (0.25, 0.75, 0), 0, 0, 4.0)[0] == 0.0   # cells (1, 3)


def test_map_range_and_clamp_and_gamma():
    assert fold(c.MAP_RANGE, 0, 0.5, 0, 2, 10, 20, 4)[0] == pytest.approx(12.5)
    assert fold(c.MAP_RANGE, 1, 0.3, 0, 1, 0, 1, 4)[0] == pytest.approx(0.25)
    assert fold(c.MAP_RANGE, 2, 0.5, 0, 1, 0, 1, 4)[0] == pytest.approx(0.5)
    assert fold(c.CLAMP, 1, 5, 3, 1)[0] == 3
    assert np.allclose(fold(c.GAMMA, 0, (0.25, -1, 4), 0.5), (0.5, -1, 2))
    assert np.allclose(fold(c.BRIGHT, 0, (0.5, 0.5, 0.5), 0.1, 0.0), 0.6)
    assert np.allclose(fold(c.INVERT, 0, 1.0, (0.2, 0.3, 1.0)), (0.8, 0.7, 0.0))


def test_builder_folds_constants_and_keeps_the_hit_part():
    b = ProgramBuilder()
    uv = b.input(c.IN_UV)
    scale = b.op(c.MATH, c.MATH_OPS.index("MULTIPLY"), [K(2.0), K(4.0), K(0.0)])
    assert scale.is_const and scale.const[0] == 8.0
    out = b.op(c.CHECKER, 0, [uv, K((1, 1, 1)), K((0, 0, 0)), scale])
    program = b.finish(out)
    assert [row[c.OP] for row in program.code] == [c.INPUT, c.CONST, c.CONST, c.CONST,
                                                    c.CHECKER]
    assert b.finish(scale) is None


def test_malformed_program_is_a_scene_error():
    with pytest.raises(core.SceneError):
        ShaderProgram(np.zeros((1, c.ROW)), np.zeros(1), registers=1, output=3)
    with pytest.raises(ValueError, match="takes 3 operands"):
        ProgramBuilder().op(c.MATH, 0, [K(1.0)])


# -- compiled against reference ----------------------------------------------------------
def _hits(n=64, seed=3):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-2, 2, (n, 2)), rng.uniform(-3, 3, (n, 3)), rng.uniform(-1, 1, (n, 3)))


def _op_program(code, sub, count, k=0, consts=None):
    """One op whose operands all vary per hit (position, normal, uv, and mixes of them)."""
    b = ProgramBuilder()
    if consts is not None:
        k = b.table(consts)
    p, n, uv = b.input(c.IN_POSITION), b.input(c.IN_NORMAL), b.input(c.IN_UV)
    pool = [p, n, uv, b.op(c.VMATH, 0, [p, n, uv, K(1)]), b.op(c.VMATH, 1, [uv, p, n, K(1)]),
            b.op(c.VMATH, 2, [n, uv, p, K(1)])]
    return b.finish(b.op(code, sub, pool[:count], k))


CASES = ([(c.MATH, i, 3, 0) for i in range(len(c.MATH_OPS))] + [(c.MATH, 0, 3, 1)]
         + [(c.VMATH, i, 4, 0) for i in range(len(c.VMATH_OPS))]
         + [(c.MIX, i, 3, k) for i in range(len(c.BLEND_MODES)) for k in (0, 1)]
         + [(c.LERP, 0, 3, 0), (c.HSV, 0, 3, 0), (c.BRIGHT, 0, 3, 0), (c.GAMMA, 0, 2, 0),
            (c.INVERT, 0, 2, 0), (c.COMBINE, 0, 3, 0), (c.COMBINE, 0, 3, 1),
            (c.CLAMP, 0, 3, 0), (c.CLAMP, 1, 3, 0), (c.CHECKER, 0, 4, 0), (c.CHECKER, 1, 4, 0),
            (c.TO_FLOAT, 0, 1, 0), (c.TO_FLOAT, 1, 1, 0)]
         + [(c.SEPARATE, i, 1, k) for i in range(3) for k in (0, 1)]
         + [(c.MAP_RANGE, i, 6, 0) for i in range(4)]
         + [(c.MAPPING, i, 4, 0) for i in range(4)])


def _compiled(program, uv, p, n):
    from core.kernels import nodes as knodes
    rho = np.full((len(uv), 3), -7.0)
    material = np.zeros(len(uv), np.int32)
    knodes.evaluate(material, 0, uv, p, n, np.zeros((len(uv), 3)), program.code,
                    program.consts, program.registers, program.output,
                    *program.packed_images, rho)
    return rho


@pytest.mark.parametrize("code, sub, count, k", CASES)
def test_compiled_op_agrees_with_reference(code, sub, count, k):
    uv, p, n = _hits()
    program = _op_program(code, sub, count, k)
    with np.errstate(all="ignore"):
        ref = run(program, uv, p, n)
    got = _compiled(program, uv, p, n)
    finite = np.isfinite(ref)
    assert np.array_equal(finite, np.isfinite(got))
    assert np.allclose(got[finite], ref[finite], rtol=1e-9, atol=1e-9), \
        np.abs(got - ref)[finite].max()


@pytest.mark.parametrize("flags", [0, 1, 3, 5, 7])
def test_compiled_tables_agree(flags):
    uv, p, n = _hits()
    table = np.random.default_rng(1).uniform(0, 1, (c.TABLE_SIZE, 3))
    program = _op_program(c.TABLE, flags, 1, consts=table)
    assert np.allclose(_compiled(program, uv, p * 0.4, n), run(program, uv, p * 0.4, n))


def test_compiled_image_and_affine_agree():
    uv, p, n = _hits()
    b = ProgramBuilder()
    image = core.ImageTexture(pixels=np.random.default_rng(2).uniform(0, 1, (5, 7, 3)))
    moved = b.op(c.AFFINE, 0, [b.input(c.IN_POSITION)], b.table(np.arange(12) / 7.0))
    program = b.finish(b.op(c.IMAGE, 0, [moved], b.image(image)))
    assert np.allclose(_compiled(program, uv, p, n), run(program, uv, p, n))


def _checker_program(scale):
    b = ProgramBuilder()
    colour = b.op(c.CHECKER, 0, [b.input(c.IN_UV), K((0.9, 0.2, 0.1)), K((0.1, 0.3, 0.8)),
                                 K(scale)])
    return b.finish(b.op(c.HSV, 0, [K((0.6, 1.0, 1.0)), K(1.0), colour]))


def test_program_material_renders_the_same_on_both_back_ends(monkeypatch):
    from core.scene.generators import uv_sphere
    scene = core.Scene()
    mat = scene.add_material(core.Material(texture=_checker_program(4.0)))
    v, t, nrm, uvs = uv_sphere(center=(0, 0, 0), radius=1.0, segments=16, rings=8)
    scene.add_mesh(v, t, material=mat, normals=nrm, uvs=uvs)
    scene.add_light(core.PointLight(position=(2, -3, 3), power=800.0))
    scene.camera = core.Camera.look_at(eye=(0, -4, 1), target=(0, 0, 0), width=24, height=24)
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images.append(core.render(scene, core.RenderSettings(samples=1)).image)
    assert images[0][..., :3].max() > 0.05
    assert np.allclose(images[0], images[1], rtol=1e-6, atol=1e-6)


def test_colour_attribute_is_interpolated_on_both_back_ends(monkeypatch):
    """A program reading the mesh colour attribute: a quad with red, green, blue and white
    corners, seen flat-on, lit by nothing but its own albedo times a white world."""
    b = ProgramBuilder()
    program = b.finish(b.input(c.IN_ATTRIBUTE))
    scene = core.Scene()
    mat = scene.add_material(core.Material(texture=program))
    colors = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)]
    scene.add_mesh([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [(0, 1, 2), (0, 2, 3)],
                   material=mat, colors=colors)
    scene.world = core.World(color=(1.0, 1.0, 1.0))
    scene.camera = core.Camera.look_at(eye=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0),
                                       width=8, height=8, projection="orthographic",
                                       ortho_height=2.0)
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images.append(core.render(scene, core.RenderSettings(samples=1)).image[..., :3])
    assert np.allclose(images[0], images[1], atol=1e-9)
    # Corner pixels (centres at ±7/8) are mostly their corner's colour; row 0 is the top.
    img = images[0]
    assert img[0, 0].min() > 0.7                          # white corner (-1, 1)
    assert np.argmax(img[-1, -1]) == 1 and img[-1, -1, 1] > 0.7    # green (1, -1)
    assert np.argmax(img[0, -1]) == 2 and img[0, -1, 2] > 0.7      # blue (1, 1)
    # bottom-right pixel: barycentrics (1/16, 7/8, 1/16) in triangle (0, 1, 2)
    assert np.allclose(img[-1, -1], (0.0625, 0.875, 0.0625), atol=1e-6), img[-1, -1]


def test_scaled_program_multiplies_the_result():
    from core.nodes import scaled_program
    uv, p, n = _hits(8)
    program = _checker_program(2.0)
    scaled = scaled_program(program, (0.5, 0.25, 1.0))
    assert np.allclose(run(scaled, uv, p, n), run(program, uv, p, n) * (0.5, 0.25, 1.0))
    assert scaled_program(program, 1.0) is program


def test_a_program_material_cannot_be_saved_silently(tmp_path):
    scene = core.Scene()
    scene.add_material(core.Material(texture=_checker_program(2.0), name="nodes"))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=0)
    scene.camera = core.Camera.look_at(eye=(0, -3, 2), target=(0, 0, 0), width=4, height=4)
    with pytest.raises(core.SceneError, match="shader node program"):
        core.save_scene(scene, tmp_path / "scene.json")
