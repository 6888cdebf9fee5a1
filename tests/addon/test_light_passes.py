"""Cycles' light passes from Whitted in Blender (issue 22, item 4): registered and written
when the view layer asks for them, summing to Combined as Cycles promises, so that a
compositor built on them in Cycles works on Whitted's render."""
import warnings

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere, bpy, node_material,
                             render_pixels, set_use_nodes)
from test_engine import pass_buffers  # noqa: F401  (fixture)

SIZE = 32
LIGHT_SWITCHES = ("use_pass_diffuse_direct", "use_pass_diffuse_indirect",
                  "use_pass_diffuse_color", "use_pass_glossy_direct",
                  "use_pass_glossy_indirect", "use_pass_glossy_color",
                  "use_pass_transmission_direct", "use_pass_transmission_indirect",
                  "use_pass_transmission_color", "use_pass_emit", "use_pass_environment")
BLENDER_5 = bpy.app.version >= (5, 0, 0)
# Blender 4 names → Blender 5 names of the passes read here
NAMES = {"DiffDir": "Diffuse Direct", "DiffInd": "Diffuse Indirect", "DiffCol": "Diffuse Color",
         "GlossDir": "Glossy Direct", "GlossInd": "Glossy Indirect", "GlossCol": "Glossy Color",
         "TransDir": "Transmission Direct", "TransInd": "Transmission Indirect",
         "TransCol": "Transmission Color", "Emit": "Emission", "Env": "Environment"}


def name(blender_4: str) -> str:
    return NAMES[blender_4] if BLENDER_5 else blender_4


@pytest.fixture
def shiny(scene):
    """A floor, a mirror ball, a glass ball, a glowing ball, a sun and a blue world."""
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    world = bpy.data.worlds.new("sky")
    scene.world = world
    set_use_nodes(world)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.2, 0.3, 0.5, 1)
    add_plane(8.0, material=node_material("floor", Color=(0.8, 0.6, 0.4, 1)))
    add_sphere((-1.1, 0, 0.8), 0.8, node_material("mirror", "ShaderNodeBsdfGlossy",
                                                  Roughness=0.0), 24, 12)
    add_sphere((1.1, 0, 0.8), 0.8, node_material("glass", "ShaderNodeBsdfGlass",
                                                 Roughness=0.0, IOR=1.5), 24, 12)
    add_sphere((0, 1.6, 0.5), 0.5, node_material("glow", "ShaderNodeEmission",
                                                 Strength=3.0), 24, 12)
    add_light(scene, "SUN", (0, 0, 5), 3.0, target=(0.3, 0.2, 0), angle=0.0)
    add_camera(scene, (0, -6, 3), (0, 0, 0.8))
    scene.whitted.samples = 2
    return scene


def switch_on(scene, switches=LIGHT_SWITCHES):
    layer = scene.view_layers[0]
    for switch in switches:
        setattr(layer, switch, True)


def held_pass(held, blender_4):
    return held[name(blender_4)].reshape(SIZE, SIZE, 3)[::-1]


def recombined(p) -> np.ndarray:
    total = p("Emit") + p("Env")
    for lobe in ("Diff", "Gloss", "Trans"):
        total = total + (p(f"{lobe}Dir") + p(f"{lobe}Ind")) * p(f"{lobe}Col")
    return total


def test_light_passes_are_written_and_sum_to_combined(shiny, tmp_path, pass_buffers):  # noqa: F811
    switch_on(shiny)
    image = render_pixels(shiny, tmp_path)
    p = lambda n: held_pass(pass_buffers, n)
    assert set(name(n) for n in NAMES) <= set(pass_buffers)
    assert np.abs(recombined(p) - image[..., :3]).max() <= 1e-4 * max(1.0, image.max())
    for n in ("DiffDir", "DiffCol", "GlossInd", "GlossCol", "TransInd", "TransCol", "Emit",
              "Env"):
        assert p(n).max() > 0, n
    assert not np.any(p("DiffInd"))


def test_only_the_light_passes_switched_on_are_written(shiny, tmp_path, pass_buffers):  # noqa: F811
    switch_on(shiny, ("use_pass_glossy_direct",))
    render_pixels(shiny, tmp_path)
    assert set(pass_buffers) == {name("GlossDir")}
    assert pass_buffers[name("GlossDir")].max() > 0


def compositor_tree(sc):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        sc.use_nodes = True
        tree = sc.node_tree
    tree.nodes.clear()
    return tree, tree.nodes.new("CompositorNodeComposite")


def mix(tree, blend, a, b):
    node = tree.nodes.new("CompositorNodeMixRGB")
    node.blend_type = blend
    node.use_clamp = False
    tree.links.new(a, node.inputs[1])
    tree.links.new(b, node.inputs[2])
    return node.outputs[0]


