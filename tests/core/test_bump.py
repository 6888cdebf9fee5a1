"""Normal Map and Bump (core/reference/bump.py, core/kernels/bump.py): known answers of the perturbed
normal, the same images on both back ends, and materials without one untouched."""
import math

import numpy as np
import pytest

import core
from core.reference.bump import bump_normals, normal_map_normals
from core.scene.perturbation import Bump, NormalMap
from core.nodes import ProgramBuilder
from core.nodes import codes as c

UP = np.array([[0.0, 0.0, 1.0]])
DPDU, DPDV = np.array([[2.0, 0.0, 0.0]]), np.array([[0.0, 3.0, 0.0]])


def tilted_colour(angle):
    """The tangent-space colour of a normal tilted by `angle` towards +T."""
    return (0.5 + 0.5 * math.sin(angle), 0.5, 0.5 + 0.5 * math.cos(angle))


def test_flat_normal_map_colour_leaves_the_normal_unchanged():
    n = normal_map_normals(np.array([[0.5, 0.5, 1.0]]), 1.0, UP, UP, DPDU, DPDV, np.ones(1))
    assert np.allclose(n, UP, atol=1e-15)


@pytest.mark.parametrize("angle", [0.2, 0.6, 1.0])
def test_a_tilted_colour_tilts_the_normal_by_its_angle_towards_the_tangent(angle):
    n = normal_map_normals(np.array([tilted_colour(angle)]), 1.0, UP, UP, DPDU, DPDV,
                           np.ones(1))[0]
    assert math.acos(n[2]) == pytest.approx(angle, abs=1e-12)
    assert n[0] > 0 and abs(n[1]) < 1e-12                # towards dp/du, not dp/dv
    green = normal_map_normals(np.array([[0.5, 0.5 + 0.5 * math.sin(angle),
                                          0.5 + 0.5 * math.cos(angle)]]), 1.0, UP, UP,
                               DPDU, -DPDV, np.ones(1))[0]
    assert green[1] < 0 and math.acos(green[2]) == pytest.approx(angle, abs=1e-12)


def test_strength_zero_keeps_and_a_normal_facing_away_is_bent_back():
    colour = np.array([tilted_colour(1.2)])
    assert np.allclose(normal_map_normals(colour, 0.0, UP, UP, DPDU, DPDV, np.ones(1)), UP)
    grazing = np.array([[-math.sin(1.3), 0.0, math.cos(1.3)]])     # a viewer at 75° from -x
    n = normal_map_normals(colour, 1.0, UP, grazing, DPDU, DPDV, np.ones(1))[0]
    assert np.all(np.isfinite(n)) and np.dot(n, grazing[0]) >= 1e-3 - 1e-12


def ramp_program(slope):
    """height = slope · u"""
    b = ProgramBuilder()
    u = b.op(c.SEPARATE, 0, [b.input(c.IN_UV)])
    return b.finish(b.op(c.MATH, c.MATH_OPS.index("MULTIPLY"), [u, b.constant(slope),
                                                                  b.constant(0.0)]))


@pytest.mark.parametrize("slope, distance, invert", [(0.5, 1.0, False), (2.0, 0.3, True)])
def test_bump_of_a_linear_ramp_gives_the_analytic_tilt(slope, distance, invert):
    """h = a·u on a plane where p = (2u, 3v, 0): the height rises a/2 per unit of x, so the
    normal tilts by atan(distance·a/2) away from +x (towards it when inverted)."""
    bump = Bump(ramp_program(slope), distance=distance, invert=invert)
    step = 1e-5
    uv = np.array([[0.3, 0.4]])
    h = [bump.height.lookup_hits(uv + d, np.zeros((1, 3)), UP)[0, 0]
         for d in ([0, 0], [step, 0], [0, step])]
    n = bump_normals(np.array([h]), step, bump, UP, UP, DPDU, DPDV)[0]
    tilt = math.atan(distance * slope / 2)
    assert math.acos(n[2]) == pytest.approx(tilt, abs=1e-9)
    assert (n[0] > 0) == invert and abs(n[1]) < 1e-12


def plane_scene(normal=None, material_kwargs=None):
    """A UV-mapped quad (uv = (x+1, y+1)/2) under a sun from straight above, seen from
    above through an orthographic camera filling the frame."""
    scene = core.Scene()
    mat = scene.add_material(core.Material(diffuse=(0.8, 0.8, 0.8), normal=normal,
                                           **(material_kwargs or {})))
    scene.add_mesh([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [(0, 1, 2), (0, 2, 3)],
                   material=mat, uvs=[(0, 0), (1, 0), (1, 1), (0, 1)])
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=3.0))
    scene.camera = core.Camera.look_at(eye=(0.3, 0.2, 3), target=(0.3, 0.2, 0), up=(0, 1, 0),
                                       width=8, height=8, projection="orthographic",
                                       ortho_height=1.0)
    return scene


