"""Cell-ordered columns of particle state, the memory layout of the gather loops.

A pass reads, for every neighbour, its position, velocity, density and pressure. They are
stored as 8 columns ``[x, y, z, vx, vy, vz, ρ, P]`` of one (8, N) array in the order of the
cell list: the neighbours of one cell row are consecutive entries of every column, so the inner
loop of a pass walks ``cols[:, start:end]`` with unit stride and no index indirection, which
is the form LLVM vectorises (4 pairs per AVX2/AVX-512 instruction; the same layout coalesces
on a GPU). Packing costs one copy per interaction into buffers kept between calls.
"""

import numba
import numpy as np

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT, REAL

WIDTH = 8
"""Columns: x, y, z (0-2), vx, vy, vz (3-5), ρ (6), P (7)."""


@plain(options="inline")
def pack_body(k, x, v, rho, p, order, out):
    """Column entry k: the state of particle ``order[k]``."""
    j = order[k]
    out[0, k] = x[j, 0]
    out[1, k] = x[j, 1]
    out[2, k] = x[j, 2]
    out[3, k] = v[j, 0]
    out[4, k] = v[j, 1]
    out[5, k] = v[j, 2]
    out[6, k] = rho[j]
    out[7, k] = p[j]


_pack_body = cpu(pack_body)


@numba.njit(**JIT)
def _pack(x, v, rho, p, order, out):
    for k in range(order.shape[0]):
        _pack_body(k, x, v, rho, p, order, out)


def pack_columns(x, v, rho, p, order, out=None):
    """Columns (8, N) of particles ``order`` (the cell-list order): entry k is particle
    order[k]. ``out``, if given and of the right shape, is filled instead of a new array."""
    n = order.shape[0]
    if out is None or out.shape != (WIDTH, n):
        out = np.empty((WIDTH, n), REAL)
    _pack(x, v, rho, p, order, out)
    return out


def position_columns(x, rho, order):
    """Columns with position and density only (velocity and pressure 0), for the mDBC
    interpolation, which reads nothing else."""
    return pack_columns(x, np.zeros((x.shape[0], 3), REAL), rho, np.zeros(x.shape[0], REAL), order)
