"""Bad paths and bad bundles for bench/robustness/robustness.py: every path a command reads or
writes (core/io/pathcheck.py), `python -m core distributed` held to `render`'s checks, and
bundles as untrusted input (core/io/bundle.py). Cases as in bench/robustness/bad_inputs.py;
`keep` names the files that must come through unchanged.
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import struct
import zipfile
from pathlib import Path

from bench.robustness.bad_inputs import BASE, Case, image, put, texture

LONG_NAME = "x" * 300
LONG_PATH = "d/" * 2100


def world(path: str):
    return put("world", {"texture": {"path": path}})


def both(*changes):
    def change(doc):
        for c in changes:
            c(doc)
    return change


def textures_there(folder: Path) -> None:
    """t.png (the material's) and w.png, w.npy (the world's) in the case's folder."""
    import numpy as np
    image(folder / "t.png")
    image(folder / "w.png")
    np.save(folder / "w.npy", np.full((2, 4, 3), 0.25, np.float32))


def loop(folder: Path) -> None:
    (folder / "loop").symlink_to(folder / "loop")


def fifo(name: str):
    return lambda folder: os.mkfifo(folder / name)


def mkdir(name: str):
    return lambda folder: (folder / name).mkdir()


def existing_output(mode: int):
    def setup(folder):
        (folder / "out.png").write_bytes(b"old")
        (folder / "out.png").chmod(mode)
    return setup


# -- bundles -----------------------------------------------------------------------------------
def bundle_with(tamper=None, name: str = "b.whitted", frame: int = 1):
    """A setup: BASE with the texture t.png and a triangle (so that arrays.npz has members)
    saved as the bundle `name`, then tampered with."""
    def setup(folder):
        import core
        image(folder / "t.png")
        doc = json.loads(json.dumps(BASE))
        doc["materials"]["m"]["texture"] = {"type": "image", "path": "t.png"}
        doc["objects"].append({"type": "mesh", "vertices": [[-2, 1, 0], [2, 1, 0], [0, 1, 2]],
                               "triangles": [[0, 1, 2]], "material": "m"})
        (folder / "scene.json").write_text(json.dumps(doc))
        bundle = core.save_bundle(core.load_scene(folder / "scene.json"), folder / name,
                                  frame=frame)
        if tamper:
            tamper(bundle)
    return setup


def manifest(bundle: Path) -> dict:
    return json.loads((bundle / "bundle.json").read_text())


def edit_manifest(change):
    def tamper(bundle):
        doc = manifest(bundle)
        change(doc)
        (bundle / "bundle.json").write_text(json.dumps(doc))
    return tamper


def record(bundle: Path, name: str) -> None:
    """Put `name`'s true size and hash in the manifest, as a forger would."""
    data = (bundle / name).read_bytes()
    edit_manifest(lambda d: d["files"].update(
        {name: {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}}))(bundle)


def texture_member(bundle: Path) -> str:
    return next(n for n in manifest(bundle)["files"] if n.startswith("textures/"))


def member_outside(name: str):
    """A manifest entry `name` with the true size and hash of the secret it points at."""
    def tamper(bundle):
        secret = bundle.parent / "secret.txt"
        secret.write_text("private")
        target = Path(name) if name.startswith("/") else bundle / name
        data = target.read_bytes()
        edit_manifest(lambda d: d["files"].update(
            {name: {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}}))(bundle)
    return tamper


def member_symlink_out(bundle: Path) -> None:
    (bundle.parent / "secret.png").write_bytes(b"private")
    name = texture_member(bundle)
    (bundle / name).unlink()
    (bundle / name).symlink_to(bundle.parent / "secret.png")
    record(bundle, name)


def textures_symlink_out(bundle: Path) -> None:
    (bundle / "textures").rename(bundle.parent / "elsewhere")
    (bundle / "textures").symlink_to(bundle.parent / "elsewhere")


def zip_sizes_claimed(size: int):
    """Every member of arrays.npz claims `size` bytes in the zip's central directory."""
    def tamper(bundle):
        data = bytearray((bundle / "arrays.npz").read_bytes())
        at = data.find(b"PK\x01\x02")
        while at >= 0:
            data[at + 24:at + 28] = struct.pack("<I", size)
            at = data.find(b"PK\x01\x02", at + 4)
        (bundle / "arrays.npz").write_bytes(bytes(data))
        record(bundle, "arrays.npz")
    return tamper


