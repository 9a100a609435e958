"""The CUDA compiler of plain functions: ``cuda.jit(device=True)``.

Swaps: the CPU's bit-pattern max (:func:`sphidem.precision.float_bits`, an LLVM trick for
vectorising a max-reduction) is the identity here, so the viscous rate's running max is a plain
float max.
"""

from numba import cuda

from ..compile import Compiler, plain


@plain
def same(x):
    """x (the device twin of float_bits and bits_float)."""
    return x


def _jit(fn, options):
    return cuda.jit(device=True)(fn)


gpu = Compiler("cuda", _jit, swaps={"float_bits": same, "bits_float": same})
"""``gpu(plain_fn)``: the function compiled as a CUDA device function (once per process)."""
