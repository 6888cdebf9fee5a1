"""The catalogue of bad and extreme inputs that bench/robustness/robustness.py puts through the CLI.

Each case builds a folder (a scene file, maybe textures or a bundle) and names the command
(`render`, `distributed` in tiles or frames, or `core.save_bundle`), its extra arguments
and what must happen: "error" (exit 2, an `error:` line, no image unless the message says
where it went), "warning" (exit 0 with a `warning:` line) or "ok" (exit 0). A case may also
name files that must come through unchanged (no data loss) and the mode its output must
have. A command that does not answer in HANG_SECONDS is a hang. bench/robustness/bad_paths.py
holds the paths, distributed and bundle kinds.
"""
from __future__ import annotations

import json
import os
import re
import stat
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

BASE = {"format": "whitted-scene", "version": 1,
        "camera": {"eye": [0, -5, 1.5], "target": [0, 0, 0.5], "width": 16, "height": 12},
        "materials": {"m": {"diffuse": [0.8, 0.3, 0.2]}},
        "objects": [{"type": "sphere", "center": [0, 0, 1], "radius": 1, "material": "m"},
                    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}],
        "lights": [{"type": "point", "position": [2, -2, 4], "power": 500},
                   {"type": "spot", "position": [0, 0, 4], "spot_size": 45}],
        "render": {"samples": 1}}


@dataclass
class Case:
    category: str
    label: str
    expect: str                                 # "error", "warning" or "ok"
    change: Callable[[dict], None] | None = None     # edits a copy of BASE
    args: list = field(default_factory=list)    # extra CLI arguments
    setup: Callable[[Path], None] | None = None      # makes files in the case's folder
    text: str | bytes | None = None             # the scene file's content instead of BASE
    output: str = "out.png"
    scene: str = "scene.json"
    write_scene: bool = True                    # False: the case makes the scene path itself
    command: str = "render"                     # a key of COMMANDS
    keep: tuple = ()                            # files that must come through unchanged
    mode: int | str | None = None               # the output's mode afterwards; "new": the umask's
    address_space: int | None = None            # bytes: run under this ulimit -v (RLIMIT_AS)


def put(path: str, value):
    """A change that sets the value at 'lights.1.spot_size' (say)."""
    def change(doc):
        *parents, last = [int(p) if p.isdigit() else p for p in path.split(".")]
        node = doc
        for p in parents:
            node = node[p] if isinstance(node, list) else node.setdefault(p, {})
        node[last] = value
    return change


def add_object(obj: dict):
    return lambda doc: doc["objects"].append(obj)


def generated(generator: str, **params):
    return add_object({"type": "generated", "generator": generator, "params": params})


def texture(path: str, **extra):
    return put("materials.m.texture", {"type": "image", "path": path, **extra})


