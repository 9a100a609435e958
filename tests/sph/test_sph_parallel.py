"""The prange kernels and their serial twins give bitwise identical states."""

import numba
import numpy as np
import pytest

from sphidem.sph import dam_break_case


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                    reason="one thread: the parallel loops would run as the serial ones")
@pytest.mark.parametrize("boundary", ["dbc", "mdbc"])
def test_parallel_equals_serial_bitwise(boundary):
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)  # a fixture may have pinned one
    states = []
    for parallel in (False, True):
        case = dam_break_case(0.03, boundary=boundary, parallel=parallel, resort_every=3)
        s = case.system
        for _ in range(8):
            s.step()
        states.append((s.state.fluid_x.copy(), s.state.fluid_v.copy(), s.state.fluid_rho.copy(), s.state.bound_rho.copy(),
                       s.state.bound_acc.copy(), s.state.t))
    for a, b in zip(*states):
        assert np.array_equal(a, b)


def test_the_nan_guard_sees_one_nan_in_any_array():
    # with the fastmath flags of the pair loops LLVM folded isfinite(a + b) to True for a NaN b
    from sphidem.run.guards import all_finite

    x, v, rho, brho = np.zeros((6, 3)), np.zeros((6, 3)), np.ones(6), np.ones(4)
    assert all_finite(x, v, rho, brho)
    for arr, idx in ((x, (2, 0)), (v, (5, 1)), (rho, 3), (brho, 1)):
        for bad in (np.nan, np.inf, -np.inf):
            keep = arr[idx]
            arr[idx] = bad
            assert not all_finite(x, v, rho, brho), (arr.shape, idx, bad)
            arr[idx] = keep
