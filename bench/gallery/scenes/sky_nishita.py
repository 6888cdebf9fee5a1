"""Gallery scene: a Nishita Sky Texture (Blender's default sky) and its sun as the only light."""
import math

from bench.gallery.scenes.sky import sky_scene

TITLE = "Lit by a Nishita sky and its sun"
CAPTION = ("Clay and mirror spheres on a checker floor under Blender's default Sky Texture, "
           "Nishita (sun 12° up, dust 2, strength 0.03), with no lamp: Whitted bakes the "
           "single-scattering sky as Blender precomputes it and Cycles looks it up; its sun "
           "disc is seen as Cycles draws it and lights as a sun light, so the floor gets "
           "the sun's 0.5° penumbra and the sky's soft shadow.")
CYCLES_SAMPLES = 256


def build(sc) -> None:
    sky = sky_scene(sc, "nishita", lens=30.0, target=(0.0, 0.0, 0.6))
    sky.sky_type = "NISHITA"
    sky.sun_elevation = math.radians(12.0)
    sky.sun_rotation = math.radians(215.0)
    sky.dust_density = 2.0
    sc.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.03
