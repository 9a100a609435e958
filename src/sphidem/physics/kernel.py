"""Wendland C2 smoothing kernel (DualSPHysics v5, Domínguez et al. 2022, eq. 3).

W(r, h) = a_D (1 − q/2)^4 (2q + 1), q = r/h ∈ [0, 2], a_D = 21 / (16 π h³) in 3D.
The gradient is written ∇_a W_ab = F(r) r_ab with F = −5 a_D (1 − q/2)^3 / h²
(r_ab = r_a − r_b), so a pair loop needs one scalar per pair.
"""

import math

from ..backends.compile import plain


@plain(options="pairs")
def wendland_alpha_d(h):
    """Normalisation a_D = 21/(16 π h³) of the 3D Wendland C2 kernel (1/m³); h in m."""
    return 21.0 / (16.0 * math.pi * h * h * h)


@plain(options="pairs")
def wendland_w(r, h, a_d):
    """Kernel value W(r) = a_D (1 − q/2)^4 (2q + 1) for q = r/h < 2, else 0 (1/m³)."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return a_d * t2 * t2 * (2.0 * q + 1.0)


@plain(options="pairs")
def wendland_f(r, h, a_d):
    """Gradient factor F(r) = −5 a_D (1 − q/2)^3 / h², so that ∇_a W_ab = F r_ab (1/m⁵)."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * a_d * t * t * t / (h * h)


@plain(options="pairs")
def wendland_f_near(r2, inv_h, f_coef):
    """F(r) of :func:`wendland_f` for a pair known to be within 2h, from r² and the constants
    1/h and f_coef = −5 a_D/h² (no branch and no division: the form the vectorised pair loops
    use)."""
    t = 1.0 - 0.5 * math.sqrt(r2) * inv_h
    return f_coef * t * t * t


@plain(options="pairs")
def wendland_wf_near(r, inv_h, a_d, f_coef):
    """W(r) and F(r) of :func:`wendland_w` and :func:`wendland_f` together, for a pair known to
    be within 2h, from 1/h, a_D and f_coef = −5 a_D/h² (no branch, no division)."""
    q = r * inv_h
    t = 1.0 - 0.5 * q
    t2 = t * t
    return a_d * t2 * t2 * (2.0 * q + 1.0), f_coef * t2 * t
