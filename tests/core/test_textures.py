"""Texture access: paths stay in the scene's folder, files are decoded by content, only as
PNG, JPEG, TIFF or OpenEXR, and within the pixel limit."""
import json
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest
from PIL import Image

import core
from core.scene.image import TextureUnusable, read_image
from core_helpers import ROOT


def scene_with_texture(folder, path, **extra):
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -4, 2], "target": [0, 0, 0], "width": 8, "height": 8},
           "materials": {"wood": {"texture": {"type": "image", "path": path, **extra}}},
           "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                        "material": "wood"}]}
    folder.mkdir(parents=True, exist_ok=True)
    scene = folder / "scene.json"
    scene.write_text(json.dumps(doc))
    return scene


def png(path, size=(4, 4), colour=(200, 100, 50)):
    Image.new("RGB", size, colour).save(path, format="PNG")
    return path


def texture_pixels(scene):
    return scene.materials[0].texture.pixels


def test_a_texture_beside_the_scene_loads(tmp_path):
    (tmp_path / "sub").mkdir()
    png(tmp_path / "sub" / "wood.png")
    scene = core.load_scene(scene_with_texture(tmp_path, "sub/wood.png"))
    assert texture_pixels(scene).shape == (4, 4, 3)


@pytest.mark.parametrize("where", ["absolute", "dotdot", "symlink"])
def test_paths_leaving_the_scene_folder_are_refused(tmp_path, where):
    outside = png(tmp_path / "secret.png")
    folder = tmp_path / "scenes"
    folder.mkdir()
    path = {"absolute": str(outside), "dotdot": "../secret.png", "symlink": "link.png"}[where]
    if where == "symlink":
        (folder / "link.png").symlink_to(outside)
    scene_file = scene_with_texture(folder, path)
    with pytest.raises(core.SceneError, match=r"materials.wood.texture: path: .*"
                                              r"(absolute path|leads outside).*"
                                              r"--allow-outside-paths"):
        core.load_scene(scene_file)
    allowed = core.load_scene(scene_file, allow_outside=True)
    assert texture_pixels(allowed).shape == (4, 4, 3)


def test_outside_paths_are_refused_whether_or_not_the_file_exists(tmp_path):
    folder = tmp_path / "scenes"
    messages = []
    for name in ("../secret.png", "../does-not-exist.png"):
        with pytest.raises(core.SceneError) as err:
            core.load_scene(scene_with_texture(folder, name))
        messages.append(str(err.value).replace(name, "X"))
    assert messages[0] == messages[1]


def test_missing_and_non_image_files_read_alike(tmp_path):
    """A scene cannot probe which files exist: absent, a folder, text, an EPS named .png."""
    (tmp_path / "notes.png").write_text("just text")
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "fake.png").write_bytes(b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 1 1\n")
    messages = set()
    for name in ("gone.png", "notes.png", "folder.png", "fake.png"):
        with pytest.warns(core.SceneWarning) as caught:
            scene = core.load_scene(scene_with_texture(tmp_path, name))
        assert np.array_equal(scene.materials[0].texture.color1, (1, 0, 1))   # magenta
        messages.add(str(caught[0].message).replace(str(tmp_path / name), "X"))
    assert len(messages) == 1, messages
    assert "cannot be used (missing, unreadable, or not a PNG, JPEG, TIFF" in messages.pop()


def test_decoding_is_by_content_and_loads_no_other_pillow_plugin(tmp_path):
    """A JPEG decodes as JPEG, and only when its name says so; an EPS named .png never
    reaches Ghostscript."""
    Image.new("RGB", (4, 4), (10, 20, 30)).save(tmp_path / "photo.jpg", format="JPEG")
    assert read_image(tmp_path / "photo.jpg").shape == (4, 4, 3)
    Image.new("RGB", (4, 4), (10, 20, 30)).save(tmp_path / "photo.png", format="JPEG")
    with pytest.raises(core.SceneError, match=r"photo.png': the file holds a JPEG image but "
                                              r"its name ends in '.png'; rename it"):
        read_image(tmp_path / "photo.png")
    (tmp_path / "fake.png").write_bytes(b"%!PS-Adobe-3.0 EPSF-3.0\n")
    code = ("import sys; from core.scene.image import read_image\n"
            f"try: read_image({str(tmp_path / 'fake.png')!r})\nexcept Exception: pass\n"
            f"read_image({str(tmp_path / 'photo.jpg')!r})\n"
            "print(sorted(m for m in sys.modules if m.endswith('ImagePlugin')))")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=60)
    plugins = set(eval(run.stdout))
    assert "PIL.EpsImagePlugin" not in plugins
    assert plugins <= {f"PIL.{n}ImagePlugin" for n in ("Bmp", "Gif", "Jpeg", "Ppm", "Png",
                                                        "Tiff")}


def test_tiff_and_openexr_decode(tmp_path):
    Image.new("RGB", (3, 2), (255, 0, 0)).save(tmp_path / "t.tif", format="TIFF")
    assert np.allclose(read_image(tmp_path / "t.tif")[0, 0], (1, 0, 0))
    import OpenEXR
    pixels = np.random.default_rng(1).random((5, 4, 3)).astype(np.float32) * 4
    OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                 {"RGB": pixels}).write(str(tmp_path / "t.exr"))
    assert np.array_equal(read_image(tmp_path / "t.exr"), pixels)     # linear, as stored


def png_header_only(path, width, height):
    """A PNG that claims width × height pixels in 60 bytes (no image data to speak of)."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))
    return path


@pytest.mark.parametrize("side", [9000, 32768])
def test_the_pixel_limit_is_a_clear_error(tmp_path, side):
    png_header_only(tmp_path / "huge.png", side, side)
    with pytest.raises(core.SceneError, match=r"huge.png.: .*more .*than the limit of "
                                              r"67,108,864; scale it down"):
        core.load_scene(scene_with_texture(tmp_path, "huge.png"))


def test_an_exr_with_infinite_pixels_is_an_error(tmp_path):
    import OpenEXR
    pixels = np.ones((2, 2, 3), np.float32)
    pixels[1, 1, 0] = np.inf
    OpenEXR.File({"type": OpenEXR.scanlineimage}, {"RGB": pixels}).write(str(tmp_path / "i.exr"))
    with pytest.raises(core.SceneError, match="pixels must be finite"):
        core.load_scene(scene_with_texture(tmp_path, "i.exr"))


def test_unusable_is_one_error_type():
    assert issubclass(TextureUnusable, core.SceneError)


def test_saved_texture_paths_are_relative_so_the_saved_scene_loads_again(tmp_path):
    png(tmp_path / "wood.png")
    scene = core.load_scene(scene_with_texture(tmp_path, "wood.png"))
    saved = core.save_scene(scene, tmp_path / "copy.json")
    doc = json.loads(saved.read_text())
    assert doc["materials"]["wood"]["texture"]["path"] == "wood.png"
    assert np.array_equal(texture_pixels(core.load_scene(saved)), texture_pixels(scene))
