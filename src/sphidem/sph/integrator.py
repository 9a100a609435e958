"""The two time integrations of DualSPHysics v5 and the variable time step (its eqs. 10-13).

``sph.integrator = "symplectic"`` (two interactions a step):

Predictor (forces at n):   r^{n+½} = r^n + ½dt v^n,  v^{n+½} = v^n + ½dt a^n,
                           ρ^{n+½} = ρ^n + ½dt (dρ/dt)^n.
Corrector (forces at n+½): v^{n+1} = v^n + dt a^{n+½},  r^{n+1} = r^n + dt (v^n + v^{n+1})/2,
                           ρ^{n+1} = ρ^n (2 − ε)/(2 + ε),  ε = −(dρ/dt)^{n+½}/ρ^{n+½} · dt.
``sph.integrator = "verlet"`` (one interaction a step, forces at n):
                           r^{n+1} = r^n + dt v^n + ½dt² a^n,
                           v^{n+1} = v^{n−1} + 2dt a^n,  ρ^{n+1} = ρ^{n−1} + 2dt (dρ/dt)^n;
  every ``sph.verlet_steps``-th step (and the first, which has no n − 1) an Euler step
  v^{n+1} = v^n + dt a^n, ρ^{n+1} = ρ^n + dt (dρ/dt)^n instead, which ties the two
  interleaved leapfrog sequences back together. DBC walls: ρ_b the same way, floored at ρ0.
Time step (from the forces at n):
  dt = CFL · min( min_a √(h/|a_a|),  h / (max(c0, 10 v_max) + h max_ab v_ab·r_ab/(r²+η²)) ).

The per-particle updates are plain functions (:func:`predictor_body`, :func:`corrector_body`,
:func:`verlet_body` and the DBC walls' twins), run here in prange loops (:func:`predictor_update`,
:func:`corrector_update`, :func:`verlet_update`) and by the CUDA backend as kernels; the step itself is
:meth:`sphidem.sph.system.FluidSystem.predictor` and :meth:`~sphidem.sph.system.FluidSystem.corrector`.
"""

import math

import numba
from numba import prange

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT, JIT_PARALLEL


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
    return time_step_from_maxima(h, cfl, c0, *_maxima(acc, fluid_v, visc))


def time_step_from_maxima(h, cfl, c0, a2, v2, viscmax):
    """The time step (s) from max |a|², max |v|² and the largest viscous rate."""
    amax, vmax = math.sqrt(a2), math.sqrt(v2)
    dt_f = math.sqrt(h / amax) if amax > 0.0 else math.inf
    dt_cv = h / (max(c0, 10.0 * vmax) + h * viscmax)
    return cfl * min(dt_f, dt_cv)


@plain(options="inline")
def predictor_body(i, x0, v0, rho_n, acc, drho, half, x, v, rho):
    """Particle i: r = r^n + ½dt v^n, v = v^n + ½dt a^n, ρ = ρ^n + ½dt (dρ/dt)^n (``half`` = ½dt)."""
    for a in range(3):
        x[i, a] = x0[i, a] + half * v0[i, a]
        v[i, a] = v0[i, a] + half * acc[i, a]
    rho[i] = rho_n[i] + half * drho[i]


@plain(options="inline")
def corrector_body(i, x0, v0, rho_n, acc, drho, dt, x, v, rho):
    """Particle i: v^{n+1} = v^n + dt a, r^{n+1} = r^n + dt (v^n + v^{n+1})/2,
    ρ^{n+1} = ρ^n (2 − ε)/(2 + ε) with ε = −(dρ/dt)/ρ · dt (``rho`` holds ρ^{n+½} on entry)."""
    eps = -(drho[i] / rho[i]) * dt
    rho[i] = rho_n[i] * (2.0 - eps) / (2.0 + eps)
    for a in range(3):
        v1 = v0[i, a] + dt * acc[i, a]
        x[i, a] = x0[i, a] + dt * 0.5 * (v0[i, a] + v1)
        v[i, a] = v1


@plain(options="inline")
def wall_predictor_body(b, brho_n, bdrho, half, rho0, brho):
    """DBC boundary particle b: ρ_b = max(ρ_b^n + ½dt (dρ_b/dt)^n, ρ0)."""
    brho[b] = max(brho_n[b] + half * bdrho[b], rho0)


@plain(options="inline")
def wall_corrector_body(b, brho_n, bdrho, dt, rho0, brho):
    """DBC boundary particle b: ρ_b = max(ρ_b^n (2 − ε)/(2 + ε), ρ0), ε = −(dρ_b/dt)/ρ_b · dt."""
    beps = -(bdrho[b] / brho[b]) * dt
    brho[b] = max(brho_n[b] * (2.0 - beps) / (2.0 + beps), rho0)


