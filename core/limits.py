"""Hard limits on what one input may ask for, in one place (docs/robustness.md lists them).

Each bounds a cost that grows with a single number from the input, so that a small file
cannot ask for unbounded memory, time or recursion. The scene schema (scene.schema.json)
states the same numbers; tests/core/test_schema.py keeps the two in step.
"""
import numpy as np

# Image side and pixel count: the film holds ~76 bytes per pixel (core/wavefront/film.py), so 2^28
# pixels (16384²) is ~20 GB before any ray is traced; the render budget decides below that.
MAX_IMAGE_SIDE = 32768
MAX_IMAGE_PIXELS = 2**28
MAX_SAMPLES = 65536             # camera samples per pixel, also max_samples (adaptive)
MAX_AREA_SAMPLES = 4096         # shadow rays per area light per shading point
MAX_GLOSSY_SAMPLES = 256        # rays per rough hit; their keys keep 9 bits (core/reference/glossy.py)
MAX_MOTION_STEPS = 1024       # transforms per moving camera or instance over the shutter
MAX_TIME_SAMPLES = 1024       # time slices of one render (core/scene/motion.py)
MAX_VOLUME_STEPS = 1024        # distances marched per ray segment in a scattering medium
# The integrator recurses once per wavefront generation (core/integrator/tracer.py); 256 bounces
# plus its 64 free index-matched crossings stay far below Python's recursion limit.
MAX_DEPTH = 256
MAX_CHUNK_SIZE = 2**24          # rays per wavefront batch
MAX_SEED = 2**63 - 1

# Scene files and their contents.
MAX_SCENE_FILE_BYTES = 512 * 2**20
MAX_JSON_NESTING = 32           # a valid scene nests at most 5 deep
MAX_REPORTED_ERRORS = 20        # the rest of a bad file's errors are counted, not listed
# Coordinates and lengths: meshes render right up to 1e11 of scale and break at 1e12
# (issue 13's measurements); past that a sphere or mesh may silently vanish.
MAX_COORDINATE = 1e12
FLOAT32_MAX = float(np.finfo(np.float32).max)
# The smallest scene (its largest coordinate) that renders as it would at 1 m: lengths are
# squared in float64 (1/d² of lights, |o - c|² of spheres, |n|² of triangles), and the
# square of 1.5e-154 is float64's smallest normal number. Measured: 1e-150 renders as 1 m
# in both back ends, 1e-160 is black (docs/robustness.md, tests/core/hard_cases).
MIN_SCENE_SCALE = 1e-150

# Generators (core/scene/generators.py): each bounds the triangles one object can ask for.
MAX_TERRAIN_RESOLUTION = 2049   # 8.4 M triangles, ~1.3 GB while generated
MAX_TERRAIN_OCTAVES = 24        # past 24 doublings a 1 m wave is below float precision
MAX_SPHERE_SEGMENTS = 4096
MAX_SPHERE_RINGS = 2048
# All generated objects of one scene together, checked before any is made: 33.5 M triangles
# is about 5 GB by the render budget's 150 bytes a triangle (four terrains at their limit).
MAX_GENERATED_TRIANGLES = 2**25

# Textures: decoded to float32 RGB (12 bytes per pixel); 8192² is 805 MB.
MAX_TEXTURE_PIXELS = 8192 * 8192