@pytest.mark.skipif(BLENDER_5, reason="the compositor here is Blender 4's node tree")
def test_a_compositor_subtracting_the_light_passes_from_the_image_leaves_emission(
        shiny, tmp_path):
    """As in issue 22's file: Image − Σ (Dir + Ind)·Col, which was −6 a pixel when Whitted
    left those passes black, is now Emission + Environment."""
    switch_on(shiny)
    plain = render_pixels(shiny, tmp_path, "plain")
    tree, composite = compositor_tree(shiny)
    layers = tree.nodes.new("CompositorNodeRLayers")
    out = layers.outputs["Image"]
    for lobe in ("Diff", "Gloss", "Trans"):
        light = mix(tree, "ADD", layers.outputs[f"{lobe}Dir"], layers.outputs[f"{lobe}Ind"])
        out = mix(tree, "SUBTRACT", out, mix(tree, "MULTIPLY", light,
                                            layers.outputs[f"{lobe}Col"]))
    tree.links.new(out, composite.inputs["Image"])
    rest = render_pixels(shiny, tmp_path, "composited")[..., :3]
    # The floor and the balls lit by the sun leave nothing; what glows and the sky remain.
    assert plain[..., :3].max() > 1.0
    lit_floor = rest[SIZE - 3, SIZE // 2]
    assert np.abs(lit_floor).max() < 1e-3
    assert rest.min() > -1e-3


def test_position_vector_and_denoising_data_are_written(shiny, tmp_path, pass_buffers):  # noqa: F811
    layer = shiny.view_layers[0]
    layer.use_pass_vector = layer.use_pass_position = True
    layer.cycles.denoising_store_passes = True
    render_pixels(shiny, tmp_path)
    assert {"Vector", "Position", "Denoising Normal", "Denoising Albedo",
            "Denoising Depth"} <= set(pass_buffers)
    position = pass_buffers["Position"].reshape(SIZE, SIZE, 3)[::-1]
    assert abs(position[SIZE - 2, SIZE // 2, 2]) < 1e-4          # on the floor, z = 0
    assert np.all(position[0, 0] == 0)                           # the sky
    assert not np.any(pass_buffers["Vector"])              # nothing moves in the frame
    albedo = pass_buffers["Denoising Albedo"].reshape(SIZE, SIZE, 3)[::-1]
    normal = pass_buffers["Denoising Normal"].reshape(SIZE, SIZE, 3)[::-1]
    assert np.allclose(albedo[SIZE - 2, SIZE // 2], (0.8, 0.6, 0.4), atol=1e-5)   # the floor
    assert 0.0 <= albedo.min() and albedo.max() <= 1.0
    assert np.allclose(normal[SIZE - 2, SIZE // 2], (0, 0, 1), atol=1e-3)


@pytest.mark.skipif(BLENDER_5, reason="the compositor here is Blender 4's node tree")
def test_blenders_denoise_node_works_with_whitteds_albedo_and_normal(scene, tmp_path):
    """A soft shadow at one sample, denoised by the Denoise node from Whitted's Denoising
    Albedo and Normal, comes closer to the converged picture."""
    scene.render.resolution_x = scene.render.resolution_y = 48
    add_plane(8.0, material=node_material("floor", Color=(0.8, 0.6, 0.4, 1)))
    add_sphere((0, 0, 0.8), 0.8, node_material("ball", Color=(0.3, 0.5, 0.8, 1)), 24, 12)
    add_light(scene, "AREA", (1, -1, 3), 300.0, target=(0, 0, 0), size=2.0)
    add_camera(scene, (0, -6, 3), (0, 0, 0.8))
    scene.view_layers[0].cycles.denoising_store_passes = True
    scene.whitted.samples = 32
    scene.whitted.area_samples = 16
    converged = render_pixels(scene, tmp_path, "converged")[..., :3]
    scene.whitted.samples = scene.whitted.area_samples = 1
    noisy = render_pixels(scene, tmp_path, "noisy")[..., :3]
    tree, composite = compositor_tree(scene)
    layers = tree.nodes.new("CompositorNodeRLayers")
    denoise = tree.nodes.new("CompositorNodeDenoise")
    tree.links.new(layers.outputs["Image"], denoise.inputs["Image"])
    tree.links.new(layers.outputs["Denoising Normal"], denoise.inputs["Normal"])
    tree.links.new(layers.outputs["Denoising Albedo"], denoise.inputs["Albedo"])
    tree.links.new(denoise.outputs[0], composite.inputs["Image"])
    denoised = render_pixels(scene, tmp_path, "denoised")[..., :3]
    rmse = lambda a: float(np.sqrt(np.mean((a - converged) ** 2)))
    assert np.all(np.isfinite(denoised))
    assert rmse(denoised) < 0.7 * rmse(noisy), (rmse(denoised), rmse(noisy))
