"""Object Info as program inputs (core/nodes codes.OBJECT_INPUTS, core/reference/
object_table.py): one material reads each instance's own Random, colour, alpha, pass
index and location, and each merged object's within a mesh; both back ends agree (the
NumPy one flattens the instances, the compiled one keeps them); 10,000 instances stay one
material."""
import numpy as np
import pytest

import core
from core.nodes import ProgramBuilder
from core.nodes import codes as c
from core.scene.object_info import object_rows
from core_helpers import ROOT  # noqa: F401  (puts the repository on sys.path)

MUL = c.MATH_OPS.index("MULTIPLY")
MULTIPLY_ADD = c.VMATH_OPS.index("MULTIPLY_ADD")


def values_program():
    """(Random, 0.1 · pass index, alpha) as a colour."""
    b = ProgramBuilder()
    index = b.op(c.MATH, MUL, [b.input(c.IN_OBJECT_INDEX), b.constant(0.1), b.constant(0)])
    out = b.op(c.COMBINE, 0, [b.input(c.IN_OBJECT_RANDOM), index, b.input(c.IN_OBJECT_ALPHA)])
    return b.finish(out, "values")


def colour_program():
    """The object colour plus 0.05 · its location."""
    b = ProgramBuilder()
    out = b.op(c.VMATH, MULTIPLY_ADD, [b.input(c.IN_OBJECT_LOCATION), b.constant(0.05),
                                       b.input(c.IN_OBJECT_COLOR), b.constant(1.0)])
    return b.finish(out, "colour")


QUAD = (np.array([[-0.4, -0.4, 0], [0.4, -0.4, 0], [0.4, 0.4, 0], [-0.4, 0.4, 0]], float),
        np.array([[0, 1, 2], [0, 2, 3]]))
INSTANCES = [  # x, y, random, colour, pass index
    (-1.5, 0.5, 0.1, (0.9, 0.2, 0.1, 0.25), 1), (-0.5, 0.5, 0.4, (0.2, 0.8, 0.3, 0.5), 2),
    (0.5, 0.5, 0.7, (0.1, 0.3, 0.9, 0.75), 3), (1.5, 0.5, 0.95, (0.6, 0.6, 0.1, 1.0), 4)]
MERGED = [(-1.0, -0.5, 0.3, (0.5, 0.1, 0.7, 0.6), 5), (1.0, -0.5, 0.6, (0.3, 0.7, 0.7, 0.9), 6)]


def object_scene(program, width=64, height=32):
    """Four instances of a quad (top row), one mesh of two merged quads (bottom row),
    lit only by a white ambient world, so that a pixel shows its albedo."""
    s = core.Scene(world=core.World(color=(1.0, 1.0, 1.0)))
    m = s.add_material(core.Material(name="by object", texture=program))
    v, t = QUAD
    s.add_mesh(v, t, m, name="quad")
    for x, y, random, colour, index in INSTANCES:
        matrix = np.eye(4)
        matrix[:3, 3] = x, y, 0.0
        s.add_instance("quad", matrix, random=random, color=colour, pass_index=index)
    verts = np.concatenate([v + (x, y, 0) for x, y, *_ in MERGED])
    tris = np.concatenate([t, t + 4])
    rows = object_rows([o[2] for o in MERGED], [o[3] for o in MERGED], [o[4] for o in MERGED],
                       [(x, y, 0) for x, y, *_ in MERGED])
    s.add_mesh(verts, tris, m, name="merged", objects=rows, triangle_objects=[0, 0, 1, 1])
    s.camera = core.Camera(position=(0, 0, 5), forward=(0, 0, -1), up=(0, 1, 0), width=width,
                           height=height, projection="orthographic", ortho_height=2.0)
    return s


def expected(which, x, y, random, colour, index):
    if which == "values":
        return np.array([random, 0.1 * index, colour[3]])
    return np.array(colour[:3]) + 0.05 * np.array([x, y, 0.0])


def pixel_of(x, y, width=64, height=32):
    """The pixel at the centre of the quad at (x, y) (rows from the top, 32 px per unit)."""
    return int((1.0 - y) * height / 2), int((x + 2.0) * width / 4)


@pytest.mark.parametrize("which", ["values", "colour"])
def test_each_object_reads_its_own_values_on_both_back_ends(which, monkeypatch):
    program = values_program() if which == "values" else colour_program()
    assert program.reads_object and not program.reads_attribute
    settings = core.RenderSettings(samples=1)
    images = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        images[backend] = core.render(object_scene(program), settings).image
    assert np.abs(images["numba"] - images["numpy"]).max() < 1e-9
    for obj in INSTANCES + MERGED:
        row, col = pixel_of(obj[0], obj[1])
        got = images["numpy"][row, col, :3]
        assert np.allclose(got, expected(which, *obj), atol=1e-6), (obj, got)


def test_ten_thousand_instances_are_one_material(monkeypatch):
    """A grid of 100 x 100 instances coloured by Random: one material, one row per
    instance in the object table, and every instance its own grey."""
    b = ProgramBuilder()
    program = b.finish(b.input(c.IN_OBJECT_RANDOM), "random")
    s = core.Scene(world=core.World(color=(1.0, 1.0, 1.0)))
    m = s.add_material(core.Material(name="random", texture=program))
    s.add_mesh(QUAD[0] * 0.02 / 0.8, QUAD[1], m, name="tile")
    k = np.arange(10_000)
    matrices = np.tile(np.eye(4), (len(k), 1, 1))
    matrices[:, 0, 3], matrices[:, 1, 3] = (k % 100) * 0.02 - 0.99, (k // 100) * 0.02 - 0.99
    randoms = (k * 0.6180339887) % 1.0
    s.add_instances("tile", matrices, random=randoms)
    s.camera = core.Camera(position=(0, 0, 5), forward=(0, 0, -1), up=(0, 1, 0), width=100,
                           height=100, projection="orthographic", ortho_height=2.0)
    monkeypatch.setenv("WHITTED_BACKEND", "numba")
    image = core.render(s, core.RenderSettings(samples=1)).image
    assert len(s.materials) == 1
    # pixel (row, col) sees instance (99 - row) * 100 + col
    rows, cols = np.mgrid[0:100, 0:100]
    want = randoms[(99 - rows) * 100 + cols]
    assert np.abs(image[..., 0] - want).max() < 1e-6
    from core.kernels.compiled import CompiledGeometry
    from core.reference.object_table import objects_of
    # the prototype's row, then one row per instance
    assert len(objects_of(CompiledGeometry(s)).values) == 1 + 10_000


def test_bad_object_rows_are_refused_naming_the_field():
    s = core.Scene()
    v, t = QUAD
    with pytest.raises(core.SceneError, match="objects must be numbers of shape"):
        s.add_mesh(v, t, objects=np.zeros((1, 4)))
    with pytest.raises(core.SceneError, match="need triangle_objects"):
        s.add_mesh(v, t, objects=np.zeros((2, 9)))
    with pytest.raises(core.SceneError, match=r"triangle_objects\[1\] = 2 is not one of"):
        s.add_mesh(v, t, objects=np.zeros((2, 9)), triangle_objects=[0, 2])
    with pytest.raises(core.SceneError, match="not finite"):
        s.add_mesh(v, t, objects=np.full((1, 9), np.nan))
    with pytest.raises(core.SceneError, match="without objects"):
        s.add_mesh(v, t, triangle_objects=[0, 0])
