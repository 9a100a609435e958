"""Rigid motion: Newton–Euler with the full inertia tensor, quaternions kept unit.

State per grain: centre of mass x, velocity v, orientation q (w, x, y, z; body→world) and the
angular momentum L in the world frame. The body axes are the principal axes, I = diag(I1, I2, I3).

One step of length Δt (symplectic Euler in the forces, exact-rotation splitting in the free
rigid-body motion):

    v ← v + F/m Δt,  x ← x + v Δt
    L ← L + T Δt
    q ← free rotation of q for Δt at fixed L: the symmetric splitting of
        H = Σ L_k²/(2 I_k) into exact rotations about body axes 1, 2, 3, 2, 1
        (Δt/2, Δt/2, Δt, Δt/2, Δt/2) (McLachlan 1993; Touma & Wisdom 1994).

Each sub-rotation is exact, so |L| and L (world) are conserved to round-off when torque-free,
the energy error stays bounded, O(Δt²), and the gyroscopic term ω × Iω is carried by the
rotation of the body axes under fixed L. ω = R I⁻¹ Rᵀ L.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT, JIT_PARALLEL


@plain
def quat_to_matrix(w, x, y, z):
    """Rotation matrix (body→world) of the unit quaternion (w, x, y, z), as 9 scalars row-major."""
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@plain
def rotate_about_body_axis(q, axis, angle):
    """q ← q ⊗ (cos(θ/2), sin(θ/2) e_axis): rotation about the body's own axis."""
    c = math.cos(0.5 * angle)
    s = math.sin(0.5 * angle)
    w, x, y, z = q[0], q[1], q[2], q[3]
    if axis == 0:
        q[0], q[1], q[2], q[3] = c * w - s * x, c * x + s * w, c * y + s * z, c * z - s * y
    elif axis == 1:
        q[0], q[1], q[2], q[3] = c * w - s * y, c * x - s * z, c * y + s * w, c * z + s * x
    else:
        q[0], q[1], q[2], q[3] = c * w - s * z, c * x + s * y, c * y - s * x, c * z + s * w


@plain
def body_momentum(q, lx, ly, lz):
    r = quat_to_matrix(q[0], q[1], q[2], q[3])
    return (r[0] * lx + r[3] * ly + r[6] * lz,
            r[1] * lx + r[4] * ly + r[7] * lz,
            r[2] * lx + r[5] * ly + r[8] * lz)


@plain
def free_rotation(q, lx, ly, lz, i1, i2, i3, dt):
    """Advance q (in place) by Δt of torque-free motion at world angular momentum L."""
    inertia = (i1, i2, i3)
    for k in range(5):  # axes 1, 2, 3, 2, 1 for Δt/2, Δt/2, Δt, Δt/2, Δt/2
        axis = 2 - abs(2 - k)
        frac = 1.0 if k == 2 else 0.5
        lb = body_momentum(q, lx, ly, lz)
        rotate_about_body_axis(q, axis, lb[axis] / inertia[axis] * frac * dt)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for a in range(4):
        q[a] /= norm


@plain
def angular_velocity(q, lx, ly, lz, i1, i2, i3):
    """ω (world) = R I⁻¹ Rᵀ L."""
    r = quat_to_matrix(q[0], q[1], q[2], q[3])
    bx, by, bz = body_momentum(q, lx, ly, lz)
    bx /= i1
    by /= i2
    bz /= i3
    return (r[0] * bx + r[1] * by + r[2] * bz,
            r[3] * bx + r[4] * by + r[5] * bz,
            r[6] * bx + r[7] * by + r[8] * bz)


@plain(options="inline")
def integrate_body(g, x, v, q, L, omega, force, torque, mass, inertia, fixed, dt):
        if fixed[g]:
            return
        inv_m = 1.0 / mass[g]
        for a in range(3):
            v[g, a] += force[g, a] * inv_m * dt
            x[g, a] += v[g, a] * dt
            L[g, a] += torque[g, a] * dt
        free_rotation(q[g], L[g, 0], L[g, 1], L[g, 2], inertia[g, 0], inertia[g, 1], inertia[g, 2], dt)
        wx, wy, wz = angular_velocity(q[g], L[g, 0], L[g, 1], L[g, 2], inertia[g, 0], inertia[g, 1], inertia[g, 2])
        omega[g, 0] = wx
        omega[g, 1] = wy
        omega[g, 2] = wz


@plain(options="inline")
def rotation_body(g, q, rot):
    """``rot[g]``: the body→world matrix of grain g's quaternion."""
    r = quat_to_matrix(q[g, 0], q[g, 1], q[g, 2], q[g, 3])
    for a in range(3):
        for b in range(3):
            rot[g, a, b] = r[3 * a + b]


_integrate_body = cpu(integrate_body)
_angular_velocity = cpu(angular_velocity)


@numba.njit(**JIT_PARALLEL)
def integrate(x, v, q, L, omega, force, torque, mass, inertia, fixed, dt):
    """One step for every grain (arrays (G, 3), q (G, 4)); ``fixed`` grains do not move."""
    for g in numba.prange(x.shape[0]):
        _integrate_body(g, x, v, q, L, omega, force, torque, mass, inertia, fixed, dt)


@numba.njit(**JIT_PARALLEL)
def update_omega(q, L, inertia, omega):
    """ω from q and L for every grain."""
    for g in numba.prange(q.shape[0]):
        wx, wy, wz = _angular_velocity(q[g], L[g, 0], L[g, 1], L[g, 2], inertia[g, 0], inertia[g, 1], inertia[g, 2])
        omega[g, 0] = wx
        omega[g, 1] = wy
        omega[g, 2] = wz


_rotation_body = cpu(rotation_body)


@numba.njit(**JIT)
def _rotations(q, rot):
    for g in range(q.shape[0]):
        _rotation_body(g, q, rot)


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(G, 3, 3) body→world matrices of quaternions (G, 4)."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    rot = np.empty((q.shape[0], 3, 3))
    _rotations(q, rot)
    return rot


def quat_from_matrix(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w ≥ 0, of a rotation matrix (3, 3)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(r).as_quat()
    q = np.array([w, x, y, z])
    return q if w >= 0 else -q


def angular_momentum(q: np.ndarray, omega: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """L (world) = R I Rᵀ ω for arrays q (G, 4), ω (G, 3), principal moments (G, 3)."""
    r = rotation_matrices(q)
    body = np.einsum("gji,gj->gi", r, omega) * inertia
    return np.einsum("gij,gj->gi", r, body)