def png_header(path: Path, width: int, height: int) -> None:
    """A PNG of a few bytes whose header claims width × height pixels."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(
        ">IIBBBBB", width, height, 8, 2, 0, 0, 0)) + chunk(b"IEND", b""))


def image(path: Path, fmt: str = "PNG") -> None:
    from PIL import Image
    Image.new("RGB", (4, 4), (200, 100, 50)).save(path, format=fmt)


def exr_with_inf(path: Path) -> None:
    import numpy as np
    import OpenEXR
    px = np.ones((2, 2, 3), np.float32)
    px[0, 0, 0] = np.inf
    OpenEXR.File({"type": OpenEXR.scanlineimage}, {"RGB": px}).write(str(path))


def in_subfolder(folder: Path) -> None:
    """The scene lives in folder/scenes/ with a link out; folder/ holds an image."""
    image(folder / "secret.png")
    (folder / "scenes" / "link.png").symlink_to(folder / "secret.png")


J = json.dumps
CASES = [
    # -- the file itself -----------------------------------------------------------------------
    Case("file", "not JSON", "error", text="{ not json"),
    Case("file", "empty file", "error", text=""),
    Case("file", "binary, not UTF-8", "error", text=bytes(range(256))),
    Case("file", "top level an array", "error", text="[]"),
    Case("file", "nested 100,000 deep", "error", text="[" * 100_000 + "]" * 100_000),
    Case("file", "NaN literal", "error", text=J(BASE).replace('"power": 500', '"power": NaN')),
    Case("file", "Infinity literal", "error",
         text=J(BASE).replace('"power": 500', '"power": Infinity')),
    Case("file", "1e400 (parses as inf)", "error",
         text=J(BASE).replace('"power": 500', '"power": 1e400')),
    Case("file", "a 400-digit integer", "error",
         text=J(BASE).replace('"power": 500', '"power": ' + "9" * 400)),
    Case("file", "wrong format name", "error", put("format", "blender")),
    Case("file", "version 99", "error", put("version", 99)),
    Case("file", "version \"1\" (a string)", "error", put("version", "1")),
    Case("file", "no camera", "error", lambda d: d.pop("camera")),
    Case("file", "unknown top-level key", "error", put("scenery", {})),
    Case("file", "scene file missing", "error", scene="nowhere.json", write_scene=False),
    Case("file", "scene path is a folder", "error", scene="adir", write_scene=False,
         setup=lambda f: (f / "adir").mkdir()),
    Case("file", "scene file of 600 MB (sparse)", "error", scene="big.json", write_scene=False,
         setup=lambda f: os.truncate(_touch(f / "big.json"), 600 * 2**20)),
    # -- types: nothing converted quietly ---------------------------------------------------
    Case("types", "spot_size \"45\"", "error", put("lights.1.spot_size", "45")),
    Case("types", "cast_shadow \"false\"", "error", put("lights.0.cast_shadow", "false")),
    Case("types", "width true", "error", put("camera.width", True)),
    Case("types", "width 640.0", "error", put("camera.width", 640.0)),
    Case("types", "triangle index \"1\"", "error", add_object(
        {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
         "triangles": [[0, "1", 2]]})),
    Case("types", "texture path a number", "error", put("materials.m.texture",
                                                        {"type": "image", "path": 5})),
    Case("types", "colour space a number", "error", texture("t.png", colorspace=3)),
    Case("types", "colour \"red\"", "error", put("materials.m.diffuse", "red")),
    Case("types", "colour of 2 numbers", "error", put("materials.m.diffuse", [1, 0])),
    Case("types", "material reference a number", "error", put("objects.0.material", 5)),
    Case("types", "objects an object", "error", put("objects", {})),
    Case("types", "light type \"laser\"", "error", put("lights.0.type", "laser")),
    Case("types", "object type \"cube\"", "error", put("objects.0.type", "cube")),
    Case("types", "unknown key \"radious\"", "error", put("objects.0.radious", 1)),
    Case("types", "sphere without radius", "error", lambda d: d["objects"][0].pop("radius")),
    Case("types", "render.samples \"4\"", "error", put("render.samples", "4")),
    # -- values out of range, references that do not resolve -------------------------------
    Case("values", "negative radius", "error", put("objects.0.radius", -1)),
    Case("values", "zero radius", "error", put("objects.0.radius", 0)),
    Case("values", "ior 0", "error", put("materials.m.ior", 0)),
    Case("values", "negative colour", "error", put("materials.m.diffuse", [0.5, -0.1, 0])),
    Case("values", "fov_y 180", "error", put("camera.fov_y", 180)),
    Case("values", "width 0", "error", put("camera.width", 0)),
    Case("values", "100,000 × 100,000 pixels", "error",
         lambda d: d["camera"].update(width=100_000, height=100_000)),
    Case("values", "16,000 × 16,000 (within limits, over the memory budget)", "error",
         lambda d: d["camera"].update(width=16_000, height=16_000)),
    Case("values", "undefined material", "error", put("objects.0.material", "gold")),
    Case("values", "triangle index out of range", "error", add_object(
        {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
         "triangles": [[0, 1, 3]]})),
    Case("values", "material index out of range", "error", add_object(
        {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
         "triangles": [[0, 1, 2]], "materials": ["m"], "material_indices": [1]})),
    Case("values", "mesh without triangles", "error", add_object(
        {"type": "mesh", "vertices": [[0, 0, 0]], "triangles": []})),
    Case("values", "zero plane normal", "error", put("objects.1.normal", [0, 0, 0])),
    Case("values", "up parallel to the view", "error",
         lambda d: d["camera"].update(eye=[0, 0, 5], target=[0, 0, 0], up=[0, 0, 1])),
    Case("values", "eye = target", "error", put("camera.target", [0, -5, 1.5])),
    Case("values", "both eye and position", "error", put("camera.position", [0, -5, 1])),
    Case("values", "clip_end < clip_start", "error",
         lambda d: d["camera"].update(clip_start=5, clip_end=1)),
    # -- numbers too large for float32 -------------------------------------------------------
    Case("numerics", "light power 1e308", "error", put("lights.0.power", 1e308)),
    Case("numerics", "colour 1e39", "error", put("materials.m.diffuse", 1e39)),
    Case("numerics", "a vertex at 1e19", "error", add_object(
        {"type": "mesh", "vertices": [[0, 0, 0], [1e19, 0, 0], [0, 1, 0]],
         "triangles": [[0, 1, 2]]})),
    Case("numerics", "radius 1e200", "error", put("objects.0.radius", 1e200)),
    Case("numerics", "up vector 1e308", "error", put("camera.up", [0, 0, 1e308])),
    Case("numerics", "centre at 1e13 (beyond ±1e12)", "error",
         put("objects.0.center", [1e13, 0, 0])),
    Case("numerics", "emission + world 3e38: radiance overflows", "error",
         lambda d: (d["materials"]["m"].update(emission=3e38, diffuse=1),
                    d.update(world={"color": 3e38}))),
    # -- render settings ---------------------------------------------------------------------
    Case("settings", "render.max_depth 1000", "error", put("render.max_depth", 1000)),
    Case("settings", "--max-depth 1000", "error", args=["--max-depth", "1000"]),
    Case("settings", "--samples 0", "error", args=["--samples", "0"]),
    Case("settings", "--samples 1000000", "error", args=["--samples", "1000000"]),
    Case("settings", "--area-samples 100000", "error", args=["--area-samples", "100000"]),
    Case("settings", "--adaptive 2", "error", args=["--adaptive", "2"]),
    Case("settings", "--adaptive nan", "error", args=["--adaptive", "nan"]),
    Case("settings", "--max-samples not above --samples", "error",
         args=["--adaptive", "0.1", "--samples", "4", "--max-samples", "4"]),
    Case("settings", "--threads -1", "error", args=["--threads", "-1"]),
    Case("settings", "--threads 1000 (capped at the cores)", "ok", args=["--threads", "1000"]),
    Case("settings", "--memory-limit 1K", "error", args=["--memory-limit", "1K"]),
    Case("settings", "--memory-limit lots", "error", args=["--memory-limit", "lots"]),
    Case("settings", "--preset best", "error", args=["--preset", "best"]),
    Case("settings", "--width 0", "error", args=["--width", "0"]),
    Case("settings", "--samples 1e3", "error", args=["--samples", "1e3"]),
    # -- generators ----------------------------------------------------------------------------
    Case("generators", "terrain resolution 100,000", "error",
         generated("terrain", resolution=100_000)),
    Case("generators", "terrain resolution 1", "error", generated("terrain", resolution=1)),
    Case("generators", "terrain octaves 1000", "error", generated("terrain", octaves=1000)),
    Case("generators", "uv_sphere segments 1,000,000", "error",
         generated("uv_sphere", segments=1_000_000)),
    Case("generators", "box of size 0", "error", generated("box", size=[0, 1, 1])),
    Case("generators", "generator \"teapot\"", "error", generated("teapot")),
    Case("generators", "unknown parameter", "error", generated("box", detail=3)),
    # -- outputs ---------------------------------------------------------------------------
    Case("outputs", "scene s.png rendered to -o s.png", "error", scene="s.png", output="s.png"),
    Case("outputs", "-o an existing folder", "error", output="adir",
         setup=lambda f: (f / "adir").mkdir()),
    Case("outputs", "-o with extension .jpg", "error", output="out.jpg"),
    Case("outputs", "-o under a regular file", "error", output="afile/out.png",
         setup=lambda f: (f / "afile").write_text("")),
    Case("outputs", "--linear out.png", "error", args=["--linear", "lin.png"]),
    Case("outputs", "--linear the same as -o", "error", output="o.npy",
         args=["--linear", "o.npy"]),
    Case("outputs", "-o a hard link to the scene", "error", output="hard.png",
         setup=lambda f: os.link(f / "scene.json", f / "hard.png")),
    Case("outputs", "-o in folders not made yet", "ok", output="new/dir/out.png"),
    # -- textures --------------------------------------------------------------------------
    Case("textures", "absolute path", "error", texture("/etc/hostname")),
    Case("textures", "../ out of the folder", "error", texture("../secret.png"),
         setup=in_subfolder, scene="scenes/scene.json"),
    Case("textures", "symlink out of the folder", "error", texture("link.png"),
         setup=in_subfolder, scene="scenes/scene.json"),
    Case("textures", "../ with --allow-outside-paths", "ok", texture("../secret.png"),
         setup=in_subfolder, scene="scenes/scene.json", args=["--allow-outside-paths"]),
    Case("textures", "missing file", "warning", texture("gone.png")),
    Case("textures", "text file named .png", "warning", texture("t.png"),
         setup=lambda f: (f / "t.png").write_text("hello")),
    Case("textures", "EPS named .png (never reaches Ghostscript)", "warning", texture("t.png"),
         setup=lambda f: (f / "t.png").write_bytes(b"%!PS-Adobe-3.0 EPSF-3.0\n")),
    Case("textures", "truncated PNG", "warning", texture("t.png"),
         setup=lambda f: (image(f / "t.png"), _truncate(f / "t.png", 40))),
    Case("textures", "PNG header claiming 32768²", "error", texture("t.png"),
         setup=lambda f: png_header(f / "t.png", 32768, 32768)),
    Case("textures", "PNG header claiming 9000²", "error", texture("t.png"),
         setup=lambda f: png_header(f / "t.png", 9000, 9000)),
    Case("textures", "JPEG named .png (name and content disagree)", "error", texture("t.png"),
         setup=lambda f: image(f / "t.png", "JPEG")),
    Case("textures", "OpenEXR with an infinite pixel", "error", texture("t.exr"),
         setup=lambda f: exr_with_inf(f / "t.exr")),
]


def _touch(path: Path) -> Path:
    path.write_text("")
    return path


def _truncate(path: Path, size: int) -> None:
    os.truncate(path, size)


def build(case: Case, folder: Path) -> Path:
    """Make the case's files in `folder`; returns the scene path to render."""
    folder.mkdir(parents=True, exist_ok=True)
    scene = folder / case.scene
    if case.text is not None or case.write_scene:
        scene.parent.mkdir(parents=True, exist_ok=True)
    if case.text is not None:
        scene.write_bytes(case.text if isinstance(case.text, bytes) else case.text.encode())
    elif case.write_scene:
        doc = json.loads(json.dumps(BASE))
        if case.change:
            case.change(doc)
        scene.write_text(json.dumps(doc))
    if case.setup:
        case.setup(folder)
    return scene


