"""LuxCore's set-up (bench/peers/luxcore.py) checked against Whitted's own converged image
of the same bundled scene, before peers.py times it.

Three variants of each scene:
- matched: what both model alike. Highlights off (LuxCore has none), the world black (the
  world lights LuxCore's diffuse surfaces with shadows, Whitted's with an unshadowed
  ambient term of their ambient albedo), glass shadows opaque on both sides. What is left
  to differ is noise, anti-aliasing, tessellation and how each offsets its rays: this is
  the check of the units, the depths, the materials, the camera and the geometry.
- filtered: matched, with glass shadows filtered on both sides (LuxCore's shadow
  transparency is one colour per crossing, Whitted's follows Fresnel); scenes with glass.
- full: the scene as peers.py renders it, Whitted with its defaults, LuxCore as luxcore.py
  maps it; the same LuxCore image is also held to Whitted's without highlights, so that
  what the highlights weigh and what the world light's model weighs show apart.

Errors are RMSE after sRGB encoding (bench/common/metrics.py), ratios are the mean of
LuxCore's linear image over Whitted's per channel, as they are and clipped to 1 (a
highlight of radiance 30 on a few pixels outweighs the rest of a linear mean). LuxCore renders twice with different
seeds in its own process (luxcore.py's worker); the error of their mean from noise alone is
estimated as half the RMSE between the two.

    .venv/bin/python bench/peers/luxcore_check.py                      # 480x270, every scene
    .venv/bin/python bench/peers/luxcore_check.py --scenes glass_stack --lux-spp 512
"""
from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.common.metrics import rmse  # noqa: E402
from bench.peers.luxcore import render_process  # noqa: E402
from bench.peers.scenes import SCENES, load  # noqa: E402
from core.scene.image import write_image  # noqa: E402

VARIANTS = ("matched", "filtered", "full")


def variant(scene: core.Scene, which: str) -> tuple[core.Scene, str]:
    """The scene for one variant and the glass shadows both sides use."""
    if which == "full":
        return scene, "filtered"
    scene = copy.deepcopy(scene)
    for m in scene.materials:
        m.specular = np.zeros(3)
    scene.world.color = np.zeros(3)
    return scene, ("filtered" if which == "filtered" else "opaque")


def has_glass(scene: core.Scene) -> bool:
    return any(np.any(m.transmit > 0) for m in scene.materials)


def no_highlights(scene: core.Scene) -> core.Scene:
    scene = copy.deepcopy(scene)
    for m in scene.materials:
        m.specular = np.zeros(3)
    return scene


def whitted(scene: core.Scene, defaults: dict, samples: int, shadows: str) -> np.ndarray:
    settings = core.RenderSettings(**{**defaults, "samples": samples, "threads": 2,
                                      "transmissive_shadows": shadows,
                                      "adaptive_threshold": 0.0})
    return core.render(scene, settings).image[..., :3]


def luxcore(scene: core.Scene, defaults: dict, spp: int, shadows: str,
            seed: int) -> tuple[np.ndarray, dict]:
    """LuxCore's image, rendered by luxcore.py's worker in a process of its own."""
    depth = defaults.get("max_depth", core.RenderSettings().max_depth)
    image, info, _ = render_process(scene, depth, spp=spp, shadows=shadows, seed=seed)
    return image, info


def sheet(images: list[np.ndarray], path: Path) -> None:
    """Side by side, linear images with the absolute difference ×4 of the first two last."""
    diff = np.clip(np.abs(images[1] - images[0]) * 4, 0, 1)
    row = np.concatenate([*images, diff], axis=1)
    write_image(np.concatenate([row, np.ones(row.shape[:2] + (1,))], -1).astype(np.float32), path)


def ratio(image: np.ndarray, reference: np.ndarray, clip: bool = False) -> list[float]:
    """Mean of `image` over mean of `reference`, per channel (linear; clipped to [0, 1],
    what a display shows, when `clip`)."""
    if clip:
        image, reference = np.clip(image, 0, 1), np.clip(reference, 0, 1)
    return (image.reshape(-1, 3).mean(0) / reference.reshape(-1, 3).mean(0)).tolist()


def check(name: str, which: str, w: int, h: int, lux_spp: int, whitted_spp: int,
          pictures: Path) -> dict | None:
    base, defaults = load(name, w, h)
    if which == "filtered" and not has_glass(base):
        return None
    scene, shadows = variant(base, which)
    start = time.perf_counter()
    ref = whitted(scene, defaults, whitted_spp, shadows)
    t_w = time.perf_counter() - start
    a, info = luxcore(scene, defaults, max(1, lux_spp // 2), shadows, 1)
    b, _ = luxcore(scene, defaults, max(1, lux_spp // 2), shadows, 2)
    lux = (a + b) / 2
    row = {"scene": name, "variant": which, "against": "Whitted", "rmse": rmse(lux, ref),
           "noise": rmse(a, b) / 2, "ratio": ratio(lux, ref),
           "ratio_clipped": ratio(lux, ref, clip=True),
           "lux_spp": 2 * info["spp"], "whitted_spp": whitted_spp,
           "whitted_s": t_w, "notes": info["notes"]}
    rows = [row]
    if which == "full":
        # The same LuxCore image against Whitted's without its highlights: what is left
        # is the world light (shadowed in LuxCore, an unshadowed ambient term in Whitted)
        # and the glass shadows' Fresnel.
        bare = whitted(no_highlights(scene), defaults, whitted_spp, shadows)
        row["highlights"] = rmse(bare, ref)
        rows.append({**row, "against": "Whitted without highlights", "rmse": rmse(lux, bare),
                     "ratio": ratio(lux, bare), "ratio_clipped": ratio(lux, bare, clip=True),
                     "highlights": None})
    pictures.mkdir(parents=True, exist_ok=True)
    sheet([ref, lux], pictures / f"luxcore-{name}-{which}.png")
    return rows


def table(rows: list[dict]) -> list[str]:
    lines = ["| scene | variant | LuxCore against | RMSE (sRGB) | of which LuxCore's noise "
             "(est.) | mean ratio R / G / B | clipped to 1 | highlights alone (Whitted) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        hl = f"{r['highlights']:.4f}" if r.get("highlights") is not None else "–"
        lines.append(f"| {r['scene']} | {r['variant']} | {r['against']} | {r['rmse']:.4f} | "
                     f"{r['noise']:.4f} | " + " / ".join(f"{x:.3f}" for x in r["ratio"])
                     + " | " + " / ".join(f"{x:.3f}" for x in r["ratio_clipped"])
                     + f" | {hl} |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=270)
    ap.add_argument("--lux-spp", type=int, default=256, help="LuxCore's, over both seeds")
    ap.add_argument("--whitted-spp", type=int, default=64)
    ap.add_argument("--scenes", nargs="*", default=list(SCENES), choices=SCENES)
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--pictures", type=Path, default=ROOT / "out" / "luxcore-check")
    ap.add_argument("--json", type=Path, default=None, help="the rows, as JSON")
    args = ap.parse_args()
    rows = []
    for name in args.scenes:
        for which in args.variants:
            found = check(name, which, args.width, args.height, args.lux_spp,
                          args.whitted_spp, args.pictures)
            for row in found or []:
                rows.append(row)
                print(json.dumps(row), flush=True)
    print("\n".join(table(rows)))
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
