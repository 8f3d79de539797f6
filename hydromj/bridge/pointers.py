"""Raw memory access for compiled code that reads MuJoCo's structs: numba intrinsics that
turn an address into a typed pointer and back, and readers built on them."""

from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic, register_jitable


@intrinsic
def address(typingctx, ptr):
    """The integer address of a ``voidptr``."""

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(types.voidptr), codegen


@intrinsic
def f64(typingctx, address):
    """The float64 pointer at an integer address."""

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.DoubleType().as_pointer())

    return types.CPointer(types.float64)(types.int64), codegen


@intrinsic
def i64(typingctx, address):
    """The int64 pointer at an integer address."""

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(64).as_pointer())

    return types.CPointer(types.int64)(types.int64), codegen


@intrinsic
def i32(typingctx, address):
    """The int32 pointer at an integer address."""

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(32).as_pointer())

    return types.CPointer(types.int32)(types.int64), codegen


@register_jitable
def word(base, offset):
    """The int64 at ``base + offset`` (a pointer field read as an address)."""
    return numba.carray(i64(base + offset), (1,))[0]


@register_jitable
def int32_at(base, offset):
    """The int32 at ``base + offset``."""
    return numba.carray(i32(base + offset), (1,))[0]


@register_jitable
def float_at(base, offset):
    """The float64 at ``base + offset``."""
    return numba.carray(f64(base + offset), (1,))[0]
