"""Bad input raises an error that names what is wrong and where; nothing crashes."""
import json
import math

import numpy as np
import pytest

import core

TRI = np.array([[0, 1, 2]])
VERTS = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_non_finite_vertex_names_mesh_and_row():
    scene = core.Scene()
    bad = VERTS.copy()
    bad[2, 1] = np.nan
    with pytest.raises(core.SceneError, match=r"mesh 0 \('wing'\): vertices\[2\] is not finite"):
        scene.add_mesh(bad, TRI, name="wing")


def test_triangle_index_out_of_range():
    scene = core.Scene()
    with pytest.raises(core.SceneError, match=r"triangles\[1\] = \[0, 1, 3\].*0\.\.2"):
        scene.add_mesh(VERTS, np.array([[0, 1, 2], [0, 1, 3]]))


def test_negative_radius():
    with pytest.raises(core.SceneError, match=r"sphere 0: radius: must be > 0, got -1"):
        core.Scene().add_sphere((0, 0, 0), -1.0)


@pytest.mark.parametrize("ior", [0.0, -1.5])
def test_ior_not_positive(ior):
    with pytest.raises(core.SceneError, match=r"material 'lens': ior: must be > 0"):
        core.Material(name="lens", ior=ior)


def test_zero_resolution():
    with pytest.raises(core.SceneError, match=r"camera: width: must be >= 1, got 0"):
        core.Camera.look_at((0, -5, 0), (0, 0, 0), width=0, height=10)


def test_no_camera():
    scene = core.Scene()
    scene.add_sphere((0, 0, 0), 1.0)
    with pytest.raises(core.SceneError, match="scene has no camera"):
        core.render(scene)


def test_unknown_key_in_scene_file(tmp_path):
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -5, 0], "target": [0, 0, 0]},
           "objects": [{"type": "sphere", "center": [0, 0, 0], "radious": 1}]}
    path = tmp_path / "typo.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError) as err:
        core.load_scene(path)
    assert str(err.value).splitlines() == [
        "typo.json: 2 errors:",
        "  objects[0] (sphere): unknown key 'radious'; expected one of center, material, name, "
        "pass_index, radius, type",
        "  objects[0] (sphere): missing key 'radius'"]


def test_undefined_material_in_scene_file(tmp_path):
    doc = {"format": "whitted-scene", "version": 1, "camera": {"eye": [0, -5, 0]},
           "materials": {"red": {"diffuse": [1, 0, 0]}},
           "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                        "material": "blue"}]}
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError, match=r"objects\[0\] \(plane\): material 'blue' is not "
                                              r"defined; defined: red"):
        core.load_scene(path)


def test_wrong_version_and_broken_json(tmp_path):
    path = tmp_path / "v.json"
    path.write_text(json.dumps({"format": "whitted-scene", "version": 99, "camera": {}}))
    with pytest.raises(core.SceneError, match="version 99 is not supported"):
        core.load_scene(path)
    path.write_text("{ not json")
    with pytest.raises(core.SceneError, match=r"not valid JSON \(line 1"):
        core.load_scene(path)


@pytest.mark.parametrize("kwargs, message", [
    (dict(samples=0), r"samples must be a whole number >= 1"),
    (dict(max_depth=-1), r"max_depth must be a whole number >= 0"),
    (dict(cutoff=1.5), r"cutoff must be in \[0, 1\)"),
    (dict(fresnel="magic"), r"fresnel must be one of"),
])
def test_bad_settings(kwargs, message):
    with pytest.raises(core.SettingsError, match=message):
        core.render(core.Scene(), core.RenderSettings(**kwargs))


def test_other_bad_values():
    with pytest.raises(core.SceneError, match=r"plane 0: normal: must be a non-zero direction"):
        core.Scene().add_plane((0, 0, 0), (0, 0, 0))
    with pytest.raises(core.SceneError, match=r"PointLight 'key': power: must be >= 0"):
        core.PointLight(power=-5, name="key")
    with pytest.raises(core.SceneError, match=r"camera: up .* is parallel to the view"):
        core.Camera.look_at((0, 0, 5), (0, 0, 0), up=(0, 0, 1))
    with pytest.raises(core.SceneError, match=r"material 'x': diffuse\[0\]: must be finite"):
        core.Material(name="x", diffuse=(math.inf, 0, 0))
    with pytest.raises(core.SceneError, match=r"mesh 0: material 3 is not one of the 0"):
        core.Scene().add_mesh(VERTS, TRI, material=3)
    with pytest.raises(core.SceneError, match=r"mesh 0: normals has 2 rows, vertices 3"):
        core.Scene().add_mesh(VERTS, TRI, normals=np.ones((2, 3)))


