"""The CPU compiler of plain functions: numba ``njit`` with the options of :mod:`sphidem.precision`."""

import numba
import numpy as np

from ...precision import JIT, JIT_PAIRS, JIT_PAIRS_PARALLEL, JIT_STRICT
from ..compile import Compiler

OPTIONS = {"scalar": JIT, "pairs": JIT_PAIRS, "pairs-parallel": JIT_PAIRS_PARALLEL, "strict": JIT_STRICT,
           "inline": dict(JIT, inline="always"), "pairs-inline": dict(JIT_PAIRS, inline="always")}


def _jit(fn, options):
    return numba.njit(**OPTIONS[options])(fn)


cpu = Compiler("cpu", _jit)
"""``cpu(plain_fn)``: the function compiled for the CPU (once per process)."""

cpu_mixed = Compiler("cpu_mixed", _jit, swaps={"real": np.float32, "wide": np.float64}, literal=np.float32)
"""``cpu_mixed(plain_fn)``: the float32-pair variant (``run.precision = "mixed"``)."""