# -- running a case ----------------------------------------------------------------------------
HANG_SECONDS = 120
SAVE_BUNDLE = ("import sys, core\n"
               "try:\n    core.save_bundle(core.load_scene(sys.argv[1]), sys.argv[2])\n"
               "except core.SceneError as exc:\n"
               "    print(f'error: {exc}', file=sys.stderr)\n    sys.exit(2)\n")
# What each command runs, given the scene (or bundle) and the output.
COMMANDS = {
    "render": lambda scene, out: ["-m", "core", "render", scene, "-o", out, "--quiet"],
    "tiles": lambda scene, out: ["-m", "core", "distributed", scene, "--tiles", "2x1",
                                 "--in-process", "--quiet", "-o", out],
    "frames": lambda scene, out: ["-m", "core", "distributed", "--frames", scene,
                                  "--in-process", "--quiet", "-o", out],
    "save_bundle": lambda scene, out: ["-c", SAVE_BUNDLE, scene, out],
}


@dataclass
class Outcome:
    case: Case
    code: int
    message: str            # the first error: or warning: line, the case's folder elided
    traceback: bool
    wrote: bool
    hung: bool = False
    changed: list = field(default_factory=list)     # files of `keep` that did not come through
    mode: int | None = None                          # the output's mode afterwards
    expected_mode: int | None = None

    @property
    def verdict(self) -> str:
        """'as expected', or what went wrong."""
        if self.hung:
            return "HANG"
        if self.traceback:
            return "TRACEBACK"
        if self.changed:
            return f"DATA LOSS ({', '.join(self.changed)})"
        expect = self.case.expect
        if expect == "error" and (self.code != 2 or "error:" not in self.message):
            return "SILENT WRONG IMAGE" if self.code == 0 else f"exit {self.code}"
        if expect == "error" and self.wrote and "black" not in self.message:
            return "error, yet an image was written"
        if expect == "warning" and (self.code != 0 or not self.message.startswith("warning:")):
            return f"exit {self.code}, no warning"
        if expect == "ok" and (self.code != 0 or not self.wrote):
            return f"exit {self.code}"
        if self.expected_mode is not None and self.mode != self.expected_mode:
            return f"mode {self.mode:o}, not {self.expected_mode:o}"
        return "as expected"