def test_empty_mesh_is_refused_by_name():
    with pytest.raises(core.SceneError, match=r"mesh 0 \('lid'\): has no triangles"):
        core.Scene().add_mesh(VERTS, np.zeros((0, 3), int), name="lid")


def test_zero_radius_sphere():
    with pytest.raises(core.SceneError, match=r"sphere 0 \('dot'\): radius: must be > 0"):
        core.Scene().add_sphere((0, 0, 0), 0.0, name="dot")


def test_negative_colour_names_the_field():
    with pytest.raises(core.SceneError,
                       match=r"material 'paint': diffuse\[1\]: must be >= 0, got -0.1"):
        core.Material(name="paint", diffuse=(0.5, -0.1, 0.2))
    with pytest.raises(core.SceneError, match=r"SunLight 'sun': color"):
        core.SunLight(color=(1, -1, 1), name="sun")


def test_nan_in_a_light_names_the_light_and_field():
    with pytest.raises(core.SceneError, match=r"PointLight 'lamp': position\[1\]: must be finite"):
        core.PointLight(position=(0, math.nan, 1), name="lamp")
    with pytest.raises(core.SceneError, match=r"SpotLight 'cone': spot_size"):
        core.SpotLight(spot_size=math.nan, name="cone")


@pytest.mark.parametrize("fov", [0.0, -10.0, 180.0, 250.0])
def test_field_of_view_out_of_range(fov):
    with pytest.raises(core.SceneError, match=r"camera: fov_y"):
        core.Camera(fov_y=fov)


def test_missing_texture_file_falls_back_with_a_warning(tmp_path):
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -4, 2], "target": [0, 0, 0], "width": 8, "height": 8},
           "materials": {"wood": {"texture": {"type": "image", "path": "gone.png"}}},
           "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                        "material": "wood"}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(doc))
    with pytest.warns(core.SceneWarning, match=r"materials.wood.texture: image file .*gone.png"):
        scene = core.load_scene(path)
    image = core.render(scene, core.RenderSettings(samples=1)).image
    assert np.all(np.isfinite(image))


def test_mesh_too_large_for_32_bit_indices():
    # A view of one row repeated: 2^31 vertices without the 48 GB.
    huge = np.broadcast_to(np.zeros(3), (2**31, 3))
    with pytest.raises(core.SceneError, match=r"mesh 0 \('city'\): 2,147,483,648 vertices.*32-bit"):
        core.Scene().add_mesh(huge, TRI, name="city")


def test_cancel_midway_returns_the_part_done():
    scene = core.load_scene(core_scene_path("three_spheres.json"))
    scene.camera = scene.camera.with_resolution(64, 48)
    chunks = {"n": 0}

    def on_chunk(first, rgba, rays):
        chunks["n"] += 1

    # Three chunks, then Esc (cancel is polled while the geometry is built too, so the
    # chunks are counted where they land, not by polls).
    result = core.render(scene, core.RenderSettings(samples=1, chunk_size=256, threads=1),
                         cancel=lambda: chunks["n"] >= 3, on_chunk=on_chunk)
    assert result.stats["cancelled"] is True
    done = result.image[..., 3].reshape(-1)
    assert done[:3 * 256].max() == 1.0 and np.all(result.image.reshape(-1, 4)[3 * 256:] == 0)
    assert np.all(np.isfinite(result.image))


def core_scene_path(name):
    from core_helpers import ROOT
    return ROOT / "scenes" / name


def test_the_deepest_allowed_depth_renders_without_recursion_error():
    """max_depth is capped at 256 because the integrator recurses once per bounce: between
    two perfect mirrors every ray goes all the way, on worker threads too."""
    scene = core.Scene()
    mirror = core.Material(diffuse=0, reflect=1, emission=0.001)
    scene.add_plane((0, 0, -1), (0, 0, 1), mirror)
    scene.add_plane((0, 0, 1), (0, 0, -1), mirror)
    scene.camera = core.Camera(position=(0, 0, 0), forward=(0, 0.05, 1), up=(0, 1, 0),
                               width=2, height=2)
    result = core.render(scene, core.RenderSettings(samples=1, max_depth=256, cutoff=0.0,
                                                    threads=2, chunk_size=2))
    # the 4 pixels' and the one-sample error probes' (core/integrator/error_probes.py)
    samples = 4 + result.stats["error_probes"]["samples"]
    assert result.stats["rays"]["reflection"] == samples * 256
    with pytest.raises(core.SettingsError, match=r"max_depth must be .* <= 256, got 257"):
        core.render(scene, core.RenderSettings(max_depth=257))
