"""The GGX lobe that lights are seen through (core/reference/microfacet.py) and Multiscatter
GGX's energy compensation: the lobe is the one the glossy rays sample (same albedo, same
Fresnel), the stored albedo tables are what their code computes, and a white furnace keeps
its energy at any roughness with multiscatter and loses the single-scatter share without."""
import math

import numpy as np
import pytest

import core
from core.optics import fresnel_dielectric, reflect
from core.reference import ggx_albedo
from core.reference.ggx_albedo_table import ALBEDO, AVERAGE
from core.reference.glossy import sample_visible_normal, shadowing_over_masking
from core.reference.microfacet import albedo, highlight, multiscatter_scale
from core_helpers import top_down_camera

ONE_SCATTER = np.full((1, 3), -1.0)


def hemisphere(n=600):
    """Midpoint-rule directions over the upper hemisphere and their solid angles."""
    th = (np.arange(n) + 0.5) / n * (math.pi / 2)
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * (2 * math.pi)
    T, P = (a.ravel() for a in np.meshgrid(th, ph, indexing="ij"))
    wi = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    return wi, np.sin(T) * (math.pi / 2 / n) * (math.pi / n)


def lobe_albedo(roughness, cos_o, constant=1.0, layer=0.0, eta=1.5, fss=None):
    """∫ f(wo, wi) cos θi dωi of the lights' lobe, per channel."""
    wi, dw = hemisphere()
    k = len(wi)
    wo = np.tile([math.sqrt(1 - cos_o ** 2), 0.0, cos_o], (k, 1))
    ns = np.tile([0.0, 0.0, 1.0], (k, 1))
    f = highlight(ns, wi, wo, np.full(k, roughness ** 2), np.full((k, 3), constant),
                  np.full((k, 3), layer), np.full(k, eta),
                  np.full((k, 3), -1.0 if fss is None else fss), fresnel_dielectric)
    return (f * (wi[:, 2] * dw)[:, None]).sum(axis=0)


def ray_albedo(roughness, cos_o, layer, eta, n=400_000):
    """The glossy rays' mean weight F(wo·m)·G2/G1 for a Fresnel layer: what they reflect."""
    rng = np.random.default_rng(7)
    alpha = np.full(n, roughness ** 2)
    wo = np.tile([math.sqrt(1 - cos_o ** 2), 0.0, cos_o], (n, 1))
    m = sample_visible_normal(wo, np.tile([0.0, 0.0, 1.0], (n, 1)), alpha, rng.random(n),
                              rng.random(n))
    wi = reflect(-wo, m)
    g = shadowing_over_masking(wo[:, 2], wi[:, 2], alpha)
    F = fresnel_dielectric(np.clip(np.einsum("ij,ij->i", wo, m), 0, 1), np.full(n, eta))
    return float(np.where(wi[:, 2] > 0, layer * F * g, 0.0).mean())


@pytest.mark.parametrize("roughness,cos_o", [(0.2, 1.0), (0.5, 0.7), (1.0, 0.3)])
def test_the_lights_lobe_reflects_the_tabled_single_scatter_albedo(roughness, cos_o):
    expected = albedo(np.array([cos_o]), np.array([roughness ** 2]))[0]
    assert lobe_albedo(roughness, cos_o)[0] == pytest.approx(expected, abs=4e-3)


@pytest.mark.parametrize("roughness,cos_o", [(0.3, 0.9), (0.6, 0.5)])
def test_the_lights_lobe_has_the_glossy_rays_fresnel(roughness, cos_o):
    lights = lobe_albedo(roughness, cos_o, constant=0.0, layer=0.8, eta=1.5)[0]
    assert lights == pytest.approx(ray_albedo(roughness, cos_o, 0.8, 1.5), rel=0.01)


@pytest.mark.parametrize("r", [0.2, 0.5, 1.0])
def test_stored_albedo_tables_are_what_their_code_computes(r):
    i = int(round(r * (ggx_albedo.SIZE - 1)))
    r = ggx_albedo.nodes()[i]
    cols = [0, 5, 17, 31]
    mu = ggx_albedo.nodes()[cols]
    assert np.allclose(ggx_albedo.directional_albedo(mu, r), ALBEDO[i, cols], atol=1e-6)
    assert ggx_albedo.average_albedo(r) == pytest.approx(AVERAGE[i], abs=1e-6)


