"""Trilinear level set φ and its gradient over many points (numba loops; the law is
:mod:`sphidem.physics.levelset`).

``phi`` is a grid of signed distances (φ > 0 inside) in the grain's principal frame.
"""

from __future__ import annotations

import numba
import numpy as np

from ..backends.cpu.laws import phi_grad_flat
from ..precision import JIT, JIT_PARALLEL


@numba.njit(**JIT)
def phi_grad(phi, ox, oy, oz, inv_h, x, y, z):
    """φ and ∇φ at the body-frame point (x, y, z): returns (φ, gx, gy, gz)."""
    nx, ny, nz = phi.shape
    return phi_grad_flat(phi.ravel(), 0, nx, ny, nz, ox, oy, oz, inv_h, x, y, z)


@numba.njit(**JIT_PARALLEL)
def eval_points(phi, origin, inv_h, points, out_phi, out_grad):
    """φ and ∇φ at many body-frame points (n, 3) → out_phi (n,), out_grad (n, 3)."""
    for p in numba.prange(points.shape[0]):
        value, gx, gy, gz = phi_grad(phi, origin[0], origin[1], origin[2], inv_h,
                                     points[p, 0], points[p, 1], points[p, 2])
        out_phi[p] = value
        out_grad[p, 0] = gx
        out_grad[p, 1] = gy
        out_grad[p, 2] = gz


@numba.njit(**JIT_PARALLEL)
def eval_transformed(phi, origin, inv_h, rot, shift, points, out_phi, out_grad):
    """φ, ∇φ (body frame) at points given in another frame: x_body = rot·x + shift.

    The body is written inline in the prange loop so that LLVM can vectorise it.
    """
    for p in numba.prange(points.shape[0]):
        x = points[p, 0]
        y = points[p, 1]
        z = points[p, 2]
        bx = rot[0, 0] * x + rot[0, 1] * y + rot[0, 2] * z + shift[0]
        by = rot[1, 0] * x + rot[1, 1] * y + rot[1, 2] * z + shift[1]
        bz = rot[2, 0] * x + rot[2, 1] * y + rot[2, 2] * z + shift[2]
        value, gx, gy, gz = phi_grad(phi, origin[0], origin[1], origin[2], inv_h, bx, by, bz)
        out_phi[p] = value
        out_grad[p, 0] = gx
        out_grad[p, 1] = gy
        out_grad[p, 2] = gz


def evaluate(phi: np.ndarray, origin: np.ndarray, spacing: float, points: np.ndarray):
    """φ (n,) and ∇φ (n, 3) at body-frame points (n, 3) — convenience wrapper."""
    points = np.ascontiguousarray(points, dtype=phi.dtype).reshape(-1, 3)
    out_phi = np.empty(points.shape[0], dtype=phi.dtype)
    out_grad = np.empty((points.shape[0], 3), dtype=phi.dtype)
    eval_points(phi, np.asarray(origin, dtype=phi.dtype), 1.0 / spacing, points, out_phi, out_grad)
    return out_phi, out_grad
