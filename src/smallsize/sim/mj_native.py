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
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco
from llvmlite import ir
from numba import types
from numba.extending import intrinsic


def _mj_step_address() -> int:
    """Address of mj_step in the MuJoCo library the Python binding uses; 0 if not found."""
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
                fn = ctypes.CDLL(path).mj_step
            except (OSError, AttributeError):
                continue
            return int(ctypes.cast(fn, ctypes.c_void_p).value or 0)
    return 0


MJ_STEP = _mj_step_address()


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


__all__ = ["MJ_STEP", "step_native"]
