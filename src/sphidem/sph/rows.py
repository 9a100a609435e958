"""Cell-ordered rows of particle state, the memory layout of the gather loops.

A pass reads, for every neighbour, its position, velocity, density and pressure. Stored as one
row of 8 numbers ``[x, y, z, vx, vy, vz, ρ, P]`` (64 bytes in float64: one cache line) in the
order of the cell list, the neighbours of one cell row are consecutive rows: the loops walk
``rows[start:end]`` with no index indirection and each neighbour costs one line. Packing
costs one copy per interaction; the fluid pass ran 25-30 % faster with it (measured on the
Lobovsky benchmark, ``docs/performance.md``).
"""

import numba
import numpy as np

from ..precision import JIT, REAL

WIDTH = 8
"""Columns of a row: x, y, z (0-2), vx, vy, vz (3-5), ρ (6), P (7)."""


@numba.njit(**JIT)
def _pack(x, v, rho, p, order, out):
    for k in range(order.shape[0]):
        j = order[k]
        out[k, 0] = x[j, 0]
        out[k, 1] = x[j, 1]
        out[k, 2] = x[j, 2]
        out[k, 3] = v[j, 0]
        out[k, 4] = v[j, 1]
        out[k, 5] = v[j, 2]
        out[k, 6] = rho[j]
        out[k, 7] = p[j]


def pack_rows(x, v, rho, p, order):
    """Rows (N, 8) of particles ``order`` (the cell-list order): row k is particle order[k]."""
    out = np.empty((order.shape[0], WIDTH), REAL)
    _pack(x, v, rho, p, order, out)
    return out


def position_rows(x, rho, order):
    """Rows with position and density only (velocity and pressure 0), for the mDBC
    interpolation, which reads nothing else."""
    return pack_rows(x, np.zeros((x.shape[0], 3), REAL), rho, np.zeros(x.shape[0], REAL), order)
