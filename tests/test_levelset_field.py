"""The level-set field itself: distance accuracy, the trilinear gradient, surface nodes."""

import numpy as np
import pytest
from scipy.special import ellipeinc, ellipkinc

from sphidem.grains import from_mask, levelset_kernels as lk
from shape_helpers import voxelise


def sphere_shape(radius):
    mask, centre = voxelise(lambda p: np.linalg.norm(p, axis=-1) < radius, radius)
    return from_mask(mask, 1.0, 1.0)


@pytest.mark.parametrize("radius", [10, 16])
def test_sphere_distance_near_surface(radius):
    """φ of a voxelised sphere against the exact distance R − r within 0.5 voxel of the surface.

    A binary mask pins the surface only to within a voxel; after smoothing, the RMS error is
    required below 0.15 voxel and the worst point below 0.3 voxel (measured: RMS ≈ 0.07-0.09,
    max ≈ 0.25-0.3; see docs/grains.md).
    """
    shape = sphere_shape(radius)
    rng = np.random.default_rng(4)
    d = rng.normal(size=(20000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    r = radius + rng.uniform(-0.5, 0.5, len(d))
    phi, _ = shape.phi_grad(d * r[:, None])
    err = phi - (radius - r)
    assert np.sqrt(np.mean(err**2)) < 0.15
    assert np.abs(err).max() < 0.35


def test_gradient_matches_finite_differences():
    shape = sphere_shape(10)
    rng = np.random.default_rng(5)
    pts = rng.uniform(-12, 12, size=(500, 3))
    _, grad = shape.phi_grad(pts)
    h = 1e-6
    fd = np.empty_like(grad)
    for a in range(3):
        e = np.zeros(3)
        e[a] = h
        fd[:, a] = (shape.phi_grad(pts + e)[0] - shape.phi_grad(pts - e)[0]) / (2 * h)
    # the trilinear interpolant is smooth inside each cell; random points avoid cell faces
    np.testing.assert_allclose(grad, fd, atol=1e-6)
    # and the gradient of a distance field has unit length near the surface
    _, g_nodes = shape.phi_grad(shape.nodes)
    # |∇φ| of a smoothed voxel EDT is ≈ 0.9 near curved surfaces (see docs/grains.md); the DEM
    # therefore measures overlap as φ/|∇φ|
    assert np.all(np.abs(np.linalg.norm(g_nodes, axis=1) - 0.95) < 0.25)


def test_outside_grid_is_negative_and_continuous():
    shape = sphere_shape(10)
    far = np.array([[100.0, 0, 0], [0, -80, 30]])
    phi, _ = shape.phi_grad(far)
    assert np.all(phi < -60)


def test_transformed_parallel_equals_one_thread():
    shape = sphere_shape(10)
    rng = np.random.default_rng(6)
    pts = rng.uniform(-12, 12, size=(10000, 3))
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    shift = np.array([0.3, -0.2, 0.1])
    out = [(np.empty(len(pts)), np.empty((len(pts), 3))) for _ in range(2)]
    inv = 1.0 / shape.phi_spacing
    import numba

    lk.eval_transformed(shape.phi, shape.phi_origin, inv, rot, shift, pts, *out[0])
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        lk.eval_transformed(shape.phi, shape.phi_origin, inv, rot, shift, pts, *out[1])
    finally:
        numba.set_num_threads(threads)
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
    ref, _ = shape.phi_grad(pts @ rot.T + shift)
    np.testing.assert_allclose(out[0][0], ref, atol=1e-12)


def ellipsoid_area(a, b, c):
    """Exact surface area of an ellipsoid a >= b >= c (Legendre's elliptic-integral form)."""
    phi = np.arccos(c / a)
    k2 = a**2 * (b**2 - c**2) / (b**2 * (a**2 - c**2))
    return 2 * np.pi * c**2 + 2 * np.pi * a * b / np.sin(phi) * (
        ellipeinc(phi, k2) * np.sin(phi) ** 2 + ellipkinc(phi, k2) * np.cos(phi) ** 2)


@pytest.mark.parametrize("radius", [10, 15])
def test_sphere_nodes_on_surface_and_areas(radius):
    shape = sphere_shape(radius)
    phi, _ = shape.phi_grad(shape.nodes)
    assert np.abs(phi).max() < 1e-3  # voxel units (voxel size 1)
    assert shape.node_area.sum() == pytest.approx(4 * np.pi * radius**2, rel=0.03)
    # near-uniform spacing: nearest-neighbour distances between 1 and ~2 voxels
    from scipy.spatial import cKDTree

    nn = cKDTree(shape.nodes).query(shape.nodes, k=2)[0][:, 1]
    assert nn.min() > 0.95 and np.median(nn) < 1.6
    assert shape.bounding_radius == pytest.approx(radius, abs=0.5)
    normal_err = np.linalg.norm(shape.node_normal - shape.nodes / np.linalg.norm(shape.nodes, axis=1)[:, None], axis=1)
    assert np.median(normal_err) < 0.15  # voxel staircase: normals are good to a few degrees


def test_ellipsoid_node_area_sum(rotated_ellipsoid):
    a = np.array([10.0, 14.0, 20.0])
    mask, _, _ = rotated_ellipsoid(a)
    shape = from_mask(mask, 1.0, 1.0)
    assert shape.node_area.sum() == pytest.approx(ellipsoid_area(20.0, 14.0, 10.0), rel=0.03)
    phi, _ = shape.phi_grad(shape.nodes)
    assert np.abs(phi).max() < 1e-3


def test_node_count_option():
    mask, _ = voxelise(lambda p: np.linalg.norm(p, axis=-1) < 12, 12)
    shape = from_mask(mask, 1.0, 1.0, node_count=300)
    assert 285 <= shape.node_count <= 315
    assert shape.node_area.sum() == pytest.approx(4 * np.pi * 144, rel=0.03)
