"""Symplectic predictor–corrector and the variable time step (DualSPHysics v5 eqs. 10-13).

Predictor (forces at n):   r^{n+½} = r^n + ½dt v^n,  v^{n+½} = v^n + ½dt a^n,
                           ρ^{n+½} = ρ^n + ½dt (dρ/dt)^n.
Corrector (forces at n+½): v^{n+1} = v^n + dt a^{n+½},  r^{n+1} = r^n + dt (v^n + v^{n+1})/2,
                           ρ^{n+1} = ρ^n (2 − ε)/(2 + ε),  ε = −(dρ/dt)^{n+½}/ρ^{n+½} · dt.
Time step (from the forces at n):
  dt = CFL · min( min_a √(h/|a_a|),  h / (max(c0, 10 v_max) + h max_ab v_ab·r_ab/(r²+η²)) ).

The element-wise updates are numpy expressions.
"""

import math

import numba
import numpy as np

from ..precision import JIT


@numba.njit(**JIT)
def _maxima(acc, fluid_v, visc):
    a2 = 0.0
    v2 = 0.0
    vm = 0.0
    for i in range(acc.shape[0]):
        a2 = max(a2, acc[i, 0] * acc[i, 0] + acc[i, 1] * acc[i, 1] + acc[i, 2] * acc[i, 2])
        v2 = max(v2, fluid_v[i, 0] * fluid_v[i, 0] + fluid_v[i, 1] * fluid_v[i, 1] + fluid_v[i, 2] * fluid_v[i, 2])
        vm = max(vm, visc[i])
    return a2, v2, vm


def time_step(h, cfl, c0, acc, fluid_v, visc):
    """Variable CFL time step (s) from accelerations (N,3), velocities (N,3), viscous rates (N,)."""
    if acc.shape[0] == 0:
        return cfl * h / c0
    a2, v2, viscmax = _maxima(acc, fluid_v, visc)
    amax, vmax = math.sqrt(a2), math.sqrt(v2)
    dt_f = math.sqrt(h / amax) if amax > 0.0 else math.inf
    dt_cv = h / (max(c0, 10.0 * vmax) + h * viscmax)
    return cfl * min(dt_f, dt_cv)


def symplectic_step(system):
    """Advance ``system`` (a :class:`~sphidem.sph.system.FluidSystem`) by one symplectic step.

    Returns the time step used (s).
    """
    s = system
    rho0 = s.params.rho0
    mdbc = s.params.boundary == "mdbc"
    x0 = s.fluid_x.copy()
    v0 = s.fluid_v.copy()
    rho_n = s.fluid_rho.copy()
    brho_n = s.bound_rho.copy()

    # predictor: forces at n
    s.update_boundary("predictor", 0.0)
    acc, drho, bdrho, visc = s.forces(x0, v0, rho_n, s.bound_rho)
    dt = time_step(s.h, s.params.cfl, s.c0, acc, v0, visc)
    s.check_time_step(dt)
    half = 0.5 * dt
    s.fluid_x = x0 + half * v0
    s.fluid_v = v0 + half * acc
    s.fluid_rho = rho_n + half * drho
    if not mdbc:
        s.bound_rho = np.maximum(brho_n + half * bdrho, rho0)

    # corrector: forces at n + 1/2
    s.update_boundary("corrector", dt)
    acc, drho, bdrho, visc = s.forces(s.fluid_x, s.fluid_v, s.fluid_rho, s.bound_rho)
    eps = -(drho / s.fluid_rho) * dt
    s.fluid_rho = rho_n * (2.0 - eps) / (2.0 + eps)
    v1 = v0 + dt * acc
    s.fluid_x = x0 + dt * 0.5 * (v0 + v1)
    s.fluid_v = v1
    if not mdbc:
        beps = -(bdrho / s.bound_rho) * dt
        s.bound_rho = np.maximum(brho_n * (2.0 - beps) / (2.0 + beps), rho0)
    s.fluid_acc = acc
    return dt
