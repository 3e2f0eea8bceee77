"""MuJoCo's mj_step called from numba-compiled code, so a frame's sub-step loop runs compiled.

The Python binding of mj_step costs little, but the loop around it (a compiled kernel before
and after each run of sub-steps) crossed from Python into numba twice per run, converting some
twenty arguments each time. `step_native(fn, model, data)` calls the C function directly with
the addresses of the binding's own mjModel and mjData (`MjModel._address`, `MjData._address`),
so the same computation runs with no crossing at all. The addresses are arguments, not
constants, so the compiled kernels stay cacheable (`cache=True`).

Not covered: the binding turns a MuJoCo *error* (not a warning) into a Python exception; here
MuJoCo's default handler runs, which prints the error and exits. mj_step raises errors only
when its stack or arena overflows, which a field of fixed size (world.py sizes the arena) does
not reach.

`MJ_STEP` is the address of mj_step in the library the binding loaded, or 0 where that library
cannot be found (then Physics keeps the Python loop: the results are the same).

`MJCB_TIME` is the address of the library's `mjcb_time` pointer (0 if not found). The Python
binding installs a timer there, so MuJoCo reads the clock some 30 times per mj_step for its
profiling timers (MjData.timer), about 0.7 us a step here. The compiled frame loop sets the
pointer to NULL around its sub-steps and puts the binding's timer back after them (`swap_word`):
MuJoCo then skips its timers, and nothing else changes (MjData.timer does not count those
sub-steps).
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco
from llvmlite import ir
from numba import types
from numba.extending import intrinsic


def _library() -> ctypes.CDLL | None:
    """The MuJoCo library the Python binding uses; None if not found."""
    here = os.path.dirname(mujoco.__file__)
    version = mujoco.__version__
    names = (
        f"libmujoco.so.{version}",
        "libmujoco.so*",
        f"libmujoco.{version}.dylib",
        "libmujoco*.dylib",
        "mujoco.dll",
    )
    for pattern in names:
        for path in sorted(glob.glob(os.path.join(here, pattern))):
            try:
                # The binding loaded this file already: the loader hands back that copy.
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            if hasattr(lib, "mj_step"):
                return lib
    return None


def _addresses() -> tuple[int, int]:
    """(address of mj_step, address of the mjcb_time variable); 0 for what is not found."""
    lib = _library()
    if lib is None:
        return 0, 0
    step = int(ctypes.cast(lib.mj_step, ctypes.c_void_p).value or 0)
    try:
        timer = ctypes.addressof(ctypes.c_void_p.in_dll(lib, "mjcb_time"))
    except ValueError:
        timer = 0
    return step, timer


MJ_STEP, MJCB_TIME = _addresses()


@intrinsic
def step_native(typingctx, fn, model, data):
    """Call the C function at address `fn` as mj_step(model, data) (all three are integers)."""
    if not all(isinstance(a, types.Integer) for a in (fn, model, data)):
        return None
    sig = types.void(fn, model, data)

    def codegen(context, builder, signature, args):
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
        callee = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(callee, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def swap_word(typingctx, address, value):
    """Store the integer `value` at `address` (a pointer-sized variable); return what was there."""
    if not all(isinstance(a, types.Integer) for a in (address, value)):
        return None
    sig = types.int64(address, value)

    def codegen(context, builder, signature, args):
        word = ir.IntType(64)
        ptr = builder.inttoptr(args[0], word.as_pointer())
        old = builder.load(ptr)
        builder.store(context.cast(builder, args[1], signature.args[1], types.int64), ptr)
        return old

    return sig, codegen


__all__ = ["MJCB_TIME", "MJ_STEP", "step_native", "swap_word"]
