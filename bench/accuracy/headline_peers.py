"""LuxCore's part of the accuracy headline's section (bench/accuracy/headline.py): how it
was set up, checked against Cycles and timed (or why not), and its error floor."""
from __future__ import annotations


def lux_floor(result: dict, spec) -> dict | None:
    """LuxCore's error floor against Whitted's reference: its error at its most samples.
    The table's levels below it are not reached (never extrapolated)."""
    lux = result.get("luxcore") or []
    if not lux:
        return None
    most = max(lux, key=lambda r: int(r["setting"]))
    lowest = min(r["rmse"] for r in lux)
    return {"spp": int(most["setting"]), "rmse": most["rmse"], "lowest": lowest,
            "below": [v for v in spec.levels if v < lowest]}


def luxcore_paragraph(result: dict, spec) -> list[str]:
    """How LuxCore was set up, checked and timed, or why it was not."""
    if result.get("luxcore_missing"):
        return [f"LuxCore: not in this run: {result['luxcore_missing']}."]
    check = result.get("luxcore_check")
    if check is None:
        return ["LuxCore: not in this run (this headline's settings give it no samples)."]
    cw, ch = check["size"]
    hl = check["highlights"]
    lines = [f"LuxCore {check['version']} (pyluxcore, PATHCPU) renders the same export "
             "(core.Scene), converted by `bench/peers/luxcore.py` into the Whitted domain "
             "(direct light at diffuse surfaces, specular paths to Whitted's depth, no "
             "diffuse bounces, no caustics; its docstring says how), one-pixel box filter, "
             "Sobol, no adaptive sampling, at "
             + ", ".join(r["setting"] for r in sorted(result.get("luxcore") or [],
                                                      key=lambda r: int(r["setting"])))
             + " samples per pixel. Each render is timed as a whole process, start to exit, "
             "as `bench/peers/peers.py` times it (Python, pyluxcore, the scene's conversion, "
             "LuxCore's parse and BVH, the render, writing the image): pyluxcore cannot share "
             "the Blender process (its TBB malloc proxy). What the converter could not map "
             "exactly: " + ("; ".join(check["notes"]) or "nothing in this scene") + ".", "",
             f"**Checked against Cycles before any timing:** at {cw}x{ch}, LuxCore at "
             f"{check['luxcore_spp']} spp (two seeds) against Cycles' Whitted-domain image at "
             f"{check['cycles_samples']} samples: RMSE {check['rmse']:.4f} (LuxCore's own "
             f"noise about {check['luxcore_noise']:.4f}; limit {check['threshold']:g}), mean "
             "LuxCore / Cycles per channel "
             + " / ".join(f"{v:.3f}" for v in check["mean_ratio"]) + ": "
             + ("passed." if check["passed"] else "**failed, so LuxCore was not timed.**")
             + " Whitted's normalised Blinn-Phong highlights, which LuxCore has no "
             "equivalent of, cost " + (f"RMSE {hl['rmse']:.4f} ({hl['how']})." if hl["materials"]
                                       else f"nothing here: {hl['how']} (RMSE 0).")]
    floor = lux_floor(result, spec)
    if floor:
        lines += ["", f"**LuxCore's error floor** against Whitted's reference, at its most "
                  f"samples ({floor['spp']} spp): RMSE {floor['rmse']:.4f}"
                  + (f" (lowest of its series {floor['lowest']:.4f})"
                     if floor["lowest"] < floor["rmse"] else "") + ". "
                  + ("Below it LuxCore's time is not reached, never extrapolated: "
                     + ", ".join(f"RMSE {v:g}" for v in floor["below"])
                     + " cannot be compared with LuxCore in this run."
                     if floor["below"] else "Every level of the table is above it.")]
    return lines
