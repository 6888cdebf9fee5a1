"""Issue 23's remaining kinds for bench/robustness/robustness.py: memory and reads (item 6),
the command line's numbers (item 7), scale (item 4) and more scene-file text. Cases as in
bench/robustness/bad_inputs.py; `address_space` runs the command under `ulimit -v`.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from bench.robustness.bad_inputs import BASE, Case, add_object, generated, put, texture

J = json.dumps(BASE)
GiB = 2**30


def text(old: str, new: str) -> str:
    """BASE as JSON with `old` replaced (the case's scene file text)."""
    assert old in J, old
    return J.replace(old, new)


def forty_materials(doc) -> None:
    doc["materials"] = {f"m{i}": {"diffuse": [0.5] * 3,
                                  "texture": {"type": "image", "path": "t.png"}}
                        for i in range(40)}
    doc["objects"] = [{"type": "sphere", "center": [i * 0.05, 0, 1], "radius": 0.3,
                       "material": f"m{i}"} for i in range(40)]


def big_texture(folder: Path) -> None:
    from PIL import Image
    Image.new("RGB", (2048, 2048), (120, 160, 200)).save(folder / "t.png")


def terrains(count: int, resolution: int = 2049):
    def change(doc):
        doc["objects"] += [{"type": "generated", "generator": "terrain",
                            "params": {"resolution": resolution}}] * count
    return change


def fifo(name: str):
    return lambda folder: os.mkfifo(folder / name)


def scaled(s: float, analytic: bool):
    """BASE's sphere on a floor (analytic, or as meshes) with every length times s and the
    point light's power times s², so the image is the one at s = 1 (docs/robustness.md)."""
    def change(doc):
        doc["camera"].update(eye=[0, -5 * s, 1.5 * s], target=[0, 0, 0.5 * s])
        doc["lights"] = [{"type": "point", "position": [2 * s, -2 * s, 4 * s],
                          "power": 500 * s * s}]
        if analytic:
            doc["objects"] = [{"type": "sphere", "center": [0, 0, s], "radius": s,
                               "material": "m"},
                              {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}]
        else:
            doc["objects"] = [
                {"type": "generated", "generator": "uv_sphere",
                 "params": {"center": [0, 0, s], "radius": s, "segments": 32, "rings": 16},
                 "material": "m"},
                {"type": "mesh", "vertices": [[-4 * s, -4 * s, 0], [4 * s, -4 * s, 0],
                                              [4 * s, 4 * s, 0], [-4 * s, 4 * s, 0]],
                 "triangles": [[0, 1, 2], [0, 2, 3]]}]
    return change


def area_lights(count: int, samples: int, width: int = 32, height: int = 24):
    """BASE's sphere and floor under `count` small area lights of `samples` each."""
    def change(doc):
        doc["camera"].update(width=width, height=height)
        doc["lights"] = [{"type": "area", "position": [(i % 40) * 0.2 - 4,
                                                       (i // 40) * 0.2 - 2.5, 4],
                          "size_x": 0.1, "power": 1} for i in range(count)]
        doc["render"]["area_samples"] = samples
    return change


MORE_CASES = [
    # -- time (item 6): the rays estimated before tracing --------------------------------------
    Case("time", "1,000 area lights × 4,096 samples at 32×24, --time-limit 60 (ran past "
         "60 s)", "error", area_lights(1000, 4096), args=["--time-limit", "60"]),
    Case("time", "the same at 1920×1080, no limit (the default ceiling)", "error",
         area_lights(1000, 4096, 1920, 1080)),
    Case("time", "the same at 32×24 to distributed tiles, --time-limit 60", "error",
         area_lights(1000, 4096), command="tiles", args=["--time-limit", "60"]),
    Case("time", "--samples 65536 at 1920×1080, no limit", "error",
         args=["--samples", "65536", "--width", "1920", "--height", "1080"]),
    Case("time", "10 area lights × 16 samples, --time-limit 60 (within it)", "ok",
         area_lights(10, 16), args=["--time-limit", "60"]),
    Case("time", "--time-limit 0", "error", args=["--time-limit", "0"]),
    Case("time", "--time-limit nan", "error", args=["--time-limit", "nan"]),
    Case("time", "--time-limit ٦٠", "error", args=["--time-limit", "٦٠"]),

    # -- memory and reads (item 6) -------------------------------------------------------------
    Case("memory", "six terrains of 2049² in a 1 KB file (was 60 s and 4.4 GB)", "error",
         terrains(6)),
    Case("memory", "three uv_spheres at their limit (50 M triangles)", "error",
         lambda d: d["objects"].extend([{"type": "generated", "generator": "uv_sphere",
                                         "params": {"segments": 4096, "rings": 2048}}] * 3)),
    Case("memory", "two terrains of 1025² (4.2 M triangles, within the total)", "ok",
         terrains(2, 1025)),
    Case("memory", "one 2048² texture used by 40 materials (decoded once)", "ok",
         forty_materials, setup=big_texture),
    Case("memory", "a 50 MB string in the scene file (the nesting check was 6 GB)", "error",
         text=text('"m": {', '"m": {"name": "' + "x" * 50_000_000 + '", ')),
    Case("memory", "brackets inside a name, 200 of them (not nesting)", "ok",
         text=text('"m": {', '"' + "[{" * 100 + '": {"diffuse": 1}, "m": {')),
    Case("memory", "escaped quotes, then nesting 100 deep", "error",
         text=text('"render": {"samples": 1}', '"render": {"samples": 1}, "x": "\\"\\\\\\"", '
              '"y": ' + "[" * 100 + "]" * 100)),
    Case("memory", "a 1920×1080 render under ulimit -v 1 GiB (fits)", "ok",
         args=["--width", "1920", "--height", "1080"], address_space=1 * GiB),
    Case("memory", "a terrain of 2049² under ulimit -v 0.8 GiB (while loading)", "error",
         terrains(1), address_space=int(0.8 * GiB)),
    Case("memory", "a terrain of 2049² under ulimit -v 1.5 GiB (the budget sees it)", "error",
         terrains(1), address_space=int(1.5 * GiB)),
    Case("memory", "a terrain of 2049² under ulimit -v 2.2 GiB (while rendering)", "error",
         terrains(1), address_space=int(2.2 * GiB)),
    Case("memory", "64×48 under ulimit -v 1 GiB (fits)", "ok", address_space=1 * GiB,
         args=["--width", "64", "--height", "48"]),
    Case("memory", "a FIFO as the texture, through the API's reader too", "error",
         texture("f.png"), setup=fifo("f.png")),
    # -- the command line's numbers (item 7) ----------------------------------------------------
    Case("numbers", "--samples ٤ (Arabic-Indic digit)", "error", args=["--samples", "٤"]),
    Case("numbers", "--samples 1_0", "error", args=["--samples", "1_0"]),
    Case("numbers", "--width １６ (full-width digits)", "error", args=["--width", "１６"]),
    Case("numbers", "--height ۱۲ (Persian digits)", "error", args=["--height", "۱۲"]),
    Case("numbers", "--threads 1_000", "error", args=["--threads", "1_000"]),
    Case("numbers", "--max-depth 0x10", "error", args=["--max-depth", "0x10"]),
    Case("numbers", "--area-samples ４", "error", args=["--area-samples", "４"]),
    Case("numbers", "--adaptive ٠.٥", "error", args=["--adaptive", "٠.٥"]),
    Case("numbers", "--adaptive 0.0_5", "error", args=["--adaptive", "0.0_5"]),
    Case("numbers", "--memory-limit ٤G", "error", args=["--memory-limit", "٤G"]),
    Case("numbers", "--samples ٤ to distributed", "error", command="tiles",
         args=["--samples", "٤"]),
    Case("numbers", "--height 1_0 to distributed", "error", command="tiles",
         args=["--height", "1_0"]),
    Case("numbers", "--timeout 1_0 to distributed", "error", command="tiles",
         args=["--timeout", "1_0"]),
    Case("numbers", "--threads ٢ to distributed", "error", command="tiles",
         args=["--threads", "٢"]),
    Case("numbers", "--samples 4 (ASCII, still read)", "ok", args=["--samples", "4"]),
    # -- scale (item 4) ---------------------------------------------------------------------
    Case("scale", "a plane normal [0, 0, 1e-200] (was called zero)", "ok",
         put("objects.1.normal", [0, 0, 1e-200])),
    Case("scale", "camera up [0, 0, 1e-300] (was called parallel)", "ok",
         put("camera.up", [0, 0, 1e-300])),
    Case("scale", "the analytic scene at 1e10", "ok", scaled(1e10, analytic=True)),
    Case("scale", "the mesh scene at 1e10", "ok", scaled(1e10, analytic=False)),
    Case("scale", "the analytic scene at 1e-100", "ok", scaled(1e-100, analytic=True)),
    Case("scale", "the mesh scene at 1e-10", "ok", scaled(1e-10, analytic=False)),
    # -- more scene-file text ---------------------------------------------------------------
    Case("text", "a UTF-8 byte-order mark before the JSON", "ok",
         text=b"\xef\xbb\xbf" + J.encode()),
    Case("text", "the file in UTF-16", "ok", text=J.encode("utf-16")),
    Case("text", "text after the JSON", "error", text=J + " garbage"),
    Case("text", "a // comment", "error", text="// scene\n" + J),
    Case("text", "single quotes", "error", text=J.replace('"', "'")),
    Case("text", "power 1-1.0", "error", text=text('"power": 500', '"power": 1-1.0')),
    Case("text", "width 1e2 (a float for an integer)", "error",
         text=text('"width": 16', '"width": 1e2')),
    Case("text", "samples -0", "error", text=text('"samples": 1', '"samples": -0')),
    Case("text", "render.samples given twice", "error",
         text=text('"samples": 1}', '"samples": 1, "samples": 2}')),
    Case("text", "an empty object", "error", text="{}"),
    Case("text", "a texture path \"\"", "error", texture("")),
    Case("text", "a texture path \".\" (the folder)", "warning", texture(".")),
    Case("text", "world colour -1", "error", put("world", {"color": [-1, 0, 0]})),
    Case("text", "a 5,000-digit decimal power (rounds to 0)", "ok",
         text=text('"power": 500', '"power": 0.' + "0" * 5000 + "1")),
    Case("text", "no objects at all", "ok", lambda d: d.pop("objects")),
    Case("text", "a mesh of 1 triangle with 3 equal vertices", "ok",
         add_object({"type": "mesh", "vertices": [[1, 1, 1]] * 3, "triangles": [[0, 1, 2]]})),
    Case("text", "generator box with size [1e-300, 1, 1]", "ok",
         generated("box", size=[1e-300, 1, 1])),
]
