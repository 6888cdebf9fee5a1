"""Op codes of shader programs (core/nodes), shared by the exporter's compiler, the NumPy
reference interpreter and the Numba one. Names are Blender's enum identifiers."""

# One instruction is a row of ROW int64s: op, sub, dst, six register operands, k.
ROW = 10
OP, SUB, DST, A, B, C, D, E, F, K = range(ROW)

CONST, INPUT, MATH, VMATH, MIX, LERP, TABLE, HSV, BRIGHT, GAMMA, INVERT, SEPARATE, \
    COMBINE, CLAMP, MAP_RANGE, MAPPING, CHECKER, IMAGE, AFFINE, TO_FLOAT, NOISE, WHITE_NOISE, \
    GRADIENT, WAVE, MAGIC, BRICK, VORONOI = range(27)

# INPUT sub-codes: what a hit knows about itself. Attribute: the mesh's colours; the
# object inputs: Object Info of the object or instance the hit lies on.
IN_UV, IN_POSITION, IN_NORMAL, IN_ATTRIBUTE, IN_OBJECT_RANDOM, IN_OBJECT_COLOR, \
    IN_OBJECT_ALPHA, IN_OBJECT_INDEX, IN_OBJECT_LOCATION = range(9)
OBJECT_INPUTS = (IN_OBJECT_RANDOM, IN_OBJECT_COLOR, IN_OBJECT_ALPHA, IN_OBJECT_INDEX,
                 IN_OBJECT_LOCATION)
# The per-hit values array the interpreters read IN_ATTRIBUTE and the object inputs from:
# the colour attribute, then one object row (core/scene/object_info.py's OBJECT_COLUMNS).
# (first column, width) of each input there; a width-1 value is broadcast to grey.
HIT_COLUMNS = {IN_ATTRIBUTE: (0, 3), IN_OBJECT_RANDOM: (3, 1), IN_OBJECT_COLOR: (4, 3),
               IN_OBJECT_ALPHA: (7, 1), IN_OBJECT_INDEX: (8, 1), IN_OBJECT_LOCATION: (9, 3)}
OBJECT_COLUMN0 = 3
HIT_WIDTH = 12

MATH_OPS = ("ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "POWER", "LOGARITHM",
            "SQRT", "INVERSE_SQRT", "ABSOLUTE", "EXPONENT", "MINIMUM", "MAXIMUM", "LESS_THAN",
            "GREATER_THAN", "SIGN", "COMPARE", "SMOOTH_MIN", "SMOOTH_MAX", "ROUND", "FLOOR",
            "CEIL", "TRUNC", "FRACT", "MODULO", "FLOORED_MODULO", "WRAP", "SNAP", "PINGPONG",
            "SINE", "COSINE", "TANGENT", "ARCSINE", "ARCCOSINE", "ARCTANGENT", "ARCTAN2",
            "SINH", "COSH", "TANH", "RADIANS", "DEGREES")
VMATH_OPS = ("ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "CROSS_PRODUCT",
             "PROJECT", "REFLECT", "REFRACT", "FACEFORWARD", "DOT_PRODUCT", "DISTANCE",
             "LENGTH", "SCALE", "NORMALIZE", "ABSOLUTE", "POWER", "SIGN", "MINIMUM",
             "MAXIMUM", "FLOOR", "CEIL", "FRACTION", "MODULO", "WRAP", "SNAP", "SINE",
             "COSINE", "TANGENT")
# Vector Math operations whose result is a float (broadcast to all three channels).
VMATH_FLOAT = ("DOT_PRODUCT", "DISTANCE", "LENGTH")
BLEND_MODES = ("MIX", "ADD", "MULTIPLY", "SCREEN", "OVERLAY", "SUBTRACT", "DIVIDE",
               "DIFFERENCE", "EXCLUSION", "DARKEN", "LIGHTEN", "DODGE", "BURN", "HUE",
               "SATURATION", "VALUE", "COLOR", "SOFT_LIGHT", "LINEAR_LIGHT")
CLAMP_TYPES = ("MINMAX", "RANGE")
MAP_RANGE_TYPES = ("LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP")
MAPPING_TYPES = ("POINT", "TEXTURE", "VECTOR", "NORMAL")
COLOR_MODES = ("RGB", "HSV")          # Separate/Combine Color; XYZ nodes use RGB

# TABLE flags (k holds the table's offset in the constants; sub the flags).
TABLE_INTERPOLATE, TABLE_EXTRAPOLATE, TABLE_PER_CHANNEL = 1, 2, 4
TABLE_SIZE = 256                      # Cycles bakes ramps and curves into 256 entries
# TO_FLOAT sub-codes: Cycles' implicit socket conversions.
COLOR_TO_FLOAT, VECTOR_TO_FLOAT = 0, 1
LUMINANCE = (0.2126, 0.7152, 0.0722)  # linear Rec.709, Blender's default scene_linear
# MIX flag in k: clamp the result to [0, 1].
MIX_CLAMP = 1
# NOISE: sub = dimensions + NOISE_TYPE_STEP · index in NOISE_TYPES; k holds the flags.
# Operands: vector, (W, scale, detail), (roughness, lacunarity, offset), (gain, distortion, -).
NOISE_TYPES = ("MULTIFRACTAL", "FBM", "HYBRID_MULTIFRACTAL", "RIDGED_MULTIFRACTAL",
               "HETERO_TERRAIN")
NOISE_TYPE_STEP = 8
NOISE_NORMALIZE, NOISE_COLOR = 1, 2
# WHITE_NOISE: sub = dimensions, k = NOISE_COLOR; operands vector, W.
# GRADIENT: sub = index in patterns.GRADIENT_TYPES.
# WAVE: sub = profile + WAVE_STEP · (direction + WAVE_STEP · type), indices in the tuples of
# core/nodes/patterns.py; operands vector, (scale, distortion, detail),
# (detail scale, detail roughness, phase).
WAVE_STEP = 4
# MAGIC: sub = turbulence depth, k = MAGIC_FAC; operands vector, (scale, distortion, -).
MAGIC_FAC = 1
# BRICK: sub = 1 for the Fac, 0 for the Color; k = offset of (offset, offset frequency,
# squash, squash frequency) in the constants; operands vector, colour 1, colour 2, mortar,
# (scale, mortar size, mortar smooth), (bias, brick width, row height).
# VORONOI: sub = dimensions + VORONOI_STEP · (feature + VORONOI_STEP · metric), indices in
# core/nodes/voronoi.py's FEATURES and METRICS; k = VORONOI_NORMALIZE + 2 · the output's
# index in its OUTPUTS; operands vector, (scale, detail, roughness),
# (lacunarity, smoothness, exponent), (randomness, W, -).
VORONOI_STEP = 8
VORONOI_NORMALIZE = 1

# Register operands each op reads (the builder checks; kernels trust it).
ARITY = {CONST: 0, INPUT: 0, MATH: 3, VMATH: 4, MIX: 3, LERP: 3, TABLE: 1, HSV: 3, BRIGHT: 3,
         GAMMA: 2, INVERT: 2, SEPARATE: 1, COMBINE: 3, CLAMP: 3, MAP_RANGE: 6, MAPPING: 4,
         CHECKER: 4, IMAGE: 1, AFFINE: 1, TO_FLOAT: 1, NOISE: 4,
         WHITE_NOISE: 2, GRADIENT: 1, WAVE: 3, MAGIC: 2, BRICK: 6,
         VORONOI: 4}
