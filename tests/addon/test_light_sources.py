"""Emission that lights, and lights seen in mirrors: Whitted against Cycles in the Whitted
domain (tests/support/cycles_domain.py), and what the exporter hands over and reports."""
import pytest

from blender_helpers import (add_camera, add_light, add_plane, assert_agrees_with_cycles, bpy,
                             node_material, to_display)


def agrees(sc, tmp_path, name, **kwargs):
    """assert_agrees_with_cycles, printing the measured figures (pytest -s shows them)."""
    ours, theirs = assert_agrees_with_cycles(sc, tmp_path, **kwargs)
    off = (abs(to_display(ours) - to_display(theirs)).max(axis=2) > 0.016).mean()
    print(f"\n{name}: mean Whitted {ours[..., :3].mean():.5f}, Cycles "
          f"{theirs[..., :3].mean():.5f}, pixels off > 0.016: {off:.2%}")
    return ours, theirs


def exported(whitted):
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


def emitter_over_floor(sc, emitter, flip=False):
    """A 1 m emissive square 1 m over a diffuse floor, seen from under the emitter (the
    orthographic camera at 0.9 m looks down), so that the picture is the floor's light."""
    add_plane(4.0, material=node_material("grey", Color=(0.8, 0.8, 0.8, 1.0)))
    glow = add_plane(1.0, (0.3, 0, 1.0), material=emitter)
    if flip:
        glow.rotation_euler = (3.14159265, 0, 0)
    add_camera(sc, (0, 0, 0.9), (0, 0, 0), ortho_scale=3.0)


@pytest.mark.parametrize("flip", [False, True])
def test_an_emission_plane_lights_a_diffuse_plane_as_in_cycles(scene, tmp_path, flip):
    emitter_over_floor(scene, node_material("glow", "ShaderNodeEmission", Strength=5.0,
                                            Color=(1.0, 0.9, 0.7, 1.0)), flip)
    scene.whitted.area_samples = 64
    agrees(scene, tmp_path, f"emission plane (flipped {flip})", cycles_samples=1024)


def test_principled_emission_lights_as_in_cycles(scene, tmp_path):
    mat = node_material("lamp", "ShaderNodeBsdfPrincipled", **{
        "Base Color": (0, 0, 0, 1), "Emission Color": (0.6, 0.8, 1.0, 1),
        "Emission Strength": 8.0, "Specular IOR Level": 0.0, "Roughness": 1.0})
    emitter_over_floor(scene, mat)
    scene.whitted.area_samples = 64
    agrees(scene, tmp_path, "Principled emission", cycles_samples=1024)


def mirror_under_area_light(sc, **visibility):
    mirror = node_material("mirror", "ShaderNodeBsdfGlossy", Color=(1, 1, 1, 1), Roughness=0.0)
    add_plane(4.0, material=mirror)
    add_plane(4.0, (0, 0, -0.01), material=node_material("floor", Color=(0.5, 0.5, 0.5, 1)))
    light = add_light(sc, "AREA", (0.2, 0.1, 1.5), 150.0, shape="RECTANGLE", size=1.2,
                      size_y=0.6)
    for key, value in visibility.items():
        setattr(light, key, value)
    add_camera(sc, (0, 0, 5), (0, 0, 0), ortho_scale=3.0)
    return light


def test_a_mirror_shows_the_area_light_as_cycles_does(scene, tmp_path):
    mirror_under_area_light(scene)
    ours, _ = agrees(scene, tmp_path, "area light in a mirror", cycles_samples=256)
    assert ours[..., 0].max() == pytest.approx(150.0 / (3.14159265 * 0.72), rel=1e-3)


def test_the_exporter_hands_over_ray_visibility(scene, whitted):
    light = mirror_under_area_light(scene, visible_camera=True, visible_glossy=False)
    (area,) = exported(whitted).scene.lights
    assert area.visible_camera and not area.visible_glossy and area.visible_transmission
    assert light.visible_transmission


def test_a_scene_without_lights_or_emission_says_so(scene, whitted):
    add_plane(4.0, material=node_material("grey", Color=(0.8, 0.8, 0.8, 1.0)))
    add_camera(scene, (0, 0, 5), (0, 0, 0), ortho_scale=4.0)
    warnings = exported(whitted).warnings
    assert any("no lights and no emissive meshes" in w for w in warnings), warnings