def render_both(scene, monkeypatch):
    images = []
    for backend in ("numpy", "numba"):
        monkeypatch.setenv("WHITTED_BACKEND", backend)
        result = core.render(scene, core.RenderSettings(samples=1))
        assert result.stats["backend"] == backend
        images.append(result.image[..., :3])
    return images


def test_a_constant_tilted_normal_map_dims_a_sunlit_plane_by_the_cosine(monkeypatch):
    flat = render_both(plane_scene(), monkeypatch)[0]
    angle = 0.7
    tilted, compiled = render_both(plane_scene(NormalMap(tilted_colour(angle))), monkeypatch)
    assert np.allclose(tilted, compiled, rtol=1e-9, atol=1e-12)
    assert tilted.mean() == pytest.approx(flat.mean() * math.cos(angle), rel=1e-6)   # float32 film
    same = render_both(plane_scene(NormalMap((0.5, 0.5, 1.0))), monkeypatch)[0]
    assert np.array_equal(same, flat)


def test_the_back_of_a_normal_mapped_plane_is_tilted_by_the_same_angle(monkeypatch):
    """Seen and lit from below, the map's tilt applies to the flipped normal (its tangent
    part mirrored): the plane dims by cos θ there too, on both back ends."""
    def from_below(normal):
        scene = plane_scene(normal)
        scene.lights[0] = core.SunLight(direction=(0, 0, 1), strength=3.0)
        scene.camera = core.Camera.look_at(eye=(0.3, 0.2, -3), target=(0.3, 0.2, 0),
                                           up=(0, 1, 0), width=8, height=8,
                                           projection="orthographic", ortho_height=1.0)
        return scene
    flat = render_both(from_below(None), monkeypatch)[0]
    angle = 0.5
    tilted, compiled = render_both(from_below(NormalMap(tilted_colour(angle))), monkeypatch)
    assert flat.mean() > 0.1
    assert np.allclose(tilted, compiled, rtol=1e-9, atol=1e-12)
    assert tilted.mean() == pytest.approx(flat.mean() * math.cos(angle), rel=1e-6)


def _image_program():
    """A 4×4 normal-map image of random tilts, read at the hit's UV."""
    rng = np.random.default_rng(4)
    pixels = np.clip(rng.normal([0.5, 0.5, 0.9], 0.15, (4, 4, 3)), 0, 1)
    b = ProgramBuilder()
    k = b.image(core.ImageTexture(pixels, colorspace="Non-Color"))
    return b.finish(b.op(c.IMAGE, 0, [b.input(c.IN_UV)], k))


def _checker_height():
    b = ProgramBuilder()
    smooth = b.op(c.MATH, c.MATH_OPS.index("SINE"),
                  [b.op(c.VMATH, c.VMATH_OPS.index("DOT_PRODUCT"),
                        [b.input(c.IN_UV), b.constant((9.0, 5.0, 0.0)), b.constant(0.0),
                         b.constant(1.0)]), b.constant(0.0), b.constant(0.0)])
    return b.finish(smooth)


@pytest.mark.parametrize("which", ["image normal map", "bump", "shiny bump"])
def test_perturbed_renders_agree_on_both_back_ends(which, monkeypatch):
    normal = (NormalMap(_image_program(), strength=0.8) if which == "image normal map"
              else Bump(_checker_height(), strength=0.9, distance=0.2))
    extra = {"specular": (0.5, 0.5, 0.5), "shininess": 20.0} if which == "shiny bump" else {}
    scene = plane_scene(normal, extra)
    scene.lights[0] = core.SunLight(direction=(0.3, 0.2, -1), strength=3.0)
    a, b = render_both(scene, monkeypatch)
    flat = render_both(plane_scene(None, extra), monkeypatch)[0]
    assert np.all(np.isfinite(a)) and not np.allclose(a, flat)     # it does something
    assert np.allclose(a, b, rtol=1e-9, atol=1e-12)


def test_bad_perturbations_are_clear_errors():
    with pytest.raises(core.SceneError, match="normal must be a NormalMap or Bump"):
        core.Material(normal="bumpy")
    with pytest.raises(core.SceneError, match="Bump.height"):
        Bump(height=0.5)
    with pytest.raises(core.SceneError, match="NormalMap.strength"):
        NormalMap(strength=float("nan"))


def test_saving_a_perturbed_material_is_a_clear_error(tmp_path):
    with pytest.raises(core.SceneError, match="normal map or bump cannot be saved"):
        core.save_scene(plane_scene(NormalMap(tilted_colour(0.3))), tmp_path / "s.json")
