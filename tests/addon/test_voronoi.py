"""The Voronoi Texture against Cycles, pixel by pixel (issue 22, item 5), on
test_procedural_textures.py's sunlit diffuse plane (16 pixels a unit on Object
coordinates) and its criterion."""
import pytest

from blender_helpers import bpy
from test_procedural_textures import agrees, texture, textured_plane

# Continuous outputs (distances, Smooth F1's blended colour) at any randomness; the ones
# that jump at cell edges (Color, Position) with randomness 0, which puts the points on
# the lattice and every edge on a pixel edge (sampling noise at an edge pixel would
# otherwise differ by more than the criterion allows). F2's regions on a lattice have
# diagonal edges and ties, so F2 is compared by its distance.
VORONOI = [
    ("3D", "F1", "EUCLIDEAN", "Distance", dict(Scale=1.5)),
    ("3D", "F2", "MANHATTAN", "Distance", dict(Scale=1.0, Randomness=0.7)),
    ("2D", "F1", "CHEBYCHEV", "Distance", dict(Scale=1.2)),
    ("3D", "F1", "MINKOWSKI", "Distance", dict(Scale=1.0, Exponent=1.5)),
    ("3D", "DISTANCE_TO_EDGE", "EUCLIDEAN", "Distance", dict(Scale=1.0)),
    ("2D", "DISTANCE_TO_EDGE", "EUCLIDEAN", "Distance",
     dict(Scale=0.8, Detail=2.5, Roughness=0.6, normalize=True)),
    ("3D", "F1", "EUCLIDEAN", "Distance",
     dict(Scale=1.0, Detail=1.7, Roughness=0.5, Lacunarity=2.3, normalize=True)),
    ("3D", "SMOOTH_F1", "EUCLIDEAN", "Color", dict(Scale=1.0, Smoothness=1.0)),
    ("3D", "F1", "EUCLIDEAN", "Color", dict(Scale=2.0, Randomness=0.0)),
    ("2D", "F1", "EUCLIDEAN", "Color", dict(Scale=2.0, Randomness=0.0)),
    ("2D", "F2", "EUCLIDEAN", "Distance", dict(Scale=1.0, Detail=2.0, normalize=True)),
    ("3D", "F1", "EUCLIDEAN", "Position", dict(Scale=1.0, Randomness=0.0)),
    ("4D", "F1", "EUCLIDEAN", "Distance", dict(Scale=1.0, W=0.6)),
    ("4D", "SMOOTH_F1", "MANHATTAN", "Color", dict(Scale=0.8, W=0.3, Smoothness=1.0)),
    ("4D", "DISTANCE_TO_EDGE", "EUCLIDEAN", "Distance", dict(Scale=1.0, W=1.1)),
    ("1D", "F2", "EUCLIDEAN", "Color", dict(W=0.37)),        # W alone: one colour
    # N-Sphere Radius jumps at every cell edge: on the lattice it is 0.5 throughout.
    ("2D", "N_SPHERE_RADIUS", "EUCLIDEAN", "Radius", dict(Scale=2.0, Randomness=0.0)),
]


BLENDER_5 = bpy.app.version >= (5, 0, 0)
only_4x = pytest.mark.skipif(BLENDER_5, reason="Blender 5's Voronoi differs from Whitted's "
                             "(Blender 4's): there it falls back with a report line")


@only_4x
@pytest.mark.parametrize("dims, feature, metric, output, inputs", VORONOI)
def test_voronoi_matches_cycles(scene, tmp_path, dims, feature, metric, output, inputs):
    props = dict(voronoi_dimensions=dims, feature=feature, distance=metric,
                 normalize=inputs.pop("normalize", False))
    textured_plane(scene, texture("ShaderNodeTexVoronoi", output, props, **inputs))
    agrees(scene, tmp_path)


@only_4x
@pytest.mark.parametrize("props, output", [
    ({}, "Color"), (dict(voronoi_dimensions="4D"), "W"), (dict(voronoi_dimensions="1D"), "Color"),
    (dict(feature="N_SPHERE_RADIUS"), "Radius")])
def test_mapped_voronoi_is_not_reported(whitted, props, output):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    textured_plane(bpy.context.scene, texture("ShaderNodeTexVoronoi", output, props))
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    assert not [w for w in exported.warnings if "Voronoi" in w], exported.warnings


@pytest.mark.skipif(not BLENDER_5, reason="Blender 4's Voronoi is simulated")
def test_voronoi_in_blender_5_falls_back_with_a_report_line(whitted):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    textured_plane(bpy.context.scene, texture("ShaderNodeTexVoronoi", "Distance", {}))
    from whitted.addon.export import export_scene
    exported = export_scene(bpy.context.evaluated_depsgraph_get())
    assert any("Voronoi Texture" in w and "not supported in Blender 5" in w
               for w in exported.warnings), exported.warnings
