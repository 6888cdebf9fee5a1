"""Highlights of lamps on rough metal against Cycles' direct light (issue 22, item 7).

A rough metallic Principled plane under a point light or a sun, and nothing else: no
world, so what either engine shows is the plane's GGX lobe lit by the lamp. Before,
Whitted drew these highlights with a Blinn-Phong fit of the lobe and came out 0.73× of
Cycles on a rough metal floor; now both evaluate one GGX lobe (with Cycles' default
Multiscatter GGX compensated, core/reference/microfacet.py).

Measured with the bpy 4.5 wheel (2 shared cores, one run; mean Whitted / Cycles, Whitted
at 16 samples, Cycles at 256): point 1.010 / 0.991 / 0.995 and sun 0.999 / 0.999 / 0.999 at
roughness 0.2 / 0.5 / 0.8 with Multiscatter GGX, single-scatter GGX the same to 0.001; at
most 1.6 % of pixels (the point light's highlight at roughness 0.5) off by more than 0.016
after sRGB.
"""
import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, node_material, render_pixels,
                             to_display, use_cycles_in_whitted_domain)

MEAN_TOL = 0.03       # the ratios above are within 1 %: 3 % leaves room for sampling noise
PIXEL_TOL = 0.03      # share of pixels off by more than 0.016 after sRGB (measured ≤ 1.6 %)


def rough_metal_floor(sc, roughness, distribution):
    mat = node_material("floor", "ShaderNodeBsdfPrincipled", Metallic=1.0,
                        Roughness=roughness, **{"Base Color": (0.9, 0.6, 0.3, 1.0)})
    mat.node_tree.nodes["Principled BSDF"].distribution = distribution
    add_plane(40.0, material=mat)
    add_camera(sc, (0.0, -5.0, 3.0), (0.0, 0.5, 0.0), lens=35)
    sc.render.resolution_x, sc.render.resolution_y = 64, 48


def lamp(sc, kind):
    if kind == "POINT":
        add_light(sc, "POINT", (0.3, 1.5, 1.2), 150.0, shadow_soft_size=0.0)
    else:
        # Towards the camera, so that its mirror direction falls inside the frame.
        add_light(sc, "SUN", (0, 0, 5), 3.0, target=(0.0, -1.6, 0.0), angle=0.0)


def compare(sc, tmp_path):
    sc.whitted.samples = 16
    ours = render_pixels(sc, tmp_path, "whitted")[..., :3]
    use_cycles_in_whitted_domain(sc, 256)
    theirs = render_pixels(sc, tmp_path, "cycles")[..., :3]
    sc.render.engine = "WHITTED"
    assert theirs.mean() > 1e-3, "the Cycles reference is black: the test scene is broken"
    off = np.abs(to_display(ours) - to_display(theirs)).max(axis=2) > 0.016
    return ours.mean() / theirs.mean(), off.mean()


@pytest.mark.parametrize("distribution", ["MULTI_GGX", "GGX"])
@pytest.mark.parametrize("kind", ["POINT", "SUN"])
@pytest.mark.parametrize("roughness", [0.2, 0.5, 0.8])
def test_lamp_highlights_on_rough_metal_have_cycles_direct_light(scene, tmp_path, kind,
                                                                 roughness, distribution):
    rough_metal_floor(scene, roughness, distribution)
    lamp(scene, kind)
    ratio, off = compare(scene, tmp_path)
    print(f"{kind} roughness {roughness} {distribution}: Whitted / Cycles {ratio:.4f}, "
          f"{off:.2%} of pixels off")
    assert abs(ratio - 1.0) <= MEAN_TOL, f"mean Whitted / Cycles {ratio:.4f}"
    assert off <= PIXEL_TOL, f"{off:.2%} of pixels differ by more than 0.016 after sRGB"
