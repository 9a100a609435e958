"""Wendland C2 kernel: moments by 3D quadrature, gradient by finite differences, support."""

import math

import numpy as np
import pytest

from sphidem.backends.cpu.laws import wendland_alpha_d, wendland_f, wendland_w

H = 0.02


def _grid(h, n=81, shift=(0.0, 0.0, 0.0)):
    """Midpoint lattice covering [−2h, 2h]³, shifted by a fraction of a cell."""
    s = 4.0 * h / n
    c = -2.0 * h + (np.arange(n) + 0.5) * s
    x, y, z = np.meshgrid(c + shift[0] * s, c + shift[1] * s, c + shift[2] * s, indexing="ij")
    return x.ravel(), y.ravel(), z.ravel(), s ** 3


def _w_and_grad(x, y, z, h):
    a = wendland_alpha_d(h)
    r = np.sqrt(x * x + y * y + z * z)
    w = np.array([wendland_w(ri, h, a) for ri in r])
    f = np.array([wendland_f(ri, h, a) for ri in r])
    return w, f * x, f * y, f * z


def test_alpha_d_value():
    assert wendland_alpha_d(1.0) == pytest.approx(21.0 / (16.0 * math.pi))


def test_integral_of_w_is_one():
    x, y, z, dv = _grid(H, shift=(0.31, 0.17, 0.43))
    w, *_ = _w_and_grad(x, y, z, H)
    assert w.sum() * dv == pytest.approx(1.0, abs=2e-3)


def test_gradient_has_zero_mean_and_unit_first_moment():
    """∫∇W dV = 0 and ∫ x ⊗ ∇W dV = −I (the consistency that makes ∇P exact for linear P)."""
    x, y, z, dv = _grid(H, shift=(0.31, 0.17, 0.43))
    _, gx, gy, gz = _w_and_grad(x, y, z, H)
    grad = np.stack([gx, gy, gz])
    pos = np.stack([x, y, z])
    mean = grad.sum(axis=1) * dv
    assert np.abs(mean).max() * H < 1e-3
    moment = pos @ grad.T * dv
    np.testing.assert_allclose(moment, -np.eye(3), atol=3e-3)


def test_gradient_matches_finite_differences():
    a = wendland_alpha_d(H)
    rng = np.random.default_rng(1)
    for _ in range(50):
        v = rng.normal(size=3)
        v *= rng.uniform(0.05, 1.95) * H / np.linalg.norm(v)
        r = np.linalg.norm(v)
        grad = wendland_f(r, H, a) * v
        eps = 1e-7 * H
        fd = np.array([(wendland_w(np.linalg.norm(v + eps * e), H, a)
                        - wendland_w(np.linalg.norm(v - eps * e), H, a)) / (2 * eps)
                       for e in np.eye(3)])
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-9 * np.abs(fd).max())


def test_compact_support_and_peak():
    a = wendland_alpha_d(H)
    assert wendland_w(0.0, H, a) == pytest.approx(a)
    for r in (2.0 * H, 2.0 * H * (1 + 1e-12), 3.0 * H, 100.0 * H):
        assert wendland_w(r, H, a) == 0.0
        assert wendland_f(r, H, a) == 0.0
    # continuous to zero at the edge of the support
    assert 0.0 < wendland_w(2.0 * H * (1 - 1e-6), H, a) < 1e-20 * a
    # monotone decreasing on [0, 2h)
    rs = np.linspace(0, 2 * H, 200, endpoint=False)
    w = np.array([wendland_w(r, H, a) for r in rs])
    assert np.all(np.diff(w) < 0)
