"""Cell-linked list against brute force: random points, lattice points on cell faces, edges."""

import numpy as np

from sphidem.sph.neighbours import CellGrid, build_cell_list, neighbour_pairs


def _brute(q, x, radius):
    d2 = ((q[:, None, 0] - x[None, :, 0]) * (q[:, None, 0] - x[None, :, 0])
          + (q[:, None, 1] - x[None, :, 1]) * (q[:, None, 1] - x[None, :, 1])
          + (q[:, None, 2] - x[None, :, 2]) * (q[:, None, 2] - x[None, :, 2]))
    i, j = np.nonzero(d2 < radius * radius)
    return set(zip(i.tolist(), j.tolist()))


def _cells(q, x, radius, grid):
    p = neighbour_pairs(q, x, radius, grid)
    s = set(map(tuple, p.tolist()))
    assert len(s) == p.shape[0]  # no duplicates
    return s


def test_random_points():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.0, size=(1500, 3))
    q = rng.uniform(-0.1, 1.1, size=(300, 3))
    grid = CellGrid.covering((0, 0, 0), (1, 1, 1), 0.12)
    assert _cells(q, x, 0.12, grid) == _brute(q, x, 0.12)
    assert _cells(x, x, 0.07, grid) == _brute(x, x, 0.07)


def test_lattice_points_on_cell_faces_and_outside_the_grid():
    dp = 0.05
    radius = 4 * dp  # cells of 2dp: lattice points lie exactly on cell faces
    grid = CellGrid.covering((0, 0, 0), (0.6, 0.4, 0.4), radius)
    c = np.arange(-2, 15) * dp  # also beyond the grid on both sides (clamped)
    x = np.stack(np.meshgrid(c, c[:11], c[:11], indexing="ij"), axis=-1).reshape(-1, 3)
    got = _cells(x, x, radius, grid)
    assert got == _brute(x, x, radius)
    assert len(got) > 10 * x.shape[0]


def test_counting_sort_is_a_stable_permutation_by_cell():
    rng = np.random.default_rng(4)
    x = rng.uniform(0.0, 1.0, size=(500, 3))
    grid = CellGrid.covering((0, 0, 0), (1, 1, 1), 0.2)
    start, order = build_cell_list(x, grid)
    assert sorted(order.tolist()) == list(range(500))
    ijk = np.minimum((x / grid.cell_size).astype(int), grid.dims - 1)
    cell = ijk[:, 0] + grid.dims[0] * (ijk[:, 1] + grid.dims[1] * ijk[:, 2])
    np.testing.assert_array_equal(order, np.argsort(cell, kind="stable"))
    assert start[-1] == 500