@pytest.mark.parametrize("roughness", [0.2, 0.5, 1.0])
def test_a_white_multiscatter_lobe_keeps_its_energy_and_single_scatter_does_not(roughness):
    for cos_o in (1.0, 0.6, 0.25):
        single = lobe_albedo(roughness, cos_o)[0]
        multi = lobe_albedo(roughness, cos_o, fss=1.0)[0]
        assert multi == pytest.approx(1.0, abs=0.02)
        assert single < multi
    if roughness == 1.0:
        assert single < 0.8          # what single scatter loses at roughness 1


def test_a_coloured_metal_gets_back_less_than_a_white_one():
    """F_ms < F_ss for F_ss < 1: light bounced between microfacets is tinted twice."""
    alpha, cos_o = np.array([0.64]), np.array([0.8])
    white = multiscatter_scale(cos_o, alpha, np.ones((1, 3)))
    gold = multiscatter_scale(cos_o, alpha, np.array([[0.9, 0.6, 0.3]]))
    assert np.all(gold < white) and np.all(gold > 1.0)
    assert np.all(multiscatter_scale(cos_o, alpha, ONE_SCATTER) == 1.0)


def furnace(roughness, multiscatter, size=8):
    """A white rough mirror plane seen straight down under a sky of radiance 1."""
    scene = core.Scene()
    mirror = scene.add_material(core.Material(diffuse=0, reflect=1, roughness=roughness,
                                              multiscatter=multiscatter))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=mirror)
    scene.world = core.World(color=(1, 1, 1))
    scene.camera = top_down_camera(pixels=size)
    return core.render(scene, core.RenderSettings(samples=4, threads=1, glossy_samples=64))


@pytest.mark.parametrize("roughness", [0.2, 0.5, 1.0])
def test_the_glossy_rays_of_a_white_multiscatter_furnace_keep_their_energy(roughness):
    multi = furnace(roughness, (1, 1, 1)).image[..., :3].mean()
    single = furnace(roughness, None).image[..., :3].mean()
    assert multi == pytest.approx(1.0, abs=0.02)
    head_on = albedo(np.array([1.0]), np.array([roughness ** 2]))[0]
    assert single == pytest.approx(head_on, abs=0.01)
    assert single < multi


def lit_metal(roughness, multiscatter=None, light=None):
    scene = core.Scene()
    metal = scene.add_material(core.Material(diffuse=0, reflect=(0.9, 0.6, 0.3),
                                             roughness=roughness, multiscatter=multiscatter))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=metal)
    scene.add_light(light or core.SunLight(direction=(0.4, 0.0, -1.0), strength=2.0))
    scene.camera = core.Camera(position=(-2.0, 0.0, 5.0), forward=(0.4, 0.0, -1.0),
                               up=(0, 0, 1), projection="orthographic", ortho_height=2.0,
                               width=8, height=8)
    return scene


def test_a_sun_on_rough_metal_is_the_lobe_times_its_irradiance():
    """Camera along the sun's mirror direction: every pixel is f(wo, wi)·E·cos θi."""
    result = core.render(lit_metal(0.5), core.RenderSettings(samples=1, threads=1))
    wi = -np.array([0.4, 0.0, -1.0]) / math.hypot(0.4, 1.0)
    wo = np.array([-0.4, 0.0, 1.0]) / math.hypot(0.4, 1.0)
    f = highlight(np.array([[0.0, 0.0, 1.0]]), wi[None], wo[None], np.array([0.25]),
                  np.array([[0.9, 0.6, 0.3]]), np.zeros((1, 3)), np.array([1.5]), ONE_SCATTER,
                  fresnel_dielectric)[0]
    expected = f * 2.0 * wi[2]
    assert np.allclose(result.image[..., :3].reshape(-1, 3), expected, rtol=1e-6)


def test_spot_point_and_area_lights_show_in_rough_metal_and_not_in_black_metal():
    for light in (core.PointLight(position=(1, 0, 2), power=200),
                  core.SpotLight(position=(1, 0, 2), direction=(0, 0, -1), power=200),
                  core.AreaLight(position=(1, 0, 2), size_x=0.5, power=200)):
        lit = core.render(lit_metal(0.4, light=light), core.RenderSettings(samples=1))
        assert lit.image[..., :3].max() > 0.05
        black = lit_metal(0.4, light=light)
        black.materials[0].reflect = np.zeros(3)
        assert core.render(black, core.RenderSettings(samples=1)).image[..., :3].max() == 0
