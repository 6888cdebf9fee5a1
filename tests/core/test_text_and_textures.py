"""Issue 23, round two, text and textures: 16-bit and float images decode to their values,
negative and non-finite texels are handled, a texture's name must agree with its content;
scene files refuse repeated keys, numbers as text and digits that are not 0-9, and every
name a message prints is escaped; nested dielectrics deeper than the media stack warn.

The test images are written here, byte by byte where Pillow cannot write them (16-bit
RGB PNG with each of PNG's row filters, 16-bit RGB TIFF), so that each decodes to pixels
known beforehand."""
import io
import json
import re
import struct
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import core
from core.cli.main import main
from core.scene.generators import GENERATORS
from core.scene.image import read_image, srgb_to_linear
from core.wavefront.media import DEPTH, nesting_depth, warn_if_nested_too_deep

# 0x8080, 0x1234, 0xfffe: high and low bytes that differ, so a decoder that keeps one byte
# (0x8080 read as 0x80 gives 128/255, which happens to be right) is caught by the others.
SAMPLES = np.array([0x8080, 0x1234, 0xFFFE, 0x0001], dtype=np.uint16)


def pixels16(height=5, width=7, channels=3) -> np.ndarray:
    """Distinct 16-bit samples: SAMPLES and a ramp, so that rows and columns differ."""
    ramp = np.arange(height * width * channels, dtype=np.uint64) * 2654435761 % 65536
    px = ramp.astype(np.uint16).reshape(height, width, channels)
    px.flat[:len(SAMPLES)] = SAMPLES
    return px


# -- writers ---------------------------------------------------------------------------------
def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
    return np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))


def png_bytes(px: np.ndarray, colour_type: int) -> bytes:
    """A PNG of uint8 or uint16 samples, rows filtered in turn by None, Sub, Up, Average
    and Paeth (so the decoder's unfiltering at 6 or 8 bytes a pixel is exercised)."""
    depth = 16 if px.dtype == np.uint16 else 8
    h, w = px.shape[:2]
    rows = px.astype(">u2" if depth == 16 else "u1").reshape(h, -1).view(np.uint8)
    rows = rows.astype(np.int64)
    bpp = rows.shape[1] // w
    out = []
    for y in range(h):
        x = rows[y]
        up = rows[y - 1] if y else np.zeros_like(x)
        left = np.concatenate([np.zeros(bpp, np.int64), x[:-bpp]])
        upleft = np.concatenate([np.zeros(bpp, np.int64), up[:-bpp]])
        kind = y % 5
        predicted = [0 * x, left, up, (left + up) // 2, _paeth(left, up, upleft)][kind]
        out.append(bytes([kind]) + ((x - predicted) % 256).astype(np.uint8).tobytes())

    def chunk(name, data):
        return (struct.pack(">I", len(data)) + name + data
                + struct.pack(">I", zlib.crc32(name + data) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(b"".join(out))) + chunk(b"IEND", b""))


def tiff_bytes(px: np.ndarray, sample_format=1, compression=1, order="<",
               photometric=None) -> bytes:
    """A baseline TIFF of one strip: (H, W, C) samples, uncompressed or deflate."""
    h, w, c = px.shape
    data = px.astype(px.dtype.newbyteorder(order)).tobytes()
    if compression == 8:
        data = zlib.compress(data)
    photometric = (2 if c >= 3 else 1) if photometric is None else photometric
    shorts = {258: [px.dtype.itemsize * 8] * c, 259: [compression], 262: [photometric],
              277: [c], 284: [1], 339: [sample_format]}
    if c in (2, 4):
        shorts[338] = [2]                                       # unassociated alpha
    longs = {256: w, 257: h, 273: 8, 278: h, 279: len(data)}
    tags = sorted({**{t: ("H", v) for t, v in shorts.items()},
                   **{t: ("I", [v]) for t, v in longs.items()}}.items())
    ifd_at = 8 + len(data)
    extra_at = ifd_at + 2 + 12 * len(tags) + 4
    entries, extra = b"", b""
    for tag, (kind, values) in tags:
        packed = struct.pack(order + kind * len(values), *values)
        code = 3 if kind == "H" else 4
        if len(packed) <= 4:
            entries += struct.pack(order + "HHI", tag, code, len(values)) + packed.ljust(4, b"\0")
        else:
            entries += struct.pack(order + "HHII", tag, code, len(values), extra_at + len(extra))
            extra += packed
    head = (b"II*\x00" if order == "<" else b"MM\x00*") + struct.pack(order + "I", ifd_at)
    return head + data + struct.pack(order + "H", len(tags)) + entries + b"\0" * 4 + extra


def write(folder: Path, name: str, data: bytes) -> Path:
    path = folder / name
    path.write_bytes(data)
    return path


def write_exr(path: Path, channels: dict) -> Path:
    import OpenEXR
    OpenEXR.File({"type": OpenEXR.scanlineimage}, channels).write(str(path))
    return path


def scene_doc(**materials):
    return {"format": "whitted-scene", "version": 1,
            "camera": {"eye": [0, -4, 2], "target": [0, 0, 0], "width": 8, "height": 6},
            "materials": materials or {"m": {}},
            "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                         "material": next(iter(materials or {"m": {}}))}]}


def write_scene(folder: Path, doc, name="scene.json") -> Path:
    path = folder / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc), encoding="utf-8",
                    errors="surrogatepass")
    return path


