"""What Whitted cannot simulate is named in the render report (issue 22's silent cases):
a volume beside a surface (materials and worlds), compositor links from passes Whitted
never writes, motion blur of shape keys, and the world light's missing bounces (and no
longer the highlights of rough lobes: they are GGX now). Each line exactly, once per render
however many instances share the material."""
import warnings

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, bpy, node_material,
                             render_pixels, set_use_nodes, volume_only)

BLENDER_5 = bpy.app.version >= (5, 0, 0)
AMBIENT = ("world 'sky': the world lights surfaces directly only (World Samples shadow rays "
           "per point); light it sends that bounces off diffuse surfaces is not traced")
NOT_WRITTEN = ("which Whitted does not write: it is empty (black) in Whitted's render "
               "(Whitted writes Combined, Depth, Normal, Position, Vector, Mist, Object and "
               "Material Index, UV, AO, Denoising Data, Cycles' light passes and its own "
               "Whitted passes)")


def exported():
    from whitted.addon.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get())


@pytest.fixture
def framed(scene):
    add_camera(scene, (0, -6, 3), (0, 0, 0))
    return scene


def instances(material, count=3):
    """`count` planes sharing `material`, and as many collection instances of another."""
    for i in range(count):
        add_plane(1.0, location=(2.0 * i, 0, 0), material=material)
    parts = bpy.data.collections.new("parts")
    child = add_plane(1.0, material=material)
    for c in child.users_collection:
        c.objects.unlink(child)
    parts.objects.link(child)
    for i in range(count):
        inst = bpy.data.objects.new(f"instancer{i}", None)
        inst.instance_type = "COLLECTION"
        inst.instance_collection = parts
        inst.location = (2.0 * i, 2.0, 0)
        bpy.context.scene.collection.objects.link(inst)


def per_object(mat, shader):
    """Object Info Random into the shader's colour: the material is exported once per
    instance (each folds its own colour), and must still be reported once."""
    tree = mat.node_tree
    bsdf = next(n for n in tree.nodes if n.bl_idname == shader)
    info = tree.nodes.new("ShaderNodeObjectInfo")
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    tree.links.new(info.outputs["Random"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color" if "Base Color" in
                                                      bsdf.inputs else "Color"])
    return mat


def add_volume(idblock, kind="ShaderNodeVolumePrincipled"):
    """A volume on the output's Volume input, beside what feeds Surface."""
    tree = idblock.node_tree
    out = next(n for n in tree.nodes if n.bl_idname in ("ShaderNodeOutputMaterial",
                                                         "ShaderNodeOutputWorld"))
    node = tree.nodes.new(kind)
    tree.links.new(node.outputs[0], out.inputs["Volume"])
    return node


def lines(warnings_, owner, about=""):
    return [w for w in warnings_ if w.startswith(owner + ":") and about in w]


# -- volumes ---------------------------------------------------------------------------------
def test_volume_beside_a_surface_is_named_once(framed):
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    core = per_object(node_material("core", "ShaderNodeBsdfPrincipled"),
                      "ShaderNodeBsdfPrincipled")
    add_volume(core)
    instances(core)
    result = exported()
    assert lines(result.warnings, "material 'core'") == [
        "material 'core': volume not rendered ('Principled Volume'): its surface lets no ray "
        "in (Whitted enters only a transmissive surface, such as glass)"]
    assert result.objects == 6
    # What is rendered is unchanged: the surface, as without the volume.
    assert all(np.allclose(m.transmit, 0) for m in result.scene.materials)


def test_renamed_volume_node_and_volume_only_material(framed):
    add_light(framed, "POINT", (0, 0, 3), 100.0)
    glow = node_material("glow", "ShaderNodeBsdfDiffuse")
    add_volume(glow, "ShaderNodeVolumeScatter").name = "mist"
    fog = bpy.data.materials.new("fog")
    volume_only(fog)
    add_plane(1.0, location=(-1, 0, 0), material=glow)
    add_plane(1.0, location=(1, 0, 0), material=fog)
    result = exported()
    assert lines(result.warnings, "material 'glow'") == [
        "material 'glow': volume not rendered ('mist' (Volume Scatter)): its surface lets "
        "no ray in (Whitted enters only a transmissive surface, such as glass)"]
    assert lines(result.warnings, "material 'fog'") == []      # a medium now: nothing lost