@plain(options="inline")
def verlet_body(i, v_prev, rho_prev, acc, drho, dt, euler, x, v, rho):
    """Particle i, forces at n: r^{n+1} = r^n + dt v^n + ½dt² a^n; v^{n+1} = v^{n−1} + 2dt a^n and
    ρ^{n+1} = ρ^{n−1} + 2dt (dρ/dt)^n, or from v^n, ρ^n over dt when ``euler``; ``v_prev`` and
    ``rho_prev`` receive v^n, ρ^n (the next step's n − 1)."""
    half_dt2 = 0.5 * dt * dt
    for a in range(3):
        vn = v[i, a]
        x[i, a] = x[i, a] + dt * vn + half_dt2 * acc[i, a]
        if euler:
            v[i, a] = vn + dt * acc[i, a]
        else:
            v[i, a] = v_prev[i, a] + 2.0 * dt * acc[i, a]
        v_prev[i, a] = vn
    rn = rho[i]
    if euler:
        rho[i] = rn + dt * drho[i]
    else:
        rho[i] = rho_prev[i] + 2.0 * dt * drho[i]
    rho_prev[i] = rn


@plain(options="inline")
def wall_verlet_body(b, brho_prev, bdrho, dt, euler, rho0, brho):
    """DBC boundary particle b: ρ_b^{n+1} = max(ρ_b^{n−1} + 2dt (dρ_b/dt)^n, ρ0), or from ρ_b^n over
    dt when ``euler``; ``brho_prev`` receives ρ_b^n."""
    rn = brho[b]
    if euler:
        r1 = rn + dt * bdrho[b]
    else:
        r1 = brho_prev[b] + 2.0 * dt * bdrho[b]
    brho[b] = max(r1, rho0)
    brho_prev[b] = rn


@plain(options="inline")
def velocity_change_body(i, v_before, v, v_prev):
    """Particle i: a velocity change made between steps (a wall or grain putting it back) given
    to v^{n−1} as well, v_prev += v − v_before, so the next leapfrog step keeps it."""
    for a in range(3):
        v_prev[i, a] = v_prev[i, a] + (v[i, a] - v_before[i, a])


_predictor_body = cpu(predictor_body)
_corrector_body = cpu(corrector_body)
_wall_predictor_body = cpu(wall_predictor_body)
_wall_corrector_body = cpu(wall_corrector_body)
_verlet_body = cpu(verlet_body)
_wall_verlet_body = cpu(wall_verlet_body)
_velocity_change_body = cpu(velocity_change_body)


# one parallel region per stage, the fluid's entries and then the DBC walls' (on small cases each
# region's start costs more than its work)
@numba.njit(**JIT_PARALLEL)
def predictor_update(x0, v0, rho_n, acc, drho, half, x, v, rho, walls, brho_n, bdrho, rho0, brho):
    n = x.shape[0]
    m = brho.shape[0] if walls else 0
    for k in prange(n + m):
        if k < n:
            _predictor_body(k, x0, v0, rho_n, acc, drho, half, x, v, rho)
        else:
            _wall_predictor_body(k - n, brho_n, bdrho, half, rho0, brho)


@numba.njit(**JIT_PARALLEL)
def corrector_update(x0, v0, rho_n, acc, drho, dt, x, v, rho, walls, brho_n, bdrho, rho0, brho):
    n = x.shape[0]
    m = brho.shape[0] if walls else 0
    for k in prange(n + m):
        if k < n:
            _corrector_body(k, x0, v0, rho_n, acc, drho, dt, x, v, rho)
        else:
            _wall_corrector_body(k - n, brho_n, bdrho, dt, rho0, brho)


@numba.njit(**JIT_PARALLEL)
def verlet_update(v_prev, rho_prev, acc, drho, dt, euler, x, v, rho, walls, brho_prev, bdrho, rho0, brho):
    n = x.shape[0]
    m = brho.shape[0] if walls else 0
    for k in prange(n + m):
        if k < n:
            _verlet_body(k, v_prev, rho_prev, acc, drho, dt, euler, x, v, rho)
        else:
            _wall_verlet_body(k - n, brho_prev, bdrho, dt, euler, rho0, brho)


@numba.njit(**JIT_PARALLEL)
def velocity_change(v_before, v, v_prev):
    for i in prange(v.shape[0]):
        _velocity_change_body(i, v_before, v, v_prev)