def _written_marker(case: Case, out: Path) -> Path:
    """The file whose change shows that the command wrote its output."""
    return out / "bundle.json" if case.command == "save_bundle" else out


def _mtime(path: Path):
    try:
        return path.stat().st_mtime_ns if stat.S_ISREG(os.lstat(path).st_mode) else None
    except OSError:
        return None


def _snapshot(folder: Path, names) -> dict:
    """The bytes of each regular file named (None if it is not one), never opening a FIFO."""
    found = {}
    for name in names:
        path = folder / name
        try:
            found[name] = path.read_bytes() if stat.S_ISREG(os.lstat(path).st_mode) else None
        except OSError:
            found[name] = None
    return found


def _expected_mode(case: Case) -> int | None:
    if case.mode != "new":
        return case.mode
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _first_message(stderr: str, folder: Path) -> str:
    lines = stderr.splitlines()
    # argparse words its refusals "python -m core render: error: ...", after the usage line
    said = ([ln for ln in lines if ln.startswith("error:") or ": error: " in ln]
            or [ln for ln in lines if ln.startswith("warning:")] or lines[:1] or [""])
    message = said[0]
    if re.search(r"\d+ errors( \(.*\))?:$", message):   # then one per line: show the first
        message += " " + lines[lines.index(message) + 1].strip() + " …"
    return message.replace(f"{folder}/", "").replace(str(folder), ".")


