"""Gallery scene: an Environment Texture seen directly, in a mirror and through glass."""
import math

import bpy
import numpy as np

import demo

TITLE = "World texture (Environment Texture)"
CAPTION = ("A mirror sphere and a glass sphere in an equirectangular panorama (made by this "
           "script: sky, a striped horizon and a checker ground), turned 40° by a "
           "Mapping node, strength 1.2. Whitted shows it where rays escape — the background, "
           "the mirror, through the glass — with Blender's orientation; it lights nothing "
           "else, and nothing here is diffuse, so the two engines see the same light.")
CYCLES_SAMPLES = 128


def panorama(width=512, height=256) -> "bpy.types.Image":
    """Sky above, a striped horizon, a checker ground below: a turn or a flip shows."""
    lon = (np.arange(width) + 0.5) / width * 2 * math.pi
    lat = (np.arange(height) + 0.5) / height * math.pi - math.pi / 2    # bottom row first
    lon, lat = np.meshgrid(lon, lat)
    up = np.clip(lat / (math.pi / 2), 0, 1)[..., None]
    sky = (1 - up) * np.array([0.9, 0.75, 0.6]) + up * np.array([0.15, 0.35, 0.85])
    glow = np.exp(-((lon - 2.0) ** 2 + (lat - 0.35) ** 2) / 0.02)[..., None] * 4.0
    stripes = (np.floor(lon * 6 / math.pi) % 2)[..., None]
    band = stripes * np.array([0.8, 0.2, 0.1]) + (1 - stripes) * np.array([0.95, 0.9, 0.8])
    checks = ((np.floor(lon * 8 / math.pi) + np.floor(lat * 8 / math.pi)) % 2)[..., None]
    ground = 0.1 + 0.35 * checks * np.array([0.4, 0.9, 0.4])
    rgb = np.where(lat[..., None] > 0.08, sky + glow, np.where(lat[..., None] > -0.08, band,
                                                               ground))
    rgba = np.concatenate([rgb, np.ones_like(rgb[..., :1])], axis=2).astype(np.float32)
    image = bpy.data.images.new("panorama", width, height, float_buffer=True)
    image.pixels.foreach_set(rgba.ravel())
    image.pack()
    return image


def build(sc) -> None:
    materials = demo.agreeing_materials()
    demo.sphere("mirror", (-1.1, 0.0, 0.0), materials["mirror"])
    demo.sphere("glass", (1.1, 0.0, 0.0), materials["glass"])
    world = bpy.data.worlds.new("panorama")
    world.use_nodes = True
    tree = world.node_tree
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    env.image = panorama()
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(40))
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    tree.links.new(env.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    tree.nodes["Background"].inputs["Strength"].default_value = 1.2
    sc.world = world
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.location = (0.0, -6.5, 0.2)
    demo.look_at(camera, (0.0, 0.0, 0.5))
    camera.data.lens = 40.0
    sc.collection.objects.link(camera)
    sc.camera = camera
    sc.whitted.samples = 16
