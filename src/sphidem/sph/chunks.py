"""Fixed chunks of the fluid pass, and the DBC wall density rate summed from them.

A DBC boundary particle b evolves by dρ_b/dt = ρ_b Σ_f (m_f/ρ_f) v_bf·∇_bW_bf over its fluid
neighbours (Crespo et al. 2007). Every term belongs to a fluid–boundary pair that the fluid pass
evaluates anyway (v_bf·r_bf = v_fb·r_fb, the same F(r)), so the fluid pass hands it to the
boundary particle instead of a second gather from every wall particle (most of a small tank's
particles are walls: that gather was 30 % of a step of the demo).

Several fluid particles add to one boundary particle, so the additions must not race and their
order must not depend on the number of threads. The fluid entries (cell order) are cut into
:func:`n_chunks` fixed chunks, a function of the number of fluid particles only. The particles
of a chunk lie in cells c_first..c_last, so the boundary entries they reach lie in cells
c_first − R..c_last + R, R = reach (1 + n_x + n_x n_y) (the block of cells a gather visits): one
window of the sorted boundary entries. Chunk c adds into its own window of a flat buffer and
:func:`wall_rates` adds the windows in chunk order. One thread or many, the sums are the same
bits.

(Evaluating each fluid–fluid pair once as well, its reaction into such windows, was tried: on
the demo it saved 8 % of the fluid pass on one thread and lost on two, the first chunks in the
cell order holding most of the pairs; the shorter rows also vectorise worse.)
"""

import numba
import numpy as np
from numba import prange

from ..precision import INDEX, JIT, JIT_PARALLEL, REAL
from .neighbours import REACH

CHUNK_PARTICLES = 256
"""Fluid particles per chunk (at most :data:`MAX_CHUNKS`): enough work per chunk that zeroing
and summing its window stays a small part of it."""

MAX_CHUNKS = 64
"""Upper bound on the chunks, so that up to 64 threads share the fluid pass."""

_BLOCKS = 64
"""Fixed blocks of boundary entries in :func:`wall_rates` (its parallel loop)."""


def n_chunks(n_fluid):
    """Number of fixed chunks of the fluid pass for ``n_fluid`` particles (≥ 1)."""
    return int(min(MAX_CHUNKS, max(1, n_fluid // CHUNK_PARTICLES)))


@numba.njit(**JIT)
def _cell(fcol, k, origin, inv_cell, dims):
    cx = min(max(int((fcol[0, k] - origin[0]) * inv_cell), 0), dims[0] - 1)
    cy = min(max(int((fcol[1, k] - origin[1]) * inv_cell), 0), dims[1] - 1)
    cz = min(max(int((fcol[2, k] - origin[2]) * inv_cell), 0), dims[2] - 1)
    return cx + dims[0] * (cy + dims[1] * cz)


@numba.njit(**JIT)
def _layout(fcol, count, origin, inv_cell, dims, b_start, with_walls, layout):
    n = fcol.shape[1]
    ncells = dims[0] * dims[1] * dims[2]
    reach = REACH * (1 + dims[0] + dims[0] * dims[1])
    off = 0
    for c in range(count):
        k0 = (n * c) // count
        k1 = (n * (c + 1)) // count
        lo = 0
        hi = 0
        if with_walls and k1 > k0:
            first = _cell(fcol, k0, origin, inv_cell, dims)
            last = _cell(fcol, k1 - 1, origin, inv_cell, dims)
            lo = b_start[max(first - reach, 0)]
            hi = b_start[min(last + reach, ncells - 1) + 1]
        layout[c, 0] = k0
        layout[c, 1] = k1
        layout[c, 2] = lo
        layout[c, 3] = hi
        layout[c, 4] = off
        off += hi - lo
    return off


class ChunkBuffers:
    """The chunks' window buffer, kept between force evaluations (grown when a layout needs
    more)."""

    def __init__(self):
        self.bsum = np.empty(0, REAL)

    def layout(self, fcol, grid, b_start, with_walls, count=None):
        """The chunks of fluid columns ``fcol`` (cell order): returns (layout (C, 5), bsum).

        Row c of ``layout``: the chunk's fluid entries [k0, k1), its window [start, end) of the
        boundary entries and the window's offset in ``bsum``. Without ``with_walls`` (mDBC: the
        walls' density comes from their ghost nodes) the windows are empty and ``bsum`` has
        length 0. ``count`` overrides :func:`n_chunks` (tests).
        """
        c = n_chunks(fcol.shape[1]) if count is None else int(count)
        layout = np.empty((c, 5), INDEX)
        size = _layout(fcol, c, grid.origin, grid.inv_cell, grid.dims4, b_start, bool(with_walls), layout)
        if self.bsum.shape[0] < size:
            self.bsum = np.empty(size + size // 4, REAL)
        return layout, self.bsum[:size]


@numba.njit(**JIT_PARALLEL)
def wall_rates(layout, bsum, b_order, brho, out):
    """DBC dρ_b/dt = ρ_b Σ (m_f/ρ_f) v_bf·∇_bW_bf of every boundary particle (0 with no fluid in
    reach), its chunks' window values added in chunk order. ``b_order`` maps boundary entries to
    particles; ``brho`` and ``out`` are per particle."""
    m = b_order.shape[0]
    for q in prange(_BLOCKS):
        j0 = (m * q) // _BLOCKS
        j1 = (m * (q + 1)) // _BLOCKS
        # the windows' starts and ends grow with c: the chunks meeting [j0, j1) are c0..c1−1
        c0 = 0
        while c0 < layout.shape[0] and layout[c0, 3] <= j0:
            c0 += 1
        c1 = c0
        while c1 < layout.shape[0] and layout[c1, 2] < j1:
            c1 += 1
        for j in range(j0, j1):
            s = 0.0
            for c in range(c0, c1):
                if layout[c, 2] <= j < layout[c, 3]:
                    s += bsum[layout[c, 4] + j - layout[c, 2]]
            b = b_order[j]
            out[b] = brho[b] * s
