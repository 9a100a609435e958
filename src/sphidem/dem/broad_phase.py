"""Broad phase: candidate grain pairs from a cell grid over bounding spheres, O(G).

Cells are at least as large as the largest bounding diameter, so every pair whose bounding
spheres overlap (|x_i − x_j| < R_i + R_j) lies in neighbouring cells. Grains are binned by a
counting sort; pairs come out sorted by (i, j), i < j, which keeps everything downstream
deterministic and lets contact histories be matched between steps by a merge.
"""

from __future__ import annotations

import numba
import numpy as np

from ..precision import JIT


@numba.njit(**JIT)
def _bin(x, cell):
    g_count = x.shape[0]
    lo = np.empty(3)
    dims = np.empty(3, dtype=np.int64)
    for a in range(3):
        lo[a] = x[:, a].min()
        dims[a] = int((x[:, a].max() - lo[a]) / cell) + 1
    # bound the grid size for widely spread grains: coarsen cells (still correct, just more tests)
    while dims[0] * dims[1] * dims[2] > 8 * g_count + 64:
        cell *= 2.0
        for a in range(3):
            dims[a] = int((x[:, a].max() - lo[a]) / cell) + 1
    n_cells = dims[0] * dims[1] * dims[2]
    cell_of = np.empty(g_count, dtype=np.int64)
    ijk = np.empty((g_count, 3), dtype=np.int64)
    for g in range(g_count):
        for a in range(3):
            ijk[g, a] = min(int((x[g, a] - lo[a]) / cell), dims[a] - 1)
        cell_of[g] = (ijk[g, 0] * dims[1] + ijk[g, 1]) * dims[2] + ijk[g, 2]
    start = np.zeros(n_cells + 1, dtype=np.int64)
    for g in range(g_count):
        start[cell_of[g] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(g_count, dtype=np.int64)
    for g in range(g_count):
        order[fill[cell_of[g]]] = g
        fill[cell_of[g]] += 1
    return dims, ijk, start, order


@numba.njit(**JIT)
def _scan(x, radius, dims, ijk, start, order, pairs, count_only):
    g_count = x.shape[0]
    n = 0
    buf = np.empty(g_count, dtype=np.int64)
    for i in range(g_count):
        nb = 0
        for a in range(max(ijk[i, 0] - 1, 0), min(ijk[i, 0] + 2, dims[0])):
            for b in range(max(ijk[i, 1] - 1, 0), min(ijk[i, 1] + 2, dims[1])):
                for c in range(max(ijk[i, 2] - 1, 0), min(ijk[i, 2] + 2, dims[2])):
                    cid = (a * dims[1] + b) * dims[2] + c
                    for s in range(start[cid], start[cid + 1]):
                        j = order[s]
                        if j <= i:
                            continue
                        dx = x[j, 0] - x[i, 0]
                        dy = x[j, 1] - x[i, 1]
                        dz = x[j, 2] - x[i, 2]
                        r = radius[i] + radius[j]
                        if dx * dx + dy * dy + dz * dz < r * r:
                            buf[nb] = j
                            nb += 1
        if not count_only:
            js = np.sort(buf[:nb])
            for t in range(nb):
                pairs[n + t, 0] = i
                pairs[n + t, 1] = js[t]
        n += nb
    return n


def candidate_pairs(x: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(P, 2) int64 pairs i < j with overlapping bounding spheres, sorted by (i, j)."""
    if x.shape[0] < 2:
        return np.zeros((0, 2), dtype=np.int64)
    cell = 2.0 * float(radius.max())
    dims, ijk, start, order = _bin(x, cell)
    dummy = np.zeros((0, 2), dtype=np.int64)
    n = _scan(x, radius, dims, ijk, start, order, dummy, True)
    pairs = np.empty((n, 2), dtype=np.int64)
    _scan(x, radius, dims, ijk, start, order, pairs, False)
    return pairs
