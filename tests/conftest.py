"""Shared fixtures of the top-level tests."""

import numpy as np
import pytest

from shape_helpers import rotation, voxelise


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
