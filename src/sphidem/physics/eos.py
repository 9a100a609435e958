"""Tait equation of state and the hydrostatic initial density (DualSPHysics v5, eq. 9).

P = B [(ρ/ρ0)^γ − 1] with γ = 7, B = c0² ρ0 / γ and c0 = coefsound·√(g H_swl).

**Pressure floor** (``sph.min_pressure``, FluidParameters.p_min): P = max(P, p_min). The Tait
equation lets the water go into tension (P < 0, gauge), and the pressure-gradient term then
pulls fluid and boundary particles together. Where water meets air at ambient pressure the real
liquid cannot do that: behind a body entering the water, air flows into the gap instead and a
cavity opens where the attached flow would need P < 0. A single-phase model has no air, so
with tension allowed the water stays on the body's rear (no cavity); p_min = 0 imitates the
ambient air. The default (no floor) is DualSPHysics'; the floor also removes tension in the
bulk, which bodies of water open to air rarely sustain.
"""

import math

from ..backends.compile import plain

GAMMA = 7.0
"""Polytropic exponent of the Tait equation (water)."""


def sound_speed(coefsound, g, h_swl):
    """Numerical speed of sound c0 = coefsound·√(g·H_swl) (m/s), never below 10·√(g·H_swl)."""
    return max(coefsound, 10.0) * math.sqrt(abs(g) * h_swl)


def tait_b(c0, rho0):
    """Tait stiffness B = c0² ρ0 / 7 (Pa)."""
    return c0 * c0 * rho0 / GAMMA


@plain
def tait_pressure(rho, rho0, b):
    """Pressure P = B[(ρ/ρ0)^7 − 1] (Pa) of density ρ (kg/m³)."""
    t = rho / rho0
    t2 = t * t
    return b * (t2 * t2 * t2 * t - 1.0)


@plain(options="pairs")
def floored_pressure(rho, rho0, b, p_min):
    """P = max(B[(ρ/ρ0)^7 − 1], p_min) (Pa): the Tait pressure with the floor p_min (−∞: none)."""
    t = rho / rho0
    t2 = t * t
    return max(b * (t2 * t2 * t2 * t - 1.0), p_min)


@plain
def tait_density(p, rho0, b):
    """Inverse of the Tait equation: ρ = ρ0 (1 + P/B)^{1/7} (kg/m³)."""
    return rho0 * (1.0 + p / b) ** (1.0 / GAMMA)


@plain
def hydrostatic_density(depth, rho0, b, g):
    """Initial density ρ = ρ0 (1 + ρ0 g (H − z)/B)^{1/7} at depth H − z (m) below the surface."""
    return rho0 * (1.0 + rho0 * g * depth / b) ** (1.0 / GAMMA)
