"""Cell lists on the device: each particle's cell, a sort by (cell, index), the cells' starts.

The sort key is cell·N + index, unique per particle, so any sort gives the order of the CPU's
stable counting sort (:func:`sphidem.sph.neighbours.build_cell_list`). CuPy sorts it on the GPU
(numba-cuda has no sort); under numba's CUDA simulator, or without CuPy, NumPy sorts a host copy.
"""

import numpy as np
from numba import config, cuda

from ...sph.cell_walk import cell_coords
from .compiler import gpu

_cell_coords = gpu(cell_coords)

THREADS = 32 if config.ENABLE_CUDASIM else 128
"""Threads per block of the one-thread-per-item kernels (the simulator starts a Python thread for
each, so its blocks are small)."""


CHUNKS = 256
"""Fixed chunks of the per-body reductions (one thread each, summed on the host in chunk order)."""


def blocks(n):
    """Blocks of :data:`THREADS` covering n items (at least one)."""
    return max((int(n) + THREADS - 1) // THREADS, 1)


@cuda.jit
def _keys(x, origin, inv_cell, dims, key):
    i = cuda.grid(1)
    if i < x.shape[0]:
        cx, cy, cz = _cell_coords(x[i, 0], x[i, 1], x[i, 2], origin, inv_cell, dims)
        key[i] = (cx + dims[0] * (cy + dims[1] * cz)) * x.shape[0] + i


@cuda.jit
def _starts(key, order, n, ncells, cell_start):
    # entry k marks the starts of the cells from the previous entry's (exclusive) to its own
    k = cuda.grid(1)
    if k <= n:
        prev = key[order[k - 1]] // n if k > 0 else -1
        cur = key[order[k]] // n if k < n else ncells
        for c in range(prev + 1, cur + 1):
            cell_start[c] = k


def _cupy():
    if config.ENABLE_CUDASIM:
        return None
    try:
        import cupy
    except ImportError:
        return None
    return cupy


def _argsort(d_key):
    cp = _cupy()
    if cp is not None:
        return cuda.as_cuda_array(cp.argsort(cp.asarray(d_key)).astype(cp.int64))
    return cuda.to_device(np.argsort(d_key.copy_to_host(), kind="stable").astype(np.int64))


def build_cell_list(d_x, grid, d_origin, d_dims):
    """Counting-sort equivalent of :func:`sphidem.sph.neighbours.build_cell_list` on the device:
    returns (cell_start (ncells + 1,), order (N,)) as device arrays."""
    n = d_x.shape[0]
    ncells = grid.ncells
    d_start = cuda.device_array(ncells + 1, np.int64)
    if n == 0:
        d_start.copy_to_device(np.zeros(ncells + 1, np.int64))
        return d_start, cuda.device_array(0, np.int64)
    d_key = cuda.device_array(n, np.int64)
    _keys[blocks(n), THREADS](d_x, d_origin, grid.inv_cell, d_dims, d_key)
    d_order = _argsort(d_key)
    _starts[blocks(n + 1), THREADS](d_key, d_order, n, ncells, d_start)
    return d_start, d_order