def test_muted_volume_link_is_not_reported(framed):
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    mat = node_material("quiet", "ShaderNodeBsdfDiffuse")
    add_volume(mat)
    mat.node_tree.links[-1].is_muted = True
    add_plane(1.0, material=mat)
    assert lines(exported().warnings, "material 'quiet'") == []


def world_with(color=(0.0, 0.0, 0.0, 1.0), strength=1.0, name="sky"):
    world = bpy.data.worlds.new(name)
    set_use_nodes(world)
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = color
    background.inputs["Strength"].default_value = strength
    bpy.context.scene.world = world
    return world


def test_world_volume_beside_a_background_is_named(framed):
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    add_plane(4.0, material=node_material("floor"))
    world = world_with()
    add_volume(world)
    result = exported()
    assert lines(result.warnings, "world 'sky'") == []        # the fog is simulated
    assert tuple(result.scene.world.color) == (0.0, 0.0, 0.0)
    assert np.allclose(result.scene.world.volume.scattering, 0.5)


def test_a_world_volume_nothing_maps_is_named(framed):
    world = bpy.data.worlds.new("fog world")
    volume_only(world, "ShaderNodeOutputWorld", "ShaderNodeBsdfDiffuse")
    framed.world = world
    assert lines(exported().warnings, "world 'fog world'") == [
        "world 'fog world': 'Diffuse BSDF' in the volume is not simulated; it adds no medium",
        "world 'fog world': volume not simulated ('Diffuse BSDF' on the World Output maps to "
        "no homogeneous medium); only the background is rendered"]


# -- the world colour as ambient light --------------------------------------------------------
def test_world_colour_as_ambient_is_named_and_black_is_not(framed):
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    add_plane(4.0, material=node_material("floor"))
    world = world_with((0.2, 0.3, 0.4, 1.0))
    assert lines(exported().warnings, "world 'sky'") == [AMBIENT]
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    assert lines(exported().warnings, "world 'sky'") == []


# -- the sun lamp's angle ----------------------------------------------------------------------
def test_a_sun_with_an_angle_is_named_hard_and_one_without_is_not(framed):
    add_light(framed, "SUN", (0, 0, 5), 3.0, angle=0.0)
    add_light(framed, "SUN", (0, 0, 5), 3.0).name = "soft sun"    # Blender's default 0.526°
    said = exported().warnings
    assert lines(said, "light 'sun'") == []
    assert lines(said, "light 'soft sun'") == [
        "light 'soft sun': its Angle (0.53°) is not simulated: its shadows are hard, where "
        "Cycles softens their edges over 0.53° (set Angle to 0 to match)"]


# -- highlights of rough metal and glossy lobes -------------------------------------------------
def metal(name, roughness, metallic=1.0):
    return node_material(name, "ShaderNodeBsdfPrincipled", Metallic=metallic,
                         Roughness=roughness, **{"Base Color": (0.9, 0.6, 0.3, 1.0)})


def test_rough_metal_and_glossy_under_lights_are_not_named(framed):
    """Their highlights are the GGX lobe itself and Multiscatter GGX is compensated: no
    Blinn-Phong line and no multiscatter line any more."""
    add_light(framed, "POINT", (0, 0, 3), 100.0)
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    floor = per_object(metal("floor", 0.5), "ShaderNodeBsdfPrincipled")
    instances(floor)
    add_plane(1.0, location=(-2, 0, 0), material=node_material(
        "brushed", "ShaderNodeBsdfGlossy", Roughness=0.8))
    warnings_ = exported().warnings
    assert lines(warnings_, "material 'floor'") == []
    assert lines(warnings_, "material 'brushed'") == []
    assert not any("Blinn-Phong" in w or "Multiscatter" in w for w in warnings_)


# -- motion blur -------------------------------------------------------------------------------
def test_motion_blur_of_shape_keys_is_named(framed):
    plane = add_plane(1.0)
    plane.shape_key_add(name="Basis")
    key = plane.shape_key_add(name="bend")
    key.data[0].co.z = 1.0
    key.value = 0.0
    key.keyframe_insert("value", frame=1)
    key.value = 1.0
    key.keyframe_insert("value", frame=10)
    framed.render.use_motion_blur = True
    assert lines(exported().warnings, "render") == [
        "render: motion blur is not simulated; 'Plane' rendered at the frame's instant, sharp"]
    framed.render.use_motion_blur = False
    assert lines(exported().warnings, "render") == []


