"""Numeric choices made in one place: the dtype of the hot arrays and the numba options.

``REAL`` is the floating-point type of every state array (positions, velocities, level-set
grids, ...). float64 by default; benchmarks decide whether a float32 path is worth it.
"""

import numpy as np

REAL = np.float64
"""dtype of the hot arrays."""

INDEX = np.int64
"""dtype of index arrays (cell lists, neighbour and node ids)."""

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
"""Restricted fastmath set: no ``nnan``/``ninf``, so NaN checks keep working."""

JIT = dict(cache=True, fastmath=FASTMATH, nogil=True)
"""Options for scalar and serial kernels (``numba.njit(**JIT)``)."""

JIT_PARALLEL = dict(JIT, parallel=True)
"""Options for the ``prange`` loops."""