def load_error(folder: Path, doc, name="scene.json") -> str:
    with pytest.raises(core.SceneError) as err:
        core.load_scene(write_scene(folder, doc, name))
    return str(err.value)


# -- textures: 16-bit, float ------------------------------------------------------------------
def test_a_16_bit_grey_png_and_tiff_of_0x8080_decode_to_0x8080_over_65535(tmp_path):
    grey = np.full((3, 4), 0x8080, np.uint16)
    Image.fromarray(grey).save(tmp_path / "g.png")
    Image.fromarray(grey).save(tmp_path / "g.tif")
    for name in ("g.png", "g.tif"):
        assert np.array_equal(read_image(tmp_path / name, "raw"),
                              np.full((3, 4, 1), 0x8080 / 65535, np.float32)), name
        srgb = read_image(tmp_path / name)           # the sRGB curve on the 16-bit value
        assert np.allclose(srgb, ((0x8080 / 65535 + 0.055) / 1.055) ** 2.4, rtol=1e-6)


@pytest.mark.parametrize("colour_type, channels", [(2, 3), (6, 4)])
def test_16_bit_rgb_and_rgba_png_decode_every_sample(tmp_path, colour_type, channels):
    px = pixels16(channels=channels)
    path = write(tmp_path, "c.png", png_bytes(px, colour_type))
    assert np.array_equal(read_image(path, "raw"), (px / 65535).astype(np.float32))


@pytest.mark.parametrize("order, compression", [("<", 1), (">", 1), ("<", 8), (">", 8)])
def test_16_bit_rgb_tiff_decodes_every_sample(tmp_path, order, compression):
    px = pixels16()
    path = write(tmp_path, "c.tif", tiff_bytes(px, 1, compression, order))
    assert np.array_equal(read_image(path, "raw"), (px / 65535).astype(np.float32))


def test_8_bit_images_keep_their_values(tmp_path):
    px = np.arange(5 * 7 * 3, dtype=np.uint8).reshape(5, 7, 3) * 3
    path = write(tmp_path, "c.png", png_bytes(px, 2))
    assert np.array_equal(read_image(path, "raw"), (px / 255).astype(np.float32))
    srgb = read_image(path)
    assert np.allclose(srgb, srgb_to_linear(px / 255), atol=1e-7)


def test_a_float_tiff_of_one_half_is_one_half(tmp_path):
    values = np.array([[0.5, 0.25], [2.0, 1e-3]], np.float32)
    Image.fromarray(values).save(tmp_path / "f.tif")
    Image.fromarray(values).save(tmp_path / "z.tif", compression="tiff_adobe_deflate")
    for name in ("f.tif", "z.tif"):                     # linear as stored, colorspace or not
        assert np.array_equal(read_image(tmp_path / name)[..., 0], values), name
    path = write(tmp_path, "b.tif", tiff_bytes(values[..., None], 3, order=">"))
    assert np.array_equal(read_image(path)[..., 0], values)


def test_32_bit_unsigned_and_white_is_zero_tiffs(tmp_path):
    big = write(tmp_path, "u.tif", tiff_bytes(np.full((2, 2, 1), 3_000_000_000, np.uint32)))
    assert np.allclose(read_image(big, "raw"), 3_000_000_000 / (2**32 - 1))
    inverted = write(tmp_path, "w.tif", tiff_bytes(np.full((2, 2, 1), 0x1234, np.uint16),
                                                   photometric=0))
    assert np.array_equal(read_image(inverted, "raw"),
                          np.full((2, 2, 1), (65535 - 0x1234) / 65535, np.float32))