def test_animated_light_power_is_not_motion(framed):
    light = add_light(framed, "POINT", (0, 0, 3), 100.0)
    light.data.keyframe_insert("energy", frame=1)
    framed.render.use_motion_blur = True
    assert lines(exported().warnings, "render") == []


# -- the compositor ---------------------------------------------------------------------------
def compositor(sc):
    """The scene's compositor tree, made and turned on for a render, and its output's
    first input: the Composite node (4.x) or the group output (5.x)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        if hasattr(sc, "compositing_node_group"):
            tree = bpy.data.node_groups.new("compositor", "CompositorNodeTree")
            tree.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
            sc.compositing_node_group = tree
            out = tree.nodes.new("NodeGroupOutput")
        else:
            sc.use_nodes = True
            tree = sc.node_tree
            tree.nodes.clear()
            out = tree.nodes.new("CompositorNodeComposite")
    return tree, out.inputs[0]


def pass_socket(node, *names):
    """The first of `names` (Blender 4's, then 5's) that the node has as an output."""
    return next(node.outputs[n] for n in names if n in node.outputs)


@pytest.fixture
def cycles_compositor(framed):
    """A compositor made with Cycles' light passes (as in issue 22's files), then the
    engine switched to Whitted: Diffuse Direct minus Emission into the output, Glossy
    Direct into a Glare node (a glow), Shadow Catcher (which Whitted lacks) into a
    Multiply node, the image into a Viewer."""
    add_light(framed, "SUN", (0, 0, 5), 3.0)
    add_plane(4.0, material=node_material("floor"))
    framed.render.engine = "CYCLES"
    layer = framed.view_layers[0]
    layer.use_pass_diffuse_direct = layer.use_pass_glossy_direct = True
    layer.use_pass_emit = layer.cycles.use_pass_shadow_catcher = True
    tree, output = compositor(framed)
    layers = tree.nodes.new("CompositorNodeRLayers")
    minus = tree.nodes.new("ShaderNodeMix")
    minus.name = "Subtract"
    minus.data_type = "RGBA"
    minus.blend_type = "SUBTRACT"
    tree.links.new(pass_socket(layers, "DiffDir", "Diffuse Direct"), minus.inputs[6])  # A
    tree.links.new(pass_socket(layers, "Emit", "Emission"), minus.inputs[7])            # B
    tree.links.new(minus.outputs[2], output)
    glare = tree.nodes.new("CompositorNodeGlare")
    tree.links.new(pass_socket(layers, "GlossDir", "Glossy Direct"), glare.inputs[0])
    occlusion = tree.nodes.new("ShaderNodeMix")
    occlusion.name = "Multiply"
    occlusion.data_type = "RGBA"
    occlusion.blend_type = "MULTIPLY"
    tree.links.new(pass_socket(layers, "Shadow Catcher"), occlusion.inputs[6])
    viewer = tree.nodes.new("CompositorNodeViewer")
    tree.links.new(pass_socket(layers, "Image"), viewer.inputs[0])
    framed.render.engine = "WHITTED"
    return framed, tree, layers


def compositor_lines(sc):
    """The report's compositor lines, sorted (their order follows the node's sockets,
    which Blender reorders as passes come and go)."""
    from whitted.addon.export.compositor import compositor_warnings
    return sorted(compositor_warnings(sc, sc.view_layers[0]))


def names(*cycles_4, blender_5):
    return blender_5 if BLENDER_5 else cycles_4


def test_compositor_reading_cycles_passes_is_named(cycles_compositor):
    sc, _, _ = cycles_compositor
    occlusion = "Shadow Catcher"
    glossy = names("GlossDir", blender_5=("Glossy Direct",))[0]
    # The light passes the view layer asks for are written: only the Shadow Catcher is
    # missing.
    assert compositor_lines(sc) == [
        f"compositor node 'Render Layers': reads the {occlusion} pass (into 'Multiply'), "
        + NOT_WRITTEN]
    sc.view_layers[0].use_pass_glossy_direct = False
    assert compositor_lines(sc) == sorted([
        f"compositor node 'Render Layers': reads the {occlusion} pass (into 'Multiply'), "
        + NOT_WRITTEN,
        f"compositor node 'Render Layers': reads the {glossy} pass (into 'Glare'), which is "
        "off in view layer 'ViewLayer': it is empty (black) in Whitted's render (turn on "
        "View Layer → Passes → Light → Glossy → Direct)"])


def test_compositor_not_used_for_the_render_says_nothing(cycles_compositor):
    sc, tree, _ = cycles_compositor
    sc.render.use_compositing = False
    assert compositor_lines(sc) == []
    sc.render.use_compositing = True
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        if hasattr(sc, "compositor_effects"):          # 5.3: the effect's own switch
            sc.compositor_effects[0].enable_for_render = False
        elif hasattr(sc, "compositing_node_group"):
            sc.compositing_node_group = None
        else:
            sc.use_nodes = False
    assert compositor_lines(sc) == []


def test_muted_links_nodes_and_other_layers_say_nothing(cycles_compositor):
    sc, tree, layers = cycles_compositor
    for link in tree.links:
        if link.to_node.name == "Subtract":
            link.is_muted = True
    tree.nodes["Glare"].mute = True
    tree.nodes["Multiply"].mute = True
    assert compositor_lines(sc) == []
    tree.nodes["Glare"].mute = tree.nodes["Multiply"].mute = False
    sc.view_layers.new("other")
    layers.layer = "other"           # rendered (and reported) with the other view layer
    assert compositor_lines(sc) == []


def test_whitted_passes_off_and_on(framed):
    tree, output = compositor(framed)
    layers = tree.nodes.new("CompositorNodeRLayers")
    framed.whitted.effect_passes = True
    framed.view_layers[0].use_pass_z = True
    tree.links.new(pass_socket(layers, "Image"), output)
    math = tree.nodes.new("ShaderNodeMath")
    tree.links.new(pass_socket(layers, "Depth"), math.inputs[0])
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    tree.links.new(pass_socket(layers, "Whitted Direct"), mix.inputs[6])
    assert compositor_lines(framed) == []
    framed.view_layers[0].use_pass_z = False
    framed.whitted.effect_passes = False
    assert compositor_lines(framed) == [
        "compositor node 'Render Layers': reads the Depth pass (into 'Math'), which is off in "
        "view layer 'ViewLayer': it is empty (black) in Whitted's render (turn on View Layer "
        "→ Passes → Data → Z)",
        "compositor node 'Render Layers': reads the Whitted Direct pass (into 'Mix'), which "
        "is off: it is empty (black) in Whitted's render (turn on View Layer → Whitted Passes "
        "→ Effect Passes)"]


def test_mist_index_and_uv_passes_off_and_on(framed):
    """Cycles' data passes Whitted now writes are named only while they are off."""
    tree, output = compositor(framed)
    layers = tree.nodes.new("CompositorNodeRLayers")
    layer = framed.view_layers[0]
    layer.use_pass_mist = layer.use_pass_object_index = layer.use_pass_uv = True
    tree.links.new(pass_socket(layers, "Image"), output)
    for socket in ("Mist", "IndexOB", "UV"):
        math = tree.nodes.new("ShaderNodeMath" if socket != "UV" else "ShaderNodeVectorMath")
        math.name = f"uses {socket}"
        tree.links.new(pass_socket(layers, socket, {"IndexOB": "Object Index"}.get(socket, socket)),
                       math.inputs[0])
    assert compositor_lines(framed) == []
    layer.use_pass_mist = layer.use_pass_object_index = False
    index = names("IndexOB", blender_5=("Object Index",))[0]
    assert compositor_lines(framed) == sorted([
        f"compositor node 'Render Layers': reads the {index} pass (into 'uses IndexOB'), "
        "which is off in view layer 'ViewLayer': it is empty (black) in Whitted's render "
        "(turn on View Layer → Passes → Data → Indexes → Object Index)",
        "compositor node 'Render Layers': reads the Mist pass (into 'uses Mist'), which is "
        "off in view layer 'ViewLayer': it is empty (black) in Whitted's render (turn on "
        "View Layer → Passes → Data → Mist)"])


def test_final_render_reports_the_compositor_once(cycles_compositor, tmp_path, capfd):
    sc, _, _ = cycles_compositor
    sc.whitted.samples = 1
    sc.render.resolution_x = sc.render.resolution_y = 16
    image = render_pixels(sc, tmp_path)
    assert np.all(np.isfinite(image))
    from whitted.addon import engine
    reported = [w for w in engine.LAST_STATS["warnings"] if w.startswith("compositor node")]
    assert len(reported) == 1     # the Shadow Catcher: the light passes asked for are written
    out = capfd.readouterr().out
    assert out.count("Whitted: compositor node 'Render Layers': reads the") == 1
