"""Numeric choices made in one place: the dtype of the hot arrays and the numba options.

``REAL`` is the floating-point type of every state array (positions, velocities, level-set
grids, ...): float64 on every backend. ``run.precision = "mixed"`` narrows only the SPH pair
arithmetic to float32 (:data:`PRECISIONS`): the pair passes' bodies mark what is pair
arithmetic with :func:`real` and what is a sum with :func:`wide`, identities here, which the
mixed compilers (:mod:`sphidem.backends.compile`) swap for float32 and float64.
"""

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from .backends.compile import plain

REAL = np.float64
"""dtype of the hot arrays."""

INDEX = np.int64
"""dtype of index arrays (cell lists, neighbour and node ids)."""

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
"""Restricted fastmath set: no ``nnan``/``ninf``, so NaN checks keep working."""

PRECISIONS = ("float64", "mixed")
"""``run.precision``: "float64", the reference, or "mixed": positions, velocities, densities,
integration and every sum in float64, each pair's terms in float32 from the float64 differences
r_ab, v_ab (the GPUSPH / DualSPHysics split of what needs the range and what does not)."""


@plain
def real(x):
    """x in the pair arithmetic's type (float32 under "mixed"; here the identity)."""
    return x


@plain
def wide(x):
    """x in the sums' type (float64; the identity here)."""
    return x


JIT = dict(cache=True, fastmath=FASTMATH, nogil=True)
"""Options for scalar and serial kernels (``numba.njit(**JIT)``)."""

JIT_STRICT = dict(cache=True, nogil=True)
"""Options for the guards that test for NaN and infinity: IEEE semantics, no fastmath. With
``reassoc`` and ``nsz`` together LLVM folds ``math.isfinite(a + b)`` to True when b is NaN (seen
with numba 0.68: the fluid's NaN guard passed a NaN velocity)."""

JIT_PARALLEL = dict(JIT, parallel=True)
"""Options for the ``prange`` loops."""

JIT_PAIRS = dict(JIT, error_model="numpy")
"""Options for the SPH pair loops and the laws they inline: with ``error_model="numpy"`` a float
division by zero gives ±inf/NaN (caught by the NaN guards) instead of raising; the check
Python's model puts before every division is a branch that keeps LLVM from vectorising the
loops (the fluid pass ran 1.8× faster without it, docs/performance.md). Kept to these loops:
elsewhere (the DEM) a vectorised serial twin could sum in another order than its prange twin,
and their bitwise equality is tested."""

JIT_PAIRS_PARALLEL = dict(JIT_PAIRS, parallel=True)
"""``prange`` loops of the SPH passes."""


@intrinsic
def float_bits(typingctx, x):
    """The IEEE-754 bit pattern of a float64 as an int64 (a register move, no conversion).

    For x ≥ 0 the order of the bit patterns is the order of the numbers, so a running
    ``max`` of ``float_bits(max(x, 0))`` is a max-reduction that LLVM vectorises (a float
    max-reduction it does not, without the ``nnan`` flag that would disable the NaN guards).
    """
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def bits_float(typingctx, x):
    """Inverse of :func:`float_bits`: the float64 whose bit pattern is the int64 ``x``."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen
