"""Cell-linked lists built by counting sort (DualSPHysics v5 §3.1; Domínguez et al. 2011).

The domain is a fixed box of cubic cells of side 2h/reach: every neighbour within 2h lies
within ``reach`` cells of a particle's cell (reach 1: cells of 2h, a 3×3×3 block; reach 2:
cells of h, a 5×5×5 block holding 42 % fewer candidates). Cells are numbered x fastest,
``c = cx + nx (cy + ny cz)``, so the cells cx−reach..cx+reach of one (cy, cz) row are one
contiguous range of the sorted order and a gather visits (2 reach + 1)² ranges.
Particles outside the box are clamped into its border cells; clamping is monotone and
1-Lipschitz in the cell index, so no pair within 2h is lost, only work is wasted.

``cell_start`` (ncells + 1,) and ``order`` (N,) are the counting-sort result: the particles of
cell c are ``order[cell_start[c]:cell_start[c + 1]]``, in increasing index (stable sort).
"""

from dataclasses import dataclass

import numba
import numpy as np

from ..backends.cpu.compiler import cpu
from ..precision import INDEX, JIT, REAL
from . import cell_walk
from .cell_walk import REACH

cell_coords = cpu(cell_walk.cell_coords)
row_window = cpu(cell_walk.row_window)
cell_range = cpu(cell_walk.cell_range)
block_empty = cpu(cell_walk.block_empty)


@dataclass
class CellGrid:
    """A box of cubic cells: ``origin`` (3,) m, ``cell_size`` m, ``dims`` (3,) int cells."""

    origin: np.ndarray
    cell_size: float
    dims: np.ndarray
    reach: int = REACH

    @classmethod
    def covering(cls, lo, hi, radius, reach=REACH):
        """The smallest grid of cells of side ``radius/reach`` whose box contains [lo, hi].

        A point's neighbours within ``radius`` lie within ``reach`` cells of its own cell.
        """
        if reach != REACH:
            raise ValueError(f"the kernels are compiled for reach {REACH}")
        lo = np.asarray(lo, dtype=REAL)
        hi = np.asarray(hi, dtype=REAL)
        cell_size = radius / reach
        dims = np.maximum(np.ceil((hi - lo) / cell_size).astype(INDEX), 1)
        return cls(origin=lo.copy(), cell_size=float(cell_size), dims=dims, reach=int(reach))

    @property
    def dims4(self):
        """(nx, ny, nz, reach) as the kernels take it."""
        return np.array([self.dims[0], self.dims[1], self.dims[2], self.reach], dtype=INDEX)

    @property
    def inv_cell(self):
        return 1.0 / self.cell_size

    @property
    def ncells(self):
        return int(np.prod(self.dims))


@numba.njit(**JIT)
def _cell_of(x, origin, inv_cell, dims, cell):
    for i in range(x.shape[0]):
        cx, cy, cz = cell_coords(x[i, 0], x[i, 1], x[i, 2], origin, inv_cell, dims)
        cell[i] = cx + dims[0] * (cy + dims[1] * cz)


@numba.njit(**JIT)
def _counting_sort(cell, ncells, cell_start, order):
    cell_start[:] = 0
    for i in range(cell.shape[0]):
        cell_start[cell[i] + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    for i in range(cell.shape[0]):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1


def build_cell_list(x, grid):
    """Counting sort of points ``x`` (N,3) m into ``grid``: returns (cell_start, order)."""
    n = x.shape[0]
    cell = np.empty(n, dtype=INDEX)
    _cell_of(x, grid.origin, grid.inv_cell, grid.dims4, cell)
    cell_start = np.empty(grid.ncells + 1, dtype=INDEX)
    order = np.empty(n, dtype=INDEX)
    _counting_sort(cell, grid.ncells, cell_start, order)
    return cell_start, order


@numba.njit(**JIT)
def row_ranges(px, py, pz, r2max, origin, inv_cell, dims, cell_start, out):
    """Fill ``out`` with the [start, end) ranges of ``order`` that can hold points within
    √r2max of p: the rows of the (2 REACH + 1)³ block, each cut by :func:`row_window` (the
    walk of the SPH passes). ``dims`` is (nx, ny, nz, reach); ``out`` needs (2 REACH + 1)²
    rows. Returns the number of ranges.
    """
    cx, cy, cz = cell_coords(px, py, pz, origin, inv_cell, dims)
    k = 0
    for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            x0, x1 = row_window(px, py, pz, cx, yy, zz, origin, inv_cell, dims, r2max)
            if x1 < x0:
                continue
            base = dims[0] * (yy + dims[1] * zz)
            out[k, 0] = cell_start[base + x0]
            out[k, 1] = cell_start[base + x1 + 1]
            k += 1
    return k


@numba.njit(**JIT)
def _count_pairs(q, x, radius, origin, inv_cell, dims, cell_start, order, counts):
    r2max = radius * radius
    rng = np.empty(((2 * REACH + 1) ** 2, 2), dtype=np.int64)
    for i in range(q.shape[0]):
        nr = row_ranges(q[i, 0], q[i, 1], q[i, 2], r2max, origin, inv_cell, dims, cell_start, rng)
        c = 0
        for m in range(nr):
            for k in range(rng[m, 0], rng[m, 1]):
                j = order[k]
                dx = q[i, 0] - x[j, 0]
                dy = q[i, 1] - x[j, 1]
                dz = q[i, 2] - x[j, 2]
                if dx * dx + dy * dy + dz * dz < r2max:
                    c += 1
        counts[i] = c


@numba.njit(**JIT)
def _list_pairs(q, x, radius, origin, inv_cell, dims, cell_start, order, offsets, pairs):
    r2max = radius * radius
    rng = np.empty(((2 * REACH + 1) ** 2, 2), dtype=np.int64)
    for i in range(q.shape[0]):
        nr = row_ranges(q[i, 0], q[i, 1], q[i, 2], r2max, origin, inv_cell, dims, cell_start, rng)
        c = offsets[i]
        for m in range(nr):
            for k in range(rng[m, 0], rng[m, 1]):
                j = order[k]
                dx = q[i, 0] - x[j, 0]
                dy = q[i, 1] - x[j, 1]
                dz = q[i, 2] - x[j, 2]
                if dx * dx + dy * dy + dz * dz < r2max:
                    pairs[c, 0] = i
                    pairs[c, 1] = j
                    c += 1


def neighbour_pairs(queries, x, radius, grid):
    """All (i, j) with |queries_i − x_j| < radius, found through the cell list (P, 2) int.

    Uses the same ``row_ranges`` walk as the SPH passes; ``radius`` must be ≤ the cell size.
    """
    if radius > grid.reach * grid.cell_size * (1.0 + 1e-12):
        raise ValueError("radius larger than the search reach of the grid")
    queries = np.ascontiguousarray(queries, dtype=REAL)
    x = np.ascontiguousarray(x, dtype=REAL)
    cell_start, order = build_cell_list(x, grid)
    counts = np.empty(queries.shape[0], dtype=INDEX)
    _count_pairs(queries, x, radius, grid.origin, grid.inv_cell, grid.dims4, cell_start, order,
                 counts)
    offsets = np.zeros(queries.shape[0] + 1, dtype=INDEX)
    np.cumsum(counts, out=offsets[1:])
    pairs = np.empty((offsets[-1], 2), dtype=INDEX)
    _list_pairs(queries, x, radius, grid.origin, grid.inv_cell, grid.dims4, cell_start, order,
                offsets, pairs)
    return pairs