def _address_space_limit(size: int | None):
    """A preexec_fn that puts the child under `ulimit -v size` (None: no limit)."""
    if size is None:
        return None
    import resource
    return lambda: resource.setrlimit(resource.RLIMIT_AS, (size, size))


def run_case(case: Case, folder: Path, root: Path) -> Outcome:
    import subprocess
    import sys
    scene = build(case, folder)
    out_text = os.path.join(folder, case.output)    # as given: a trailing '/' stays
    out = Path(out_text)
    marker = _written_marker(case, out)
    before, kept = _mtime(marker), _snapshot(folder, case.keep)
    argv = [sys.executable, *COMMANDS[case.command](str(scene), out_text), *case.args]
    try:
        run = subprocess.run(argv, cwd=folder, capture_output=True, text=True,
                             timeout=HANG_SECONDS, env={**os.environ, "PYTHONPATH": str(root)},
                             preexec_fn=_address_space_limit(case.address_space))
    except subprocess.TimeoutExpired:
        return Outcome(case, -1, f"(no answer in {HANG_SECONDS} s)", False, False, hung=True)
    after = _mtime(marker)
    changed = [name for name, data in _snapshot(folder, case.keep).items()
               if data != kept[name]]
    mode = (stat.S_IMODE(out.stat().st_mode) if case.mode is not None and out.is_file()
            else None)
    return Outcome(case, run.returncode, _first_message(run.stderr, folder),
                   "Traceback" in run.stderr, after is not None and after != before,
                   changed=changed, mode=mode, expected_mode=_expected_mode(case))