def npy_header_claims(bundle: Path) -> None:
    """A sound zip (its CRCs right) whose vertices' .npy header claims 10⁹ rows."""
    import numpy as np
    path = bundle / "arrays.npz"
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                  "shape": (1_000_000_000, 3)})
    members["mesh0.vertices.npy"] = header.getvalue() + bytes(96)
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)
    record(bundle, "arrays.npz")


def sparse_arrays(listed: bool):
    def tamper(bundle):
        os.truncate(bundle / "arrays.npz", 8 * 2**30)
        if listed:
            edit_manifest(lambda d: d["files"]["arrays.npz"].update(bytes=8 * 2**30))(bundle)
    return tamper


def arrays_not_a_zip(bundle: Path) -> None:
    (bundle / "arrays.npz").write_bytes(b"\x93NUMPY not a zip at all")
    record(bundle, "arrays.npz")


def fifo_manifest(bundle: Path) -> None:
    (bundle / "bundle.json").unlink()
    os.mkfifo(bundle / "bundle.json")


def unlisted_texture(bundle: Path) -> None:
    image(bundle / "extra.png")
    doc = json.loads((bundle / "scene.json").read_text())
    doc["materials"]["m"]["texture"]["path"] = "extra.png"
    (bundle / "scene.json").write_text(json.dumps(doc))
    record(bundle, "scene.json")


def planted_link(bundle: Path) -> None:
    (bundle.parent / "victim.txt").write_text("precious")
    (bundle / "scene.json").unlink()
    (bundle / "scene.json").symlink_to(bundle.parent / "victim.txt")


def user_files(bundle: Path) -> None:
    (bundle / "notes.txt").write_text("mine")
    (bundle / "textures" / "my.png").write_text("mine too")


def foreign_manifest(folder: Path) -> None:
    """A folder of a user's, with a bundle.json of another program's."""
    (folder / "b.whitted").mkdir()
    (folder / "b.whitted" / "bundle.json").write_text('{"files": {"scene.json": {}}}')
    (folder / "b.whitted" / "scene.json").write_text("mine")


def foreign_folder(folder: Path) -> None:
    """scene.json for save_bundle, and b.whitted a user's folder with another program's
    bundle.json."""
    bundle_with(name="other.whitted")(folder)
    foreign_manifest(folder)


def two_frames_one(folder: Path) -> None:
    bundle_with(name="a.whitted")(folder)
    bundle_with(name="b.whitted")(folder)


BUNDLE = dict(command="frames", scene="b.whitted", write_scene=False)
SAVE = dict(command="save_bundle", output="b.whitted", write_scene=False)
TILES = dict(command="tiles")