@pytest.mark.parametrize("name, data, what", [
    ("rgbf.tif", lambda: tiff_bytes(np.full((2, 2, 3), 0.5, np.float32), 3),
     "a TIFF of 3 sample.s. of 32-bit floats per pixel is not supported; save it as OpenEXR"),
    ("h.tif", lambda: tiff_bytes(np.full((2, 2, 1), 0.5, np.float16), 3),
     "a TIFF of 1 sample.s. of 16-bit floats per pixel is not supported"),
    ("s.tif", lambda: tiff_bytes(np.full((2, 2, 1), -5, np.int16), 2),
     "a 16-bit TIFF laid out as I;16S is not supported"),
    ("s32.tif", lambda: tiff_bytes(np.full((2, 2, 1), -5, np.int32), 2),
     r"a TIFF of signed whole-number samples \(I;32S\) is not supported"),
    ("la.png", lambda: png_bytes(pixels16(channels=2), 4),
     "a 16-bit PNG laid out as LA;16B is not supported; save it as 16-bit grey, RGB"),
])
def test_layouts_that_cannot_be_decoded_exactly_are_refused_by_name(tmp_path, name, data,
                                                                      what):
    path = write(tmp_path, name, data())
    with pytest.raises(core.SceneError, match=f"{name}': {what}"):
        read_image(path)


def test_openexr_half_float_mixed_and_grey_channels(tmp_path):
    half = (np.arange(12, dtype=np.float16).reshape(3, 4) / 7).astype(np.float16)
    exact = half.astype(np.float32)
    rgb = write_exr(tmp_path / "h.exr", {"RGB": np.stack([half, half * 2, half / 2], -1)})
    assert np.array_equal(read_image(rgb),
                          np.stack([exact, (half * 2).astype(np.float32),
                                    (half / 2).astype(np.float32)], -1))
    mixed = write_exr(tmp_path / "m.exr", {"R": half, "G": exact * 3, "B": half})
    assert np.array_equal(read_image(mixed), np.stack([exact, exact * 3, exact], -1))
    grey = write_exr(tmp_path / "y.exr", {"Y": half})
    assert np.array_equal(read_image(grey), exact[..., None])


@pytest.mark.parametrize("channels, what", [
    ({"Z": np.ones((2, 2), np.float32)}, "without R, G, B or Y channels .it has Z."),
    ({"R": np.ones((2, 2), np.uint32), "G": np.ones((2, 2), np.uint32),
      "B": np.ones((2, 2), np.uint32)}, "whose R channel holds whole numbers"),
])
def test_openexr_without_colour_channels_is_refused_by_name(tmp_path, channels, what):
    path = write_exr(tmp_path / "x.exr", channels)
    with pytest.raises(core.SceneError, match=f"x.exr': an OpenEXR {what}"):
        read_image(path)


# -- textures: negative and non-finite texels -------------------------------------------------
def test_negative_texels_are_clamped_with_a_warning_naming_the_field_and_file(tmp_path):
    px = np.full((2, 3), 0.5, np.float32)
    px[1, 2] = -0.75
    write_exr(tmp_path / "neg.exr", {"R": px, "G": px, "B": px})
    scene = write_scene(tmp_path, scene_doc(m={"texture": {"type": "image",
                                                           "path": "neg.exr"}}))
    with pytest.warns(core.SceneWarning) as caught:
        loaded = core.load_scene(scene)
    message = str(caught[0].message)
    assert re.search(r"^scene.json: materials.m.texture: image texture '.*neg.exr': 1 pixel "
                     r"has negative values \(down to -0.75\), clamped to 0$", message), message
    assert loaded.materials[0].texture.pixels.min() == 0
    assert loaded.materials[0].texture.pixels[0, 0, 0] == 0.5


def test_negative_pixels_given_in_code_are_clamped_too():
    with pytest.warns(core.SceneWarning, match=r"ImageTexture \(pixels given in code\): 1 "
                                               r"pixel has negative values"):
        texture = core.ImageTexture(pixels=np.array([[[-1.0, 0.5, 0.5]]]))
    assert np.array_equal(texture.pixels, [[[0, 0.5, 0.5]]])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_texels_are_an_error_naming_the_file_and_a_pixel(tmp_path, bad):
    px = np.ones((3, 4), np.float32)
    px[2, 1] = bad
    write_exr(tmp_path / "bad.exr", {"R": px, "G": px, "B": px})
    message = load_error(tmp_path, scene_doc(m={"texture": {"type": "image",
                                                            "path": "bad.exr"}}))
    assert re.search(r"materials.m.texture: image texture '.*bad.exr': 1 pixel is not finite "
                     r"\(NaN or infinite\), the first at \(x, y\) = \(1, 2\)", message), message


