"""What clear objects cast (RenderSettings.transmissive_shadows): nothing of the light
("opaque", Whitted 1980), or their transmission colour times 1 − Fresnel at each crossing
("filtered", POV-Ray), with index-matched interfaces reflecting nothing."""
import numpy as np
import pytest

import core
from core.scene.generators import box
from core_helpers import top_down_camera

FLOOR_ALBEDO = 0.5
SUN = 3.0


def slab_scene(transmit=(0.9, 0.6, 0.3), ior=1.5, inner=None):
    """A glass slab above the middle of a floor, a sun straight down, seen from above."""
    scene = core.Scene()
    floor = scene.add_material(core.Material(diffuse=FLOOR_ALBEDO))
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=floor)
    glass = scene.add_material(core.Material(diffuse=0, transmit=transmit, ior=ior))
    vertices, triangles = box(center=(0, 0, 1), size=(2, 2, 0.5))[:2]
    scene.add_mesh(vertices, triangles, material=glass)
    if inner is not None:   # a second slab inside the first, of a glass of the same IOR
        other = scene.add_material(core.Material(diffuse=0, transmit=transmit, ior=ior))
        vertices, triangles = box(center=(0, 0, 1), size=(1.9, 1.9, inner))[:2]
        scene.add_mesh(vertices, triangles, material=other)
    scene.add_light(core.SunLight(direction=(0, 0, -1), strength=SUN))
    # Between the floor and the slab, looking down: only the shadow is in view.
    scene.camera = top_down_camera(size=0.4, pixels=8, height=0.5, center=(0.0, 0.0))
    return scene


def floor_under_slab(mode, **slab):
    scene = slab_scene(**slab)
    result = core.render(scene, core.RenderSettings(samples=1, threads=1,
                                                    transmissive_shadows=mode))
    return result.image[..., :3].reshape(-1, 3).mean(axis=0), result


def test_opaque_glass_casts_a_black_shadow():
    rgb, _ = floor_under_slab("opaque")
    assert np.all(rgb == 0.0)


def test_filtered_shadow_is_the_colour_times_fresnel_at_each_crossing():
    rgb, result = floor_under_slab("filtered")
    unshadowed = FLOOR_ALBEDO / np.pi * SUN
    transmit = np.array([0.9, 0.6, 0.3])
    F = 0.04       # ((1.5 − 1) / (1.5 + 1))² at normal incidence, in and out
    assert rgb == pytest.approx(unshadowed * (transmit * (1 - F)) ** 2, rel=1e-6)
    assert result.stats["plan"]["transparent_shadows"]


def test_an_index_matched_inner_interface_reflects_nothing_of_the_shadow():
    one, _ = floor_under_slab("filtered")
    nested, _ = floor_under_slab("filtered", transmit=(1, 1, 1), inner=0.3)
    single, _ = floor_under_slab("filtered", transmit=(1, 1, 1))
    assert nested == pytest.approx(single, rel=1e-9)     # 4 crossings, Fresnel at 2
    assert one[0] < single[0]


def test_an_unknown_shadow_mode_is_a_clear_error():
    with pytest.raises(core.SettingsError, match="transmissive_shadows must be one of"):
        core.render(slab_scene(), core.RenderSettings(transmissive_shadows="glassy"))
