"""Reinterpreting a float32 as its int32 bit pattern and back, as one LLVM bitcast
(Numba has no scalar view; going through a scratch array cost 40 ns per coordinate)."""
from llvmlite import ir
from numba import types
from numba.extending import intrinsic


@intrinsic
def float_bits(typingctx, x):
    """The int32 whose bits are those of the float32 x."""
    if x != types.float32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))
    return types.int32(types.float32), codegen


@intrinsic
def bits_float(typingctx, x):
    """The float32 whose bits are those of the int32 x."""
    if x != types.int32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.FloatType())
    return types.float32(types.int32), codegen
