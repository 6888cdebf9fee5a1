"""The scene schema is the one definition of the format: files, the API and the docs agree."""
import json
import math

import pytest

import core
from core import limits
from core.io.schema import SCHEMA_PATH, nesting_depth, schema
from core_helpers import ROOT

SCENE = {"format": "whitted-scene", "version": 1,
         "camera": {"eye": [0, -5, 1], "target": [0, 0, 0], "width": 8, "height": 6},
         "materials": {"m": {}},
         "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
         "lights": [{"type": "point", "position": [0, -3, 3]}]}


def load_doc(tmp_path, doc, name="s.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return core.load_scene(path)


def error_of(tmp_path, doc) -> str:
    with pytest.raises(core.SceneError) as err:
        load_doc(tmp_path, doc)
    return str(err.value)


def with_change(path: str, value):
    """SCENE with the value at 'lights.0.spot_size' (say) set; missing keys are added."""
    doc = json.loads(json.dumps(SCENE))
    *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
    node = doc
    for p in parents:
        node = node[p] if isinstance(node, list) else node.setdefault(p, {})
    node[last] = value
    return doc


def test_the_schema_is_valid_draft_2020_12_and_ships_in_the_package():
    from jsonschema import Draft202012Validator
    Draft202012Validator.check_schema(schema())
    assert schema()["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert SCHEMA_PATH.parent == ROOT / "core" / "io"


def test_bundled_scenes_are_valid():
    from core.io.schema import schema_errors
    for path in (ROOT / "scenes").glob("*.json"):
        assert schema_errors(json.loads(path.read_text())) == [], path.name


def test_every_error_is_reported_with_its_path(tmp_path):
    doc = with_change("lights.0.power", "500")
    doc["lights"].append({"type": "spot", "spot_size": "45"})
    doc["camera"]["width"] = True
    doc["lights"][0]["cast_shadow"] = "false"
    lines = error_of(tmp_path, doc).splitlines()
    assert lines[0] == "s.json: 4 errors:"
    assert set(lines[1:]) == {
        "  camera.width: True is not of type 'integer'",
        "  lights[0] (point).cast_shadow: 'false' is not of type 'boolean'",
        "  lights[0] (point).power: '500' is not of type 'number'; write 500 without the "
        "quotes",
        "  lights[1] (spot).spot_size: '45' is not of type 'number'; write 45 without the "
        "quotes"}


@pytest.mark.parametrize("path, value, message", [
    ("camera.width", 640.0, "camera.width: 640.0 is not of type 'integer'"),
    ("camera.height", 0, "camera.height: must be >= 1, got 0"),
    ("camera.width", limits.MAX_IMAGE_SIDE + 1, "camera.width: must be <= 32,768"),
    ("render.max_depth", 1000, "render.max_depth: must be <= 256, got 1000"),
    ("render.samples", 10**6, "render.samples: must be <= 65,536"),
    ("objects.0.radius", 1e200, "objects[0] (sphere).radius: 1e+200 overflows float32"),
    ("lights.0.power", 1e39, "lights[0] (point).power: 1e+39 overflows float32"),
    ("objects.0.center", [0, 0, 1e19], "objects[0] (sphere).center[2]: must be <= 1e+12"),
    ("objects.0.type", "cube", "objects[0] (cube).type: must be one of 'sphere', 'plane'"),
    ("lights.0.kind", 1, "lights[0] (point): unknown key 'kind'"),
    ("materials.m.texture", {"type": "image", "path": 5},
     "materials.m.texture.path: 5 is not of type 'string'"),
    ("materials.m.texture", {"type": "image", "path": "a.png", "colorspace": 3},
     "materials.m.texture.colorspace: 3 is not of type 'string'"),
    ("objects.0", {"type": "mesh", "vertices": [[0, 0, 0]], "triangles": [[0, "1", 2]]},
     "objects[0] (mesh).triangles[0][1]: '1' is not of type 'integer'"),
    ("objects.0", {"type": "generated", "generator": "terrain", "params": {"resolution": 10**5}},
     "objects[0] (generated).params.resolution: must be <= 2,049"),
])
def test_a_bad_value_names_its_path(tmp_path, path, value, message):
    assert message in error_of(tmp_path, with_change(path, value))


def test_numbers_json_cannot_hold_are_errors(tmp_path):
    text = json.dumps(SCENE)
    assert "is too large for a float" in error_of(
        tmp_path, text.replace('"radius": 1', '"radius": ' + "9" * 400))
    assert "must be finite, got inf" in error_of(tmp_path, text.replace('"radius": 1',
                                                                        '"radius": 1e400'))
    assert "NaN is not a number JSON allows" in error_of(
        tmp_path, text.replace('"radius": 1', '"radius": NaN'))


def test_deep_nesting_is_refused_before_parsing(tmp_path):
    assert nesting_depth(b'{"a": "[[[[", "b": [[1]]}') == 3
    message = error_of(tmp_path, "[" * 100_000 + "]" * 100_000)
    assert "nested 100000 deep; a scene file nests at most 32 deep" in message


def test_semantic_errors_are_all_reported_too(tmp_path):
    doc = with_change("objects.0.material", "nope")
    doc["objects"].append({"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                           "triangles": [[0, 1, 3]]})
    doc["camera"] = {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 1]}
    message = error_of(tmp_path, doc)
    assert "objects[0] (sphere): material 'nope' is not defined; defined: m" in message
    assert "objects[1] (mesh): mesh 0: triangles[0] = [0, 1, 3] refers to a vertex" in message
    assert "camera: up [0.0, 0.0, 1.0] is parallel to the view direction" in message


# The same mistake in a file and through the API reads the same after the place.
SAME_MISTAKES = [
    ("lights.0.power", "500", lambda: core.PointLight(power="500"),
     "'500' is not of type 'number'"),
    ("lights.0.power", -5, lambda: core.PointLight(power=-5), "must be >= 0, got -5"),
    ("objects.0.radius", 0, lambda: core.Scene().add_sphere((0, 0, 0), 0),
     "must be > 0, got 0"),
    ("materials.m.ior", True, lambda: core.Material(ior=True), "True is not of type 'number'"),
    ("materials.m.diffuse", [1, 2], lambda: core.Material(diffuse=[1, 2]),
     "expected 3 items, got 2"),
    ("materials.m.diffuse", "red", lambda: core.Material(diffuse="red"),
     "'red' is not of type 'number', 'array'"),
    ("materials.m.diffuse", [0.5, -0.1, 0], lambda: core.Material(diffuse=[0.5, -0.1, 0]),
     "[1]: must be >= 0, got -0.1"),
    ("camera.width", True, lambda: core.Camera(width=True), "True is not of type 'integer'"),
    ("camera.width", 64.0, lambda: core.Camera(width=64.0), "64.0 is not of type 'integer'"),
    ("objects.0.center", [0, 0, 1e39], lambda: core.Scene().add_sphere((0, 0, 1e39), 1),
     "[2]: 1e+39 overflows float32"),
    ("lights.0.position", ["0", 0, 0], lambda: core.PointLight(position=("0", 0, 0)),
     "[0]: '0' is not of type 'number'"),
]


@pytest.mark.parametrize("path, value, api_call, phrase", SAME_MISTAKES)
def test_the_api_and_the_file_word_a_mistake_alike(tmp_path, path, value, api_call, phrase):
    assert phrase in error_of(tmp_path, with_change(path, value))
    with pytest.raises(core.SceneError) as err:
        api_call()
    assert phrase in str(err.value)


def test_limits_and_schema_agree():
    d = schema()["$defs"]
    assert d["camera"]["properties"]["width"]["maximum"] == limits.MAX_IMAGE_SIDE
    assert d["render"]["properties"]["samples"]["maximum"] == limits.MAX_SAMPLES
    assert d["render"]["properties"]["max_samples"]["maximum"] == limits.MAX_SAMPLES
    assert d["render"]["properties"]["max_depth"]["maximum"] == limits.MAX_DEPTH
    assert d["render"]["properties"]["area_samples"]["maximum"] == limits.MAX_AREA_SAMPLES
    assert d["render"]["properties"]["glossy_samples"]["maximum"] == limits.MAX_GLOSSY_SAMPLES
    assert d["render"]["properties"]["seed"]["maximum"] == limits.MAX_SEED
    assert d["terrain"]["properties"]["resolution"]["maximum"] == limits.MAX_TERRAIN_RESOLUTION
    assert d["terrain"]["properties"]["octaves"]["maximum"] == limits.MAX_TERRAIN_OCTAVES
    assert d["uv_sphere"]["properties"]["segments"]["maximum"] == limits.MAX_SPHERE_SEGMENTS
    assert d["uv_sphere"]["properties"]["rings"]["maximum"] == limits.MAX_SPHERE_RINGS
    assert d["length"]["maximum"] == d["point"]["items"]["maximum"] == limits.MAX_COORDINATE
    from core.io.scenefile import RENDER_KEYS
    from dataclasses import fields
    assert RENDER_KEYS <= {f.name for f in fields(core.RenderSettings)}


def test_the_format_doc_covers_every_key_and_limit_of_the_schema():
    doc = (ROOT / "docs" / "scene-format.md").read_text()
    missing = set()
    for name, definition in schema()["$defs"].items():
        for key, prop in definition.get("properties", {}).items():
            if f"`{key}`" not in doc:
                missing.add(f"{name}.{key}")
            for option in prop.get("enum", []):
                if f"`{option}`" not in doc and f'"{option}"' not in doc:
                    missing.add(f"{name}.{key} = {option}")
    assert not missing, f"docs/scene-format.md does not mention {sorted(missing)}"
    for value in (limits.MAX_IMAGE_SIDE, limits.MAX_SAMPLES, limits.MAX_DEPTH,
                  limits.MAX_AREA_SAMPLES, limits.MAX_TERRAIN_RESOLUTION,
                  limits.MAX_TERRAIN_OCTAVES, limits.MAX_SPHERE_SEGMENTS,
                  limits.MAX_SPHERE_RINGS, limits.MAX_JSON_NESTING):
        assert f"{value:,}" in doc or str(value) in doc, value
    assert "1e12" in doc and f"{limits.MAX_TEXTURE_PIXELS:,}" in doc


def test_save_then_load_passes_the_schema(tmp_path):
    scene = load_doc(tmp_path, SCENE)
    scene.add_light(core.AreaLight(position=(0, 0, 3), direction=(0, 0, -1), size_x=1,
                                   shape="DISK"))
    scene.add_light(core.SpotLight(spot_size=math.radians(30)))
    again = core.load_scene(core.save_scene(scene, tmp_path / "again.json"))
    assert len(again.lights) == 3


def test_a_long_mesh_is_checked_fast_and_each_kind_of_error_named_at_its_row(tmp_path):
    import time
    from core.scene.generators import uv_sphere
    from core.io.schema import schema_errors
    v, t, _, _ = uv_sphere(segments=128, rings=64)
    doc = with_change("objects.0", {"type": "mesh", "vertices": v.tolist(),
                                    "triangles": t.tolist()})
    start = time.perf_counter()
    assert schema_errors(doc) == []
    assert time.perf_counter() - start < 2     # 0.17 s here; jsonschema on every row: 4.4 s
    mesh = doc["objects"][0]
    mesh["triangles"][500][1] = "7"
    mesh["triangles"][900][1] = "8"                  # the same kind: named once
    mesh["triangles"][1000][0] = -4
    mesh["vertices"][5][0] = True
    mesh["vertices"][300][2] = 1e13
    assert schema_errors(doc) == [
        "objects[0] (mesh).triangles[500][1]: '7' is not of type 'integer'; write 7 without "
        "the quotes",
        "objects[0] (mesh).triangles[1000][0]: must be >= 0, got -4",
        "objects[0] (mesh).vertices[5][0]: True is not of type 'number'",
        "objects[0] (mesh).vertices[300][2]: must be <= 1e+12, got 10000000000000.0"]
