"""Scene files: bundled scenes load, a save/load round trip renders the same image."""
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import core
from core_helpers import ROOT


def test_bundled_scenes_load(root):
    names = {p.stem for p in (root / "scenes").glob("*.json")}
    assert {"three_spheres", "glass_stack", "terrain"} <= names
    spheres = core.load_scene(root / "scenes" / "three_spheres.json")
    assert len(spheres.spheres) == 3 and len(spheres.lights) == 2
    by_sphere = {s.name: spheres.materials[s.material] for s in spheres.spheres}
    assert by_sphere["mirror"].reflect.min() > 0 and not by_sphere["mirror"].transmit.any()
    assert by_sphere["glass"].transmit.min() > 0
    assert not by_sphere["diffuse"].is_specular
    assert spheres.materials[spheres.planes[0].material].texture is not None


def test_terrain_is_generated_with_a_million_triangles(root):
    scene = core.load_scene(root / "scenes" / "terrain.json")
    assert scene.triangle_count >= 1_000_000
    assert (root / "scenes" / "terrain.json").stat().st_size < 10_000


def test_round_trip_renders_identically(tmp_path, root):
    scene = core.load_scene(root / "scenes" / "glass_stack.json")
    scene.camera = scene.camera.with_resolution(40, 24)
    path = core.save_scene(scene, tmp_path / "copy.json")
    again = core.load_scene(path)
    settings = core.RenderSettings(samples=1, max_depth=4)
    assert np.array_equal(core.render(scene, settings).image, core.render(again, settings).image)
    assert path.stat().st_size < 20_000        # generated meshes are saved as generators


def test_round_trip_of_explicit_mesh_with_per_triangle_materials(tmp_path):
    scene = core.Scene()
    a = scene.add_material(core.Material(name="a", emission=(1, 0, 0)))
    b = scene.add_material(core.Material(name="b", emission=(0, 1, 0)))
    verts = np.array([[-1.0, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
    scene.add_mesh(verts, np.array([[0, 1, 2], [0, 2, 3]]), np.array([a, b]),
                   uvs=np.zeros((4, 2)), name="quad")
    scene.add_light(core.SpotLight(position=(0, 0, 3), spot_size=0.5, name="s"))
    scene.camera = core.Camera.look_at((0, 0, 4), (0, 0, 0), up=(0, 1, 0), width=8, height=8)
    again = core.load_scene(core.save_scene(scene, tmp_path / "q.json"))
    assert np.array_equal(again.meshes[0].materials, [0, 1])
    assert again.lights[0].spot_size == pytest.approx(0.5)


def test_cli_writes_srgb_png_and_linear_npy(tmp_path, root):
    png, npy = tmp_path / "o.png", tmp_path / "o.npy"
    run = subprocess.run([sys.executable, "-m", "core", "render",
                          str(root / "scenes" / "three_spheres.json"), "-o", str(png),
                          "--linear", str(npy), "--width", "32", "--height", "18",
                          "--samples", "1", "--max-depth", "2", "--threads", "1"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    # 576 pixels at one sample, and the error pass's probes: two more samples on one pixel
    # of each 2x2 block (core/integrator/error_probes.py), 288
    assert "100.0%" in run.stderr and "rays: camera 864" in run.stderr
    linear = np.load(npy)
    assert linear.shape == (18, 32, 4)
    rgb = np.asarray(Image.open(png))
    assert rgb.shape == (18, 32, 3)
    from core.scene.image import linear_to_srgb
    expected = np.round(linear_to_srgb(linear[..., :3]) * 255)
    assert np.array_equal(rgb, expected.astype(np.uint8))


def test_cli_reports_bad_scene_without_traceback(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "whitted-scene", "version": 1, "camera": {"fov": 3}}')
    run = subprocess.run([sys.executable, "-m", "core", "render", str(bad), "-o",
                          str(tmp_path / "x.png")], cwd=ROOT, capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 2
    assert "error: bad.json: camera: unknown key 'fov'" in run.stderr
    assert "Traceback" not in run.stderr


def test_cli_rejects_zero_width(tmp_path, root):
    run = subprocess.run([sys.executable, "-m", "core", "render",
                          str(root / "scenes" / "three_spheres.json"), "-o",
                          str(tmp_path / "x.png"), "--width", "0"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert "error: camera: width: must be >= 1, got 0" in run.stderr


def test_fractional_material_indices_are_an_error(tmp_path):
    import json
    doc = {"format": "whitted-scene", "version": 1, "camera": {"eye": [0, -5, 0]},
           "materials": {"a": {}},
           "objects": [{"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                        "triangles": [[0, 1, 2]], "materials": ["a"],
                        "material_indices": [0.5]}]}
    path = tmp_path / "m.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(core.SceneError, match=r"objects\[0\] \(mesh\).material_indices\[0\]: "
                                              r"0.5 is not of type 'integer'"):
        core.load_scene(path)


def test_cli_adaptive_flags_reach_the_renderer(tmp_path, capsys):
    from core.__main__ import main
    from core_helpers import ROOT
    out = tmp_path / "a.png"
    code = main(["render", str(ROOT / "scenes" / "three_spheres.json"), "-o", str(out),
                 "--width", "32", "--height", "18", "--samples", "1", "--adaptive", "0.05",
                 "--max-samples", "8", "--quiet"])
    assert code == 0 and out.exists()
    assert main(["render", str(ROOT / "scenes" / "three_spheres.json"), "-o", str(out),
                 "--samples", "4", "--adaptive", "0.05", "--max-samples", "4"]) == 2
    assert "max_samples" in capsys.readouterr().err