def test_the_world_texture_is_checked_alike(tmp_path):
    px = np.full((2, 4), -0.5, np.float32)
    write_exr(tmp_path / "sky.exr", {"R": px, "G": px, "B": px})
    doc = scene_doc()
    doc["world"] = {"texture": {"path": "sky.exr"}}
    with pytest.warns(core.SceneWarning, match=r"scene.json: world.texture: image texture "
                                               r"'.*sky.exr': 8 pixels have negative"):
        core.load_scene(write_scene(tmp_path, doc))


# -- textures: name and content agree ---------------------------------------------------------
def npy_bytes(array) -> bytes:
    stream = io.BytesIO()
    np.save(stream, array)
    return stream.getvalue()


@pytest.mark.parametrize("name, data, kind, fix", [
    ("t.jpg", lambda: png_bytes(pixels16(), 2), "PNG", ".png"),
    ("t.png", lambda: npy_bytes(np.zeros((1, 1, 3), np.float32)), "NumPy array", ".npy"),
    ("t.png", lambda: tiff_bytes(pixels16()), "TIFF", ".tif"),
    ("t.exr", lambda: png_bytes(pixels16(), 2), "PNG", ".png"),
    ("t", lambda: png_bytes(pixels16(), 2), "PNG", ".png"),
])
def test_a_name_that_disagrees_with_the_content_is_an_error(tmp_path, name, data, kind, fix):
    write(tmp_path, name, data())
    message = load_error(tmp_path, scene_doc(m={"texture": {"type": "image", "path": name}}))
    said = "has no extension" if "." not in name else f"ends in '{Path(name).suffix}'"
    held = kind if kind.endswith("array") else f"{kind} image"
    assert (f"the file holds a {held} but its name {said}; rename it to end in "
            f"{fix}") in message, message


def test_extensions_are_matched_without_regard_to_case_and_jpeg_has_its_spellings(tmp_path):
    Image.new("RGB", (2, 2), (255, 0, 0)).save(tmp_path / "a.JPEG", format="JPEG")
    write(tmp_path, "b.PNG", png_bytes(pixels16(), 2))
    write(tmp_path, "c.TIFF", tiff_bytes(pixels16()))
    for name in ("a.JPEG", "b.PNG", "c.TIFF"):
        assert read_image(tmp_path / name).shape[:2] in ((2, 2), (5, 7)), name


@pytest.mark.parametrize("array, what", [
    (np.array([[["1", "2", "3"]]]), "a .npy of <U1 values"),          # strings: not numbers
    (np.zeros((4, 4), np.float32), r"shaped \(4, 4\)"),
    (np.zeros((1, 1, 7), np.float32), r"shaped \(1, 1, 7\)"),
    (np.zeros((1, 1, 3), np.int64), "a .npy of int64 values"),
])
def test_a_npy_texture_holds_float_pixels_only(tmp_path, array, what):
    path = write(tmp_path, "t.npy", npy_bytes(array))
    with pytest.raises(core.SceneError, match=f"t.npy': .*{what}.* is not supported; a .npy "
                                              f"texture holds float pixels"):
        read_image(path)


def test_a_npy_header_claiming_a_billion_channels_is_refused_before_reading(tmp_path):
    stream = io.BytesIO()
    np.lib.format.write_array_header_1_0(stream, {"descr": "<f4", "fortran_order": False,
                                                  "shape": (1, 1, 10**9)})
    path = write(tmp_path, "t.npy", stream.getvalue() + b"\0" * 12)
    with pytest.raises(core.SceneError, match=r"shaped \(1, 1, 1000000000\) is not supported"):
        read_image(path)


# -- scene files: repeated keys, numbers as text, digits --------------------------------------
def test_a_key_given_twice_is_refused_naming_its_place(tmp_path):
    text = json.dumps(scene_doc()).replace('"width": 8', '"width": 8, "width": 9')
    text = text.replace('"materials": {"m": {}}', '"materials": {"m": {}, "m": {"ior": 2}}')
    message = load_error(tmp_path, text)
    assert message.splitlines() == [
        "scene.json: 2 errors:",
        "  camera: key 'width' is given more than once; keep one (JSON readers differ on "
        "which one counts)",
        "  materials: key 'm' is given more than once; keep one (JSON readers differ on "
        "which one counts)"]