PATH_CASES = [
    # -- paths read: the scene file ----------------------------------------------------------
    Case("paths", "scene a FIFO (never opened)", "error", scene="scene.json", write_scene=False,
         setup=fifo("scene.json")),
    Case("paths", "scene /dev/zero", "error", scene="/dev/zero", write_scene=False),
    Case("paths", "scene a symlink loop", "error", scene="loop", write_scene=False, setup=loop),
    Case("paths", "scene name of 300 bytes", "error", scene=f"{LONG_NAME}.json",
         write_scene=False),
    Case("paths", "scene path of 4,200 bytes", "error", scene=f"{LONG_PATH}s.json",
         write_scene=False),
    Case("paths", "scene inside a symlink loop", "error", scene="loop/s.json", write_scene=False,
         setup=loop),
    # -- textures ------------------------------------------------------------------------------
    Case("paths", "texture a FIFO", "error", texture("p.png"), setup=fifo("p.png")),
    Case("paths", "world texture a FIFO", "error", world("p.png"), setup=fifo("p.png")),
    Case("paths", "texture /dev/zero (--allow-outside-paths)", "error", texture("/dev/zero"),
         args=["--allow-outside-paths"]),
    Case("paths", "texture through a symlink loop", "error", texture("loop/t.png"), setup=loop),
    Case("paths", "world texture through a symlink loop", "error", world("loop/t.png"),
         setup=loop),
    Case("paths", "texture name of 300 bytes", "error", texture(f"{LONG_NAME}.png")),
    Case("paths", "texture a folder (read alike with missing)", "warning", texture("d.png"),
         setup=mkdir("d.png")),
    # -- paths written -------------------------------------------------------------------------
    Case("paths", "-o the material texture", "error", texture("t.png"), output="t.png",
         setup=textures_there, keep=("t.png",)),
    Case("paths", "-o the world texture", "error", world("w.png"), output="w.png",
         setup=textures_there, keep=("w.png",)),
    Case("paths", "--linear the world texture", "error", world("w.npy"), setup=textures_there,
         args=["--linear", "w.npy"], keep=("w.npy",)),
    Case("paths", "-o a folder named adir.png", "error", output="adir.png",
         setup=mkdir("adir.png")),
    Case("paths", "-o ending in '/'", "error", output="out.png/"),
    Case("paths", "-o inside a symlink loop", "error", output="loop/out.png", setup=loop),
    Case("paths", "-o name of 300 bytes", "error", output=f"{LONG_NAME}.png"),
    Case("paths", "-o path of 4,200 bytes", "error", output=f"{LONG_PATH}out.png"),
    Case("paths", "-o /proc/x.png", "error", output="/proc/x.png"),
    Case("paths", "-o a new file: 0666 less the umask", "ok", mode="new"),
    Case("paths", "-o over a 0640 file: stays 0640", "ok", setup=existing_output(0o640),
         mode=0o640),
    # -- distributed: render's checks --------------------------------------------------------
    Case("distributed", "tiles, a sound scene", "ok", **TILES),
    Case("distributed", "tiles, -o, --linear, --passes new: the umask", "ok", mode="new",
         args=["--linear", "l.npy", "--passes", "p.npz"], **TILES),
    Case("distributed", "-o its own scene file", "error", scene="s.png", output="s.png",
         keep=("s.png",), **TILES),
    Case("distributed", "-o the material texture", "error", texture("t.png"), output="t.png",
         setup=textures_there, keep=("t.png",), **TILES),
    Case("distributed", "--linear the world texture", "error", world("w.npy"),
         setup=textures_there, args=["--linear", "w.npy"], keep=("w.npy",), **TILES),
    Case("distributed", "--passes a texture named t.npz", "error", texture("t.npz"),
         setup=lambda f: image(f / "t.npz"), args=["--passes", "t.npz"], keep=("t.npz",),
         **TILES),
    Case("distributed", "--timeout nan", "error", args=["--timeout", "nan"], **TILES),
    Case("distributed", "--timeout -1", "error", args=["--timeout", "-1"], **TILES),
    Case("distributed", "-o /proc/x.png", "error", output="/proc/x.png", **TILES),
    Case("distributed", "-o a folder named adir.png", "error", output="adir.png",
         setup=mkdir("adir.png"), **TILES),
    Case("distributed", "--passes a folder named adir.npz", "error", setup=mkdir("adir.npz"),
         args=["--passes", "adir.npz"], **TILES),
    Case("distributed", "--passes p.png", "error", args=["--passes", "p.png"], **TILES),
    Case("distributed", "--linear x.png", "error", args=["--linear", "x.png"], **TILES),
    Case("distributed", "--width 0", "error", args=["--width", "0"], **TILES),
    Case("distributed", "scene a FIFO", "error", scene="scene.json", write_scene=False,
         setup=fifo("scene.json"), **TILES),
    Case("distributed", "-o inside a symlink loop", "error", output="loop/out.png",
         setup=loop, **TILES),
    Case("distributed", "-o name of 300 bytes", "error", output=f"{LONG_NAME}.png", **TILES),
    Case("distributed", "texture ../ (the flag's hint is there)", "ok",
         texture("../secret.png"), scene="scenes/scene.json", args=["--allow-outside-paths"],
         setup=lambda f: image(f / "secret.png"), **TILES),
    # -- bundles: untrusted input ------------------------------------------------------------
    Case("bundles", "a sound bundle", "ok", setup=bundle_with(), **BUNDLE),
    Case("bundles", "manifest without files", "error",
         setup=bundle_with(edit_manifest(lambda d: d.pop("files"))), **BUNDLE),
    Case("bundles", "manifest a list", "error",
         setup=bundle_with(lambda b: (b / "bundle.json").write_text("[]")), **BUNDLE),
    Case("bundles", "manifest \"abc\"", "error",
         setup=bundle_with(lambda b: (b / "bundle.json").write_text('"abc"')), **BUNDLE),
    Case("bundles", "frame [1]", "error",
         setup=bundle_with(edit_manifest(lambda d: d.update(frame=[1]))), **BUNDLE),
    Case("bundles", "frame 10**300", "error",
         setup=bundle_with(edit_manifest(lambda d: d.update(frame=10**300))), **BUNDLE),
    Case("bundles", "frame \"abc\"", "error",
         setup=bundle_with(edit_manifest(lambda d: d.update(frame="abc"))), **BUNDLE),
    Case("bundles", "five errors at once", "error", setup=bundle_with(edit_manifest(
        lambda d: d.update(frame="abc", triangles=-1, extra=1,
                           files={**d["files"], "../x": {}, "scene.json": {"bytes": 1}}))),
         **BUNDLE),
    Case("bundles", "member ../secret.txt (its true hash)", "error",
         setup=bundle_with(member_outside("../secret.txt")), keep=("secret.txt",), **BUNDLE),
    Case("bundles", "member /etc/hostname (its true hash)", "error",
         setup=bundle_with(member_outside("/etc/hostname")), **BUNDLE),
    Case("bundles", "a texture member a symlink out", "error",
         setup=bundle_with(member_symlink_out), keep=("secret.png",), **BUNDLE),
    Case("bundles", "textures/ a symlink out", "error", setup=bundle_with(textures_symlink_out),
         **BUNDLE),
    Case("bundles", "zip members claiming 4 GB each", "error",
         setup=bundle_with(zip_sizes_claimed(0xF0000000)), **BUNDLE),
    Case("bundles", ".npy header claiming 10⁹ rows", "error",
         setup=bundle_with(npy_header_claims), **BUNDLE),
    Case("bundles", "arrays.npz 8 GB sparse, manifest unchanged", "error",
         setup=bundle_with(sparse_arrays(listed=False)), **BUNDLE),
    Case("bundles", "arrays.npz 8 GB sparse, listed as such", "error",
         setup=bundle_with(sparse_arrays(listed=True)), **BUNDLE),
    Case("bundles", "arrays.npz not a zip (its true hash)", "error",
         setup=bundle_with(arrays_not_a_zip), **BUNDLE),
    Case("bundles", "bundle.json a FIFO", "error", setup=bundle_with(fifo_manifest), **BUNDLE),
    Case("bundles", "a texture the manifest does not list", "error",
         setup=bundle_with(unlisted_texture), **BUNDLE),
    Case("bundles", "--passes the bundle's arrays.npz", "error", setup=bundle_with(),
         args=["--passes", "b.whitted/arrays.npz"], keep=("b.whitted/arrays.npz",), **BUNDLE),
    Case("bundles", "two bundles of frame 1 to one -o", "error", scene="*.whitted",
         write_scene=False, command="frames", setup=two_frames_one, output="f_####.png"),
    Case("bundles", "--timeout nan with --frames", "error", setup=bundle_with(),
         args=["--timeout", "nan"], **BUNDLE),
    # -- save_bundle: what it may touch --------------------------------------------------------
    Case("bundles", "save_bundle over its bundle: a user's files stay", "ok",
         setup=bundle_with(user_files), keep=("b.whitted/notes.txt", "b.whitted/textures/my.png"),
         **SAVE),
    Case("bundles", "save_bundle over a planted symlink", "ok", setup=bundle_with(planted_link),
         keep=("victim.txt",), **SAVE),
    Case("bundles", "save_bundle into a folder with a foreign bundle.json", "error",
         setup=foreign_folder,
         keep=("b.whitted/scene.json", "b.whitted/bundle.json"), **SAVE),
    Case("bundles", "save_bundle into a regular file", "error",
         setup=lambda f: (bundle_with(name="other.whitted")(f), (f / "b.whitted").write_text("x")),
         keep=("b.whitted",), **SAVE),
]

