"""The loads on each grain for one DEM step: contacts, gravity, the fluid's, and numerical damping.

    F = F_contacts + m g + F_ext,  T = T_contacts + T_ext, then for settling only:
    "local" (Cundall): each component F_a −= α |F_a| sign(v_a), T_a −= α |T_a| sign(ω_a);
    "viscous" (global): F −= c m v, T −= c L.

The damping is not physics: it drains kinetic energy while a pack settles (``dem.damping``).
"""

import numba

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT_PARALLEL

DAMPING_CODES = {"none": 0, "local": 1, "viscous": 2}
"""``dem.damping`` → the integer the bodies take."""


@plain(options="strict")
def sign(x):
    """+1, −1 or 0 (NumPy's sign)."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@plain(options="strict")
def grain_loads_body(g, mass, gravity, ext_force, ext_torque, v, omega, L, mode, c, force, torque):
    """``force[g]``, ``torque[g]`` (the contacts' on entry) completed as the module text says."""
    for a in range(3):
        f = force[g, a] + mass[g] * gravity[a]
        f = f + ext_force[g, a]
        t = torque[g, a] + ext_torque[g, a]
        if mode == 1:
            f = f - c * abs(f) * sign(v[g, a])
            t = t - c * abs(t) * sign(omega[g, a])
        elif mode == 2:
            f = f - c * mass[g] * v[g, a]
            t = t - c * L[g, a]
        force[g, a] = f
        torque[g, a] = t


_grain_loads_body = cpu(grain_loads_body)


@numba.njit(**JIT_PARALLEL)
def grain_loads(mass, gravity, ext_force, ext_torque, v, omega, L, mode, c, force, torque):
    """:func:`grain_loads_body` for every grain."""
    for g in numba.prange(force.shape[0]):
        _grain_loads_body(g, mass, gravity, ext_force, ext_torque, v, omega, L, mode, c, force, torque)