def test_a_key_given_twice_deep_in_a_list_is_found(tmp_path):
    doc = scene_doc()
    doc["objects"][0]["name"] = "floor"
    text = json.dumps(doc).replace('"name": "floor"', '"name": "floor", "name": "other"')
    assert ("scene.json: objects[0] (plane): key 'name' is given more than once"
            in load_error(tmp_path, text))


@pytest.mark.parametrize("value, fix", [
    ("8", "write 8 without the quotes"),
    (" 8 ", "write 8 without the quotes"),
    ("٤", "write a number without quotes, in the digits 0-9"),
    ("1_0", "write a number without quotes, in the digits 0-9"),
    ("8.0e0", "write 8.0e0 without the quotes"),
])
def test_numbers_given_as_text_are_refused_with_what_to_write(tmp_path, value, fix):
    doc = scene_doc()
    doc["camera"]["width"] = value
    message = load_error(tmp_path, doc)
    assert message.startswith(f"scene.json: camera.width: {value!r} is not of type "
                              f"'integer'; {fix}"), message


def test_a_colour_given_as_a_word_keeps_its_own_words(tmp_path):
    message = load_error(tmp_path, scene_doc(m={"diffuse": "red"}))
    assert message == "scene.json: materials.m.diffuse: 'red' is not of type 'number', 'array'"


@pytest.mark.parametrize("digit, name", [("٤", "ARABIC-INDIC DIGIT FOUR"),
                                         ("１", "FULLWIDTH DIGIT ONE"),
                                         ("४", "DEVANAGARI DIGIT FOUR")])
def test_digits_other_than_0_to_9_are_refused_naming_the_field(tmp_path, digit, name):
    text = json.dumps(scene_doc()).replace('"width": 8', f'"width": {digit}')
    message = load_error(tmp_path, text)
    assert re.fullmatch(rf".*scene.json: not valid JSON \(line 1, column \d+, in the value of "
                        rf"'width': Expecting value; '{digit}' \({name}\) is not a digit JSON "
                        rf"reads: write numbers with the digits 0-9\)", message), message


def test_a_number_of_thousands_of_digits_is_a_clear_error(tmp_path):
    text = json.dumps(scene_doc()).replace('"width": 8', '"width": ' + "9" * 5000)
    assert load_error(tmp_path, text) == (
        "scene.json: a number has thousands of digits, more than any value a scene takes; "
        "write large numbers with an exponent (1e30)")


def test_bytes_that_are_not_utf8_are_named(tmp_path):
    path = tmp_path / "scene.json"
    path.write_bytes(json.dumps(scene_doc()).encode().replace(b'"m"', b'"\xff"', 1))
    with pytest.raises(core.SceneError, match=r"scene.json: not valid JSON \(byte \d+ is not "
                                              r"UTF-8 text; save the file as UTF-8\)"):
        core.load_scene(path)


def test_material_indices_past_int64_are_an_error_not_a_traceback(tmp_path):
    doc = scene_doc()
    doc["objects"] = [{"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                       "triangles": [[0, 1, 2]], "materials": ["m"],
                       "material_indices": [2**63]}]
    assert ("objects[0] (mesh): material_indices[0] = 9223372036854775808 refers outside "
            "materials (0..0)") in load_error(tmp_path, doc)


# -- scene files: names escaped ---------------------------------------------------------------
FORGED = "x\x1b[2J\r\nerror: forged\u202e"


def assert_escaped(message: str):
    """Nothing but printable characters and our own line breaks; no forged line."""
    assert all(c.isprintable() or c == "\n" for c in message), repr(message)
    assert "\nerror: forged" not in message


def test_a_material_name_cannot_reach_the_terminal_raw(tmp_path):
    message = load_error(tmp_path, scene_doc(**{FORGED: {"diffuse": "red"}}))
    assert_escaped(message)
    assert "materials.x\\x1b[2J\\r\\nerror: forged\\u202e.diffuse" in message


