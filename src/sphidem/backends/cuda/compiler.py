"""The CUDA compiler of plain functions: ``cuda.jit(device=True)``.

Swaps: the CPU's bit-pattern max (:func:`sphidem.precision.float_bits`, an LLVM trick for
vectorising a max-reduction) is the identity here, so the viscous rate's running max is a plain
float max.
"""

import numpy as np
from numba import config, cuda

from ..compile import Compiler, plain


@plain
def same(x):
    """x (the device twin of float_bits and bits_float)."""
    return x


def _jit(fn, options):
    # options "kernel": a plain kernel (launched from the host), compiled per precision
    if options == "kernel":
        return cuda.jit(fn)
    if config.ENABLE_CUDASIM:
        # the simulator runs device functions as Python, each call through two locks and a
        # context manager: a plain body needs neither (it names no cuda.*), so its twin is called
        return fn
    return cuda.jit(device=True)(fn)


SWAPS = {"float_bits": same, "bits_float": same}

gpu = Compiler("cuda", _jit, swaps=SWAPS)
"""``gpu(plain_fn)``: the function compiled as a CUDA device function (once per process)."""

gpu_mixed = Compiler("cuda_mixed", _jit, swaps=dict(SWAPS, real=np.float32, wide=np.float64), literal=np.float32)
"""``gpu_mixed(plain_fn)``: the float32-pair variant (``run.precision = "mixed"``)."""
