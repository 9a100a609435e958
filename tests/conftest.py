"""Shared fixtures of the top-level tests."""

import os

# The CUDA backend's tests run its kernels in numba's simulator (no GPU in CI); numba reads this
# when it is first imported. Set NUMBA_ENABLE_CUDASIM=0 to run them on a real GPU.
os.environ.setdefault("NUMBA_ENABLE_CUDASIM", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from shape_helpers import rotation, voxelise  # noqa: E402


@pytest.fixture
def rotated_ellipsoid():
    """Factory: mask of an ellipsoid with semi-axes ``a`` (voxels), rotated by R."""

    def make(a):
        a = np.asarray(a, float)
        rot = rotation([1.0, 2.0, 0.5], 0.7)

        def inside(p):
            body = p @ rot  # rows: rotᵀ·p
            return np.sum((body / a) ** 2, axis=-1) < 1.0

        mask, centre = voxelise(inside, a.max())
        return mask, centre, rot

    return make