def test_names_in_refusals_and_warnings_are_escaped_everywhere(tmp_path):
    doc = scene_doc()
    doc["objects"][0]["material"] = FORGED                   # undefined, and listed
    doc["materials"] = {"m": {}, f"other{FORGED}": {}}
    doc["objects"].append({"type": f"sphere{FORGED}", "radius": 1})
    assert_escaped(load_error(tmp_path, doc))
    missing = scene_doc(m={"texture": {"type": "image", "path": f"{FORGED}.png"}})
    with pytest.warns(core.SceneWarning) as caught:
        core.load_scene(write_scene(tmp_path, missing))
    assert_escaped(str(caught[0].message))


def test_a_scene_file_name_is_escaped(tmp_path):
    message = load_error(tmp_path, "{", name="s\x1b[2J\n.json")
    assert_escaped(message)
    assert "s\\x1b[2J\\n.json: not valid JSON" in message


def test_a_texture_path_of_a_lone_surrogate_names_its_field(tmp_path):
    text = json.dumps(scene_doc(m={"texture": {"type": "image", "path": "\ud800.png"}}))
    message = load_error(tmp_path, text)
    assert message == ("scene.json: materials.m.texture: path: '\\ud800.png' cannot be a file "
                       "name (character 1 is a lone UTF-16 surrogate); write the name in plain "
                       "UTF-8")


def test_the_command_line_prints_one_escaped_error_line(tmp_path, capsys):
    scene = write_scene(tmp_path, scene_doc(**{FORGED: {"diffuse": "red"}}))
    assert main(["render", str(scene), "-o", str(tmp_path / "o.png"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: scene.json: materials.x\\x1b")
    assert_escaped(err)


# -- nested dielectrics ------------------------------------------------------------------------
def nested_glass(count: int, materials: int | None = None, ior=1.5) -> core.Scene:
    scene = core.Scene()
    mats = [scene.add_material(core.Material(diffuse=0, transmit=1, ior=ior, name=f"g{i}"))
            for i in range(materials or count)]
    for i in range(count):
        scene.add_sphere((0, 0, 0), 1.0 + i, mats[i % len(mats)])
    return scene


def test_the_media_depth_limit_is_warned_of_past_it():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert warn_if_nested_too_deep(nested_glass(DEPTH)) == DEPTH      # no warning
    with pytest.warns(core.SceneWarning, match=rf"transmissive objects nest up to "
                                               rf"{DEPTH + 2} deep .by their bounding boxes.; "
                                               rf"a ray keeps track of at most {DEPTH} media"):
        assert warn_if_nested_too_deep(nested_glass(DEPTH + 2, ior=1.0)) == DEPTH + 2


def test_one_material_nested_in_itself_is_not_deeper():
    """A ray meeting the material it is in leaves it: shells of one glass stack no deeper."""
    assert nesting_depth(nested_glass(8, materials=1)) == 1


def test_only_shapes_inside_one_another_count():
    scene = nested_glass(3)
    glass = scene.add_material(core.Material(diffuse=0, transmit=1, name="bead"))
    # In the big sphere's bounding box corner, but outside the sphere itself.
    scene.add_sphere((2.6, 2.6, 2.6), 0.2, glass)
    opaque = scene.add_material(core.Material(diffuse=0.5, name="clay"))
    scene.add_sphere((0, 0, 0), 0.5, opaque)
    for i in range(30):                       # beads side by side nest nothing
        scene.add_sphere((10 + 3 * i, 0, 0), 1, glass)
    assert nesting_depth(scene) == 3


def test_meshes_nest_by_their_boxes_per_material():
    scene = core.Scene()
    for i in range(DEPTH + 1):
        mat = scene.add_material(core.Material(diffuse=0, transmit=1, name=f"g{i}"))
        size = 1.0 + i
        verts, tris, normals, uvs = GENERATORS["box"](center=[0, 0, 0],
                                                      size=[size, size, size])
        scene.add_mesh(verts, tris, mat, normals=normals, uvs=uvs)
    assert nesting_depth(scene) == DEPTH + 1


def test_a_render_warns_once_of_glass_nested_deeper_than_a_ray_keeps():
    scene = nested_glass(6)
    scene.add_light(core.PointLight(position=(0, -20, 5), power=100))
    scene.camera = core.Camera.look_at(eye=(0, -20, 0), target=(0, 0, 0), width=8, height=6)
    with pytest.warns(core.SceneWarning, match="nest up to 6 deep"):
        result = core.render(scene, core.RenderSettings(samples=1, threads=1), keep_geometry=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", core.SceneWarning)       # a handed-over BVH: not again
        core.render(scene, core.RenderSettings(samples=1, threads=1), geometry=result.geometry)
