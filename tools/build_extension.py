"""Build the Blender extension zips: fetch the wheels the manifest lists, then let
Blender's own `blender_ext.py` build one zip per platform and validate each of them.

    python tools/build_extension.py [--output-dir dist]

blender_ext.py ships inside the bpy wheel, so this needs the project's venv.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WHEEL_NAME = re.compile(r"(?P<name>[^-]+)-(?P<version>[^-]+)-(?P<py>cp\d+)-cp\d+-(?P<plat>.+)\.whl")


def blender_ext() -> Path:
    base = Path(sysconfig.get_paths()["platlib"]) / "bpy"
    found = sorted(base.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not found:
        sys.exit(f"blender_ext.py not found under {base}; is the bpy wheel installed?")
    return found[-1]


def fetch_wheels(manifest: dict) -> None:
    for entry in manifest["wheels"]:
        target = ROOT / entry
        if target.exists():
            continue
        m = WHEEL_NAME.fullmatch(target.name)
        if m is None:
            sys.exit(f"blender_manifest.toml: cannot read wheel name {target.name!r}")
        platform = m["plat"].split(".")[-1]
        python = f"{m['py'][2]}.{m['py'][3:]}"
        subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
                        "--only-binary=:all:", "--platform", platform, "--python-version",
                        python, "--dest", str(target.parent),
                        f"{m['name']}=={m['version']}"], check=True)
        if not target.exists():
            sys.exit(f"pip did not produce {target.name}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output-dir", default=str(ROOT / "dist"))
    args = parser.parse_args()
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    fetch_wheels(manifest)
    tool = blender_ext()
    out = Path(args.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    run = lambda *a: subprocess.run([sys.executable, str(tool), *a], check=True)
    run("validate", str(ROOT))
    run("build", "--source-dir", str(ROOT), "--output-dir", str(out), "--split-platforms")
    zips = sorted(out.glob(f"{manifest['id']}-{manifest['version']}-*.zip"))
    if len(zips) != len(manifest["platforms"]):
        sys.exit(f"expected one zip per platform {manifest['platforms']}, got "
                 f"{[z.name for z in zips]}")
    for z in zips:
        run("validate", str(z))
        print(f"built {z.relative_to(ROOT) if z.is_relative_to(ROOT) else z} "
              f"({z.stat().st_size / 2**20:.1f} MiB)")


if __name__ == "__main__":
    main()
