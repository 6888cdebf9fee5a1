"""Render the bundled scenes with another checkout of Whitted (an older commit, say) and with
this one, each in its own process, and print how far apart the images are after sRGB.

    git worktree add --detach /tmp/old 97d6709
    .venv/bin/python bench/performance/same_images.py /tmp/old           # 480x270, 4 samples
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENES = ("three_spheres", "glass_stack", "terrain")
RENDER = """
import sys, json
import numpy as np
sys.path.insert(0, sys.argv[1])
import core
for name in sys.argv[3].split(","):
    scene = core.load_scene(f"{sys.argv[1]}/scenes/{name}.json")
    scene.camera = scene.camera.with_resolution(480, 270)
    result = core.render(scene, core.RenderSettings(samples=4, threads=2))
    np.save(f"{sys.argv[2]}/{name}.npy", result.image)
    print(json.dumps({name: result.stats["rays"]}))
"""


def render_all(checkout: Path, out: Path) -> list[dict]:
    out.mkdir()
    done = subprocess.run([sys.executable, "-c", RENDER, str(checkout), str(out),
                           ",".join(SCENES)], capture_output=True, text=True, check=True,
                          cwd=checkout)
    return [json.loads(line) for line in done.stdout.splitlines()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout's root folder")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from core.scene.image import linear_to_srgb
    with tempfile.TemporaryDirectory() as tmp:
        theirs = render_all(args.other.resolve(), Path(tmp) / "other")
        ours = render_all(ROOT, Path(tmp) / "this")
        for name, a_rays, b_rays in zip(SCENES, theirs, ours):
            a = np.load(Path(tmp) / "other" / f"{name}.npy")
            b = np.load(Path(tmp) / "this" / f"{name}.npy")
            d = np.abs(linear_to_srgb(a[..., :3]) - linear_to_srgb(b[..., :3])).max(axis=-1)
            print(f"{name}: largest sRGB difference {255 * d.max():.3f}/255, "
                  f"{int((d > 1 / 255).sum())} pixels over 1/255, linear "
                  f"{np.abs(a - b).max():.3g}; same rays: {a_rays == b_rays}")


if __name__ == "__main__":
    main()
