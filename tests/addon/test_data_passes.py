"""Cycles' Mist, Object Index, Material Index and UV passes from Whitted in Blender (issue 22,
item 4), compared with Cycles' own on the same scene: both renders are saved as multilayer
OpenEXR and read back pass by pass.

Tolerances are measured (docs/blender-mapping.md): the two renderers place their samples
differently inside a pixel, so pixels on an edge differ; inside surfaces they agree to
float precision."""
import numpy as np
import pytest

from blender_helpers import add_camera, add_plane, add_sphere, bpy, node_material

OpenEXR = pytest.importorskip("OpenEXR")
SIZE = 32
BLENDER_5 = bpy.app.version >= (5, 0, 0)
OBJECT_INDEX = "Object Index" if BLENDER_5 else "IndexOB"
MATERIAL_INDEX = "Material Index" if BLENDER_5 else "IndexMA"
AO = "Ambient Occlusion" if BLENDER_5 else "AO"


def render_layers(sc, tmp_path, name) -> dict:
    """Every pass of the render, as (H, W) or (H, W, C) float arrays, row 0 at the top."""
    settings = sc.render.image_settings
    if hasattr(settings, "media_type"):          # Blender 5: multilayer is a media type first
        settings.media_type = "MULTI_LAYER_IMAGE"
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    path = tmp_path / f"{name}.exr"
    sc.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    layers = {}
    # Blender 4.x writes every pass into one part, Blender 5 each into a part of its own.
    for part in OpenEXR.File(str(path)).parts:
        for channel, data in part.channels.items():
            _layer, pass_name, *rest = channel.split(".")
            if rest and rest[0] in "UVA":      # UV's channels come one by one
                layers.setdefault(pass_name, {})[rest[0]] = data.pixels
            else:
                layers[pass_name] = data.pixels
    if isinstance(layers.get("UV"), dict):
        layers["UV"] = np.stack([layers["UV"][c] for c in "UVA"], axis=-1)
    return layers


def with_cycles(sc, samples=16):
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = samples
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.pixel_filter_type = "BOX"
    sc.cycles.filter_width = 1.0
    sc.cycles.seed = 1


@pytest.fixture
def props(scene):
    """A floor, a ball, a glass ball and a cube without a UV map, each with its pass
    indices; the camera looks down at them, the world's mist from 3 over 8."""
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    world = bpy.data.worlds.new("sky")
    scene.world = world
    world.mist_settings.start, world.mist_settings.depth = 3.0, 8.0
    parts = (("floor", add_plane(8.0), "ShaderNodeBsdfDiffuse", 2, 1),
             ("ball", add_sphere((-1.1, 0, 0.8), 0.8, None, 24, 12), "ShaderNodeBsdfDiffuse",
              4, 3),
             ("glass", add_sphere((1.1, 0.3, 0.7), 0.7, None, 24, 12), "ShaderNodeBsdfGlass",
              5, 6))
    for name, obj, shader, obj_index, mat_index in parts:
        mat = node_material(name, shader)
        mat.pass_index = mat_index
        obj.data.materials.append(mat)
        obj.pass_index = obj_index
    bpy.ops.mesh.primitive_cube_add(size=0.8, location=(0.1, 1.4, 0.4))
    cube = bpy.context.object
    cube.data.uv_layers.remove(cube.data.uv_layers[0])
    cube.pass_index = 7
    add_camera(scene, (0, -6, 4.5), (0, 0.2, 0.5))
    layer = scene.view_layers[0]
    layer.use_pass_mist = layer.use_pass_uv = True
    layer.use_pass_object_index = layer.use_pass_material_index = True
    scene.whitted.samples = 16
    return scene


