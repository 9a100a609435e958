"""Level sets of voxelised analytic shapes against their exact mass properties (issue 2).

Tolerances: once the smallest semi-axis is >= 10 voxels, volume within 1 % and principal
moments within 2 % (the voxelisation itself errs by ~0.3 % in volume at 10 voxels, the rest is
the smoothing, re-levelled to first order); centre of mass within 0.5 voxel; principal axes
recovered to within a few degrees where the moments are distinct.
"""

import numpy as np
import pytest

from sphidem.grains import from_mask
from shape_helpers import voxelise


def check(shape, centre, volume, moments, axes=None):
    assert shape.volume == pytest.approx(volume, rel=0.01)
    got = np.sort(shape.principal_moments)
    np.testing.assert_allclose(got, np.sort(moments), rtol=0.02)
    assert np.linalg.norm(shape.image_center_of_mass - centre) < 0.5
    if axes is not None:
        order = np.argsort(moments)
        for k in range(3):
            found = shape.image_axes[:, np.argsort(shape.principal_moments)[k]]
            assert abs(found @ axes[:, order[k]]) > np.cos(np.radians(3.0))


@pytest.mark.parametrize("radius", [10, 14, 20])
def test_sphere(radius):
    mask, centre = voxelise(lambda p: np.linalg.norm(p, axis=-1) < radius, radius)
    shape = from_mask(mask, 1.0, 1.0)
    v = 4 / 3 * np.pi * radius**3
    check(shape, centre, v, np.full(3, 0.4 * v * radius**2))


@pytest.mark.parametrize("size", [(20, 24, 30), (20, 40, 26)])
def test_box(size):
    half = np.asarray(size) / 2
    mask, centre = voxelise(lambda p: np.all(np.abs(p) < half, axis=-1), half.max())
    shape = from_mask(mask, 1.0, 1.0)
    v = float(np.prod(size))
    l2 = np.asarray(size, float) ** 2
    moments = v / 12 * np.array([l2[1] + l2[2], l2[0] + l2[2], l2[0] + l2[1]])
    check(shape, centre, v, moments, np.eye(3))


@pytest.mark.parametrize("scale", [1.0, 1.5])
def test_rotated_ellipsoid(rotated_ellipsoid, scale):
    a = np.array([10.0, 14.0, 20.0]) * scale
    mask, centre, rot = rotated_ellipsoid(a)
    shape = from_mask(mask, 1.0, 1.0)
    v = 4 / 3 * np.pi * np.prod(a)
    a2 = a**2
    moments = v / 5 * np.array([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]])
    check(shape, centre, v, moments, rot)


def test_voxel_size_and_density_scale_properties():
    radius = 10
    mask, centre = voxelise(lambda p: np.linalg.norm(p, axis=-1) < radius, radius)
    s, rho = 2e-4, 2650.0
    unit = from_mask(mask, 1.0, 1.0)
    real = from_mask(mask, s, rho)
    assert real.volume == pytest.approx(unit.volume * s**3, rel=1e-9)
    assert real.mass == pytest.approx(unit.volume * s**3 * rho, rel=1e-9)
    np.testing.assert_allclose(real.principal_moments, unit.principal_moments * rho * s**5, rtol=1e-9)
    np.testing.assert_allclose(real.image_center_of_mass, centre * s, atol=0.5 * s)
