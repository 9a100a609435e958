"""The CPU compiler of plain functions: numba ``njit`` with the options of :mod:`sphidem.precision`."""

import numba

from ...precision import JIT, JIT_PAIRS
from ..compile import Compiler


def _jit(fn, options):
    return numba.njit(**(JIT_PAIRS if options == "pairs" else JIT))(fn)


cpu = Compiler("cpu", _jit)
"""``cpu(plain_fn)``: the function compiled for the CPU (once per process)."""