def inner(mask):
    """Pixels whose 8 neighbours share their value: off every edge."""
    keep = np.zeros_like(mask, bool)
    core = mask[1:-1, 1:-1]
    same = np.ones_like(core, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            same &= mask[1 + dy:SIZE - 1 + dy, 1 + dx:SIZE - 1 + dx] == core
    keep[1:-1, 1:-1] = same
    return keep


@pytest.mark.parametrize("falloff", ["QUADRATIC", "LINEAR", "INVERSE_QUADRATIC"])
def test_mist_agrees_with_cycles(props, tmp_path, falloff):
    props.world.mist_settings.falloff = falloff
    ours = render_layers(props, tmp_path, "whitted")["Mist"]
    with_cycles(props)
    theirs = render_layers(props, tmp_path, "cycles")["Mist"]
    assert ours.shape == theirs.shape == (SIZE, SIZE)
    sky = theirs == 1.0
    assert sky.any() and (ours[sky] == 1.0).all()
    # Measured (16 samples each): mean 0.0006-0.0013, 90th percentile 0.0008-0.0017,
    # off the edges at most 0.0018-0.0032 (the samples' spread inside a pixel on the
    # sloping floor), at an edge up to 0.08 (where the samples fell on the ball or beside).
    diff = np.abs(ours - theirs)
    assert diff.mean() < 0.003, diff.mean()
    assert np.quantile(diff, 0.9) < 0.004
    flat = inner(np.round(theirs, 1))
    assert diff[flat].max() < 0.006, diff[flat].max()


def test_object_and_material_index_and_uv_agree_with_cycles(props, tmp_path):
    ours = render_layers(props, tmp_path, "whitted")
    with_cycles(props)
    theirs = render_layers(props, tmp_path, "cycles")
    for name in (OBJECT_INDEX, MATERIAL_INDEX):
        a, b = ours[name], theirs[name]
        assert set(np.unique(a)) == set(np.unique(b))      # whole numbers, none averaged
        same = a == b
        assert same.mean() > 0.9, same.mean()              # measured 0.943
        assert same[inner(b)].all()                        # only edges differ
    assert {0.0, 2.0, 4.0, 5.0, 7.0} <= set(np.unique(ours[OBJECT_INDEX]).tolist())
    uv_ours, uv_theirs = ours["UV"], theirs["UV"]
    whole = inner(theirs[OBJECT_INDEX]) & (uv_theirs[..., 2] == 1)
    assert whole.sum() > 200
    assert np.abs(uv_ours[whole] - uv_theirs[whole]).max() < 0.01     # measured 0.0045
    cube = inner(theirs[OBJECT_INDEX]) & (theirs[OBJECT_INDEX] == 7)
    assert cube.any() and (uv_ours[cube] == 0).all() and (uv_theirs[cube] == 0).all()
    coverage = np.abs(uv_ours[..., 2] - uv_theirs[..., 2])
    assert coverage.mean() < 0.01                   # measured 0.0024 (edges)


def test_the_passes_are_written_only_when_switched_on(props, tmp_path):
    layer = props.view_layers[0]
    layer.use_pass_mist = layer.use_pass_object_index = False
    written = render_layers(props, tmp_path, "some")
    assert {"UV", MATERIAL_INDEX} <= set(written)
    assert not {"Mist", OBJECT_INDEX} & set(written)


def test_ao_agrees_with_cycles(props, tmp_path):
    """One occlusion ray per sample within the World's AO distance, as Cycles traces it."""
    props.world.light_settings.distance = 1.0
    props.view_layers[0].use_pass_ambient_occlusion = True
    props.whitted.samples = 64
    ours = render_layers(props, tmp_path, "whitted")[AO]
    with_cycles(props, samples=64)
    theirs = render_layers(props, tmp_path, "cycles")[AO]
    assert ours.shape == theirs.shape == (SIZE, SIZE, 3)
    ours, theirs = ours[..., 0], theirs[..., 0]
    blur = lambda a: sum(a[1 + dy:SIZE - 1 + dy, 1 + dx:SIZE - 1 + dx]
                         for dy in (-1, 0, 1) for dx in (-1, 0, 1)) / 9
    # Measured at 64 samples each: means 0.6448 and 0.6440, mean |difference| 0.012 (the
    # noise of 64 rays a pixel), at most 0.0625 after a 3x3 box blur; the same sky.
    assert abs(ours.mean() - theirs.mean()) < 0.01
    assert np.abs(ours - theirs).mean() < 0.03
    assert np.abs(blur(ours) - blur(theirs)).max() < 0.12
    assert ((theirs == 0) == (ours == 0)).all() and (theirs == 0).any()


@pytest.mark.parametrize("see_through", [0.3, 0.7])
def test_a_partly_transparent_sheet_agrees_with_cycles(props, tmp_path, see_through):
    """A sheet over the props mixing a Transparent BSDF in: Mist and AO add its share and
    that of what lies behind, the indices are the sheet's only where it is half opaque."""
    props.world.light_settings.distance = 1.0
    props.view_layers[0].use_pass_ambient_occlusion = True
    sheet = add_plane(3.0, location=(0.5, 0.0, 1.9))
    sheet.pass_index = 9
    mat = node_material("sheet")
    tree = mat.node_tree
    out = tree.nodes["Material Output"]
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = see_through
    tree.links.new(tree.nodes["Diffuse BSDF"].outputs[0], mix.inputs[1])
    tree.links.new(tree.nodes.new("ShaderNodeBsdfTransparent").outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    sheet.data.materials.append(mat)
    props.whitted.samples = 64
    ours = render_layers(props, tmp_path, "whitted")
    with_cycles(props, samples=64)
    theirs = render_layers(props, tmp_path, "cycles")
    # Measured at 64 samples each: Mist within 0.0010-0.0012 a pixel on average; AO's
    # means 0.002 and 0.011 apart (Cycles lets the AO rays through the sheet by its
    # transparency, Whitted's stop there: the balls' tops under it are darker).
    assert np.abs(ours["Mist"] - theirs["Mist"]).mean() < 0.003
    assert abs(ours[AO][..., 0].mean() - theirs[AO][..., 0].mean()) < 0.02
    a, b = ours[OBJECT_INDEX], theirs[OBJECT_INDEX]
    if see_through < 0.5:         # at least half opaque: the sheet's index, in both
        assert (a == b).mean() > 0.9, (a == b).mean()          # measured 0.952
        assert (a[inner(b == 9) & (b == 9)] == 9).all()
    else:
        # Less than half opaque: Whitted writes what lies behind. Cycles writes the sheet
        # on a share of pixels about its opacity (measured alone: 36 %, 28 %, 11 % at
        # opacity 0.4, 0.3, 0.1) and what lies behind elsewhere.
        assert 9 not in a and (b == 9).any()
        behind = b != 9
        assert (a[behind] == b[behind]).mean() > 0.9      # measured 0.945
