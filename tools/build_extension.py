"""Build the Blender extension zips: fetch the wheels the manifest lists, then let
Blender's own `blender_ext.py` build one zip per platform and per Python, and validate
each of them.

    python tools/build_extension.py [--output-dir dist]

Blender 4.2-5.0 run Python 3.11 and 5.1+ run 3.13; a zip holding both lines' wheels would
pass 100 MB (llvmlite alone is 40-60 MB a wheel), so each Python gets zips of its own,
whose manifest carries that line's Blender range. blender_ext.py ships inside the bpy
wheel, so this needs the project's venv.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WHEEL_NAME = re.compile(r"(?P<name>[^-]+)-(?P<version>[^-]+)-(?P<py>cp\d+)-cp\d+-(?P<plat>.+)\.whl")
# Python tag -> (blender_version_min, blender_version_max: the first release not supported)
PYTHONS = {"cp311": ("4.2.0", "5.1.0"), "cp313": ("5.1.0", None)}
MAX_ZIP_MIB = 100
# Never copied into a staging folder: not part of the extension, or large.
NOT_STAGED = {".git", ".venv", ".venv313", "out", "dist", "wheels", "tests", "bench", "docs",
              "__pycache__", ".pytest_cache"}


def blender_ext() -> Path:
    base = Path(sysconfig.get_paths()["platlib"]) / "bpy"
    found = sorted(base.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not found:
        sys.exit(f"blender_ext.py not found under {base}; is the bpy wheel installed?")
    return found[-1]


def wheel_python(entry: str) -> str:
    m = WHEEL_NAME.fullmatch(Path(entry).name)
    if m is None:
        sys.exit(f"blender_manifest.toml: cannot read wheel name {Path(entry).name!r}")
    return m["py"]


def fetch_wheels(manifest: dict) -> None:
    for entry in manifest["wheels"]:
        target = ROOT / entry
        if target.exists():
            continue
        m = WHEEL_NAME.fullmatch(target.name)
        platform = m["plat"].split(".")[-1]
        python = f"{m['py'][2]}.{m['py'][3:]}"
        subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
                        "--only-binary=:all:", "--platform", platform, "--python-version",
                        python, "--dest", str(target.parent),
                        f"{m['name']}=={m['version']}"], check=True)
        if not target.exists():
            sys.exit(f"pip did not produce {target.name}")


def manifest_for(text: str, manifest: dict, python: str) -> str:
    """The manifest text with only `python`'s wheels and that Blender line's range."""
    low, high = PYTHONS[python]
    wheels = [w for w in manifest["wheels"] if wheel_python(w) == python]
    listed = "wheels = [\n" + "".join(f'  "{w}",\n' for w in wheels) + "]"
    text = re.sub(r"(?ms)^wheels = \[.*?^\]", lambda _: listed, text)
    version = f'blender_version_min = "{low}"'
    if high:
        version += f'\nblender_version_max = "{high}"'
    return re.sub(r'(?m)^blender_version_min = ".*"$', lambda _: version, text)


def stage(python: str, text: str, manifest: dict, where: Path) -> Path:
    """A copy of the extension's source with `python`'s manifest and wheels (hard links)."""
    folder = where / python
    shutil.copytree(ROOT, folder, ignore=lambda d, names: [n for n in names if n in NOT_STAGED
                                                          or n.startswith(".venv")])
    (folder / "blender_manifest.toml").write_text(manifest_for(text, manifest, python))
    (folder / "wheels").mkdir()
    for entry in manifest["wheels"]:
        if wheel_python(entry) == python:
            os.link(ROOT / entry, folder / entry)
    return folder


def build(python: str, source: Path, out: Path, run, manifest: dict) -> list[Path]:
    built = source.parent / f"built-{python}"
    built.mkdir()
    run("validate", str(source))
    run("build", "--source-dir", str(source), "--output-dir", str(built), "--split-platforms")
    stem = f"{manifest['id']}-{manifest['version']}"
    zips = []
    for z in sorted(built.glob(f"{stem}-*.zip")):
        platform = z.name[len(stem) + 1:]
        target = out / f"{stem}-py{python[2:]}-{platform}"
        shutil.move(z, target)
        zips.append(target)
    return zips


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output-dir", default=str(ROOT / "dist"))
    args = parser.parse_args()
    text = (ROOT / "blender_manifest.toml").read_text()
    manifest = tomllib.loads(text)
    fetch_wheels(manifest)
    tool = blender_ext()
    out = Path(args.output_dir)
    out.mkdir(parents=True, exist_ok=True)

    def run(*args):
        done = subprocess.run([sys.executable, str(tool), *args], capture_output=True,
                              text=True)
        if done.returncode:
            sys.exit(f"blender_ext.py {args[0]} failed:\n{done.stdout}{done.stderr}")
    run("validate", str(ROOT))
    zips = []
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        for python in PYTHONS:
            zips += build(python, stage(python, text, manifest, Path(tmp)), out, run, manifest)
    expected = len(manifest["platforms"]) * len(PYTHONS)
    if len(zips) != expected:
        sys.exit(f"expected {expected} zips (platforms x Pythons), got {[z.name for z in zips]}")
    for z in zips:
        run("validate", str(z))
        size = z.stat().st_size / 2**20
        print(f"built {z.relative_to(ROOT) if z.is_relative_to(ROOT) else z} ({size:.1f} MiB)")
        if size >= MAX_ZIP_MIB:
            sys.exit(f"{z.name} is {size:.0f} MiB, over the {MAX_ZIP_MIB} MiB limit")


if __name__ == "__main__":
    main()
