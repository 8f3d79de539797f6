"""The actuator callbacks that were installed before ours, for the actuators that are not ours.

MuJoCo has one ``mjcb_act_dyn/gain/bias`` each per process. When the hub installs the native
callbacks it keeps what was there (:data:`PREVIOUS`, one C address each, 0 for none), and the
native callbacks hand every user-dynamics actuator that is not a hydraulic one of ours to it,
so a user's own callbacks and models keep working beside hydromj's. With nothing before,
they answer what MuJoCo answers with no callback at all (no activation rate, gain 1, bias 0).

The three addresses are the one piece of process-global state here, forced by MuJoCo's global
callbacks: a C array the compiled code finds by a symbol name (``llvmlite``'s ``add_symbol``),
so the compiled callbacks stay cacheable; only :class:`~hydromj.bridge.hub.CallbackHub`
writes it, under its lock.
"""

from __future__ import annotations

import ctypes

import llvmlite.binding as llvm
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

SYMBOL = "hydromj_previous_actuator_callbacks"
DYN, GAIN, BIAS = range(3)

PREVIOUS = (ctypes.c_int64 * 3)()
"""C addresses of the callbacks installed before ours (dyn, gain, bias); 0: none."""
llvm.add_symbol(SYMBOL, ctypes.addressof(PREVIOUS))


@intrinsic
def previous_callback(typingctx, which):
    """The address of the previous callback ``which`` (:data:`DYN`, :data:`GAIN`,
    :data:`BIAS`), read from :data:`PREVIOUS` at call time."""

    def codegen(context, builder, signature, args):
        module = builder.module
        slots = module.globals.get(SYMBOL)
        if slots is None:
            slots = ir.GlobalVariable(module, ir.ArrayType(ir.IntType(64), 3), name=SYMBOL)
            slots.linkage = "external"
        index = builder.trunc(args[0], ir.IntType(32))
        return builder.load(builder.gep(slots, [ir.Constant(ir.IntType(32), 0), index]))

    return types.int64(types.int64), codegen


@intrinsic
def call_callback(typingctx, address, m, d, actuator_id):
    """Call the MuJoCo actuator callback at ``address`` with ``(m, d, actuator_id)``."""

    def codegen(context, builder, signature, args):
        pointer = ir.IntType(8).as_pointer()
        kind = ir.FunctionType(ir.DoubleType(), [pointer, pointer, ir.IntType(32)])
        function = builder.inttoptr(args[0], kind.as_pointer())
        return builder.call(function, [args[1], args[2], args[3]])

    return types.float64(types.int64, types.voidptr, types.voidptr, types.int32), codegen
