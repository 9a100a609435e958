"""Damping ratio that delivers a requested restitution for a node-based (nonlinear) contact.

A contact of N nodes with the same overlap is linear, F = K δ, and the linear spring–dashpot
gives e = exp(−πζ/√(1 − ζ²)). When more nodes touch as the overlap grows (a sphere on a plane:
F ∝ δ²; an edge: F ∝ δ²-δ³) the contact stiffens like F ∝ δ^p, and the same ζ, applied as
C = 2ζ√(m* K_c) with K_c = dF/dδ = Σ k_node (what the nodes in contact give), restitutes less
(p = 2, e = 0.3 asks: 0.24 delivered). The contact exponent is measured on the fly,

    p = K_c δ_max / Σ k_node δ_node          (1 for a flat face, 2 for a sphere),

and ζ is taken from ζ(e, p), the root of e(ζ, p) = e for the self-similar problem
x'' = −x^p − 2ζ√(p x^(p−1)) x', x(0) = 0, x'(0) = 1 (restitution is velocity-independent
for a power law), integrated here with RK4 once per requested e on a grid of p.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from ..backends.compile import plain
from ..precision import JIT
from ..backends.cpu.laws import damping_ratio

P_GRID = np.linspace(1.0, 4.0, 13)
"""contact exponents tabulated (p is clamped to this range)"""


@numba.njit(**JIT)
def _accel(x, v, zeta, p):
    if x <= 0.0:
        return 0.0
    return -x**p - 2.0 * zeta * math.sqrt(p * x ** (p - 1.0)) * v


@numba.njit(**JIT)
def restitution_power_law(zeta, p, dt=1e-3):
    """e of the nondimensional power-law contact with damping ratio ζ (overlap-return end)."""
    x = 0.0
    v = 1.0
    for _ in range(200000):
        k1x, k1v = v, _accel(x, v, zeta, p)
        k2x, k2v = v + 0.5 * dt * k1v, _accel(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v, zeta, p)
        k3x, k3v = v + 0.5 * dt * k2v, _accel(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v, zeta, p)
        k4x, k4v = v + dt * k3v, _accel(x + dt * k3x, v + dt * k3v, zeta, p)
        nx = x + dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        nv = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if nx <= 0.0 and nv < 0.0:
            # interpolate the crossing of x = 0
            f = x / (x - nx)
            return -(v + f * (nv - v))
        if nv >= 0.0 and nx <= 0.0:
            return 0.0
        x, v = nx, nv
    return 0.0


@numba.njit(**JIT)
def zeta_for(e, p):
    """ζ with restitution_power_law(ζ, p) = e (bisection; e decreases with ζ)."""
    lo, hi = 0.0, 3.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if restitution_power_law(mid, p) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@functools.lru_cache(maxsize=64)
def zeta_table(e: float) -> np.ndarray:
    """ζ(e, p) on :data:`P_GRID` (p = 1 is the closed form)."""
    if e >= 1.0:
        return np.zeros_like(P_GRID)
    out = np.array([zeta_for(float(e), float(p)) for p in P_GRID])
    out[0] = damping_ratio(e)
    out.setflags(write=False)
    return out


@plain
def zeta_at(table, p):
    """Linear interpolation of ζ in the contact exponent p (clamped to the table)."""
    p0 = 1.0
    step = 0.25
    u = (p - p0) / step
    if u <= 0.0:
        return table[0]
    n = table.shape[0]
    if u >= n - 1:
        return table[n - 1]
    i = int(u)
    f = u - i
    return table[i] + f * (table[i + 1] - table[i])
