"""The SPH pair terms of the fluid equations (DualSPHysics v5 eqs. 5-8), one function each.

For a particle a and a neighbour b within 2h (r_ab = r_a − r_b, v_ab = v_a − v_b,
∇_aW_ab = F(r) r_ab, η² = 0.01 h²):

  dv_a/dt ∋ −m_b (P_a + P_b)/(ρ_a ρ_b) ∇_aW_ab − m_b Π_ab ∇_aW_ab
            + m_b 4ν (r_ab·∇_aW_ab) / ((ρ_a + ρ_b)(r² + η²)) v_ab                  (eqs. 5, 6)
  Π_ab = −α c0 μ_ab / ρ̄_ab if v_ab·r_ab < 0, μ_ab = h v_ab·r_ab / (r² + η²)           (eq. 6)
  dρ_a/dt ∋ ρ_a (m_b/ρ_b) v_ab·∇_aW_ab                                                 (eq. 7)
  D_a ∋ 2δ h c0 [(ρ_b − ρ_a) − ρ^H_ab] (−r_ab·∇_aW_ab)/(r² + η²) · m_b/ρ_b              (eq. 8)
  ρ^H_ab = ρ0 [(1 + ρ0 g (z_a − z_b)/B)^{1/7} − 1]   (Fourtakas et al. 2019)

The functions return the pair's contribution without the factors common to all pairs of a
(ρ_a in continuity, 2δ h c0 in the diffusion), which the passes apply once.
"""

from ..backends.compile import plain


@plain(options="pairs")
def artificial_viscosity(dot_rr2, h, alpha, c0, inv_rho_sum):
    """Monaghan's Π_ab = −α c0 μ_ab/ρ̄_ab with μ_ab = h v_ab·r_ab/(r²+η²), ρ̄_ab = (ρ_a + ρ_b)/2;
    0 when separating.

    ``dot_rr2`` = v_ab·r_ab/(r²+η²) (1/s), ``inv_rho_sum`` = 1/(ρ_a + ρ_b) (m³/kg; the pair
    loops share it with the laminar term). Written with ``min`` rather than a branch so that
    the pair loops stay vectorisable.
    """
    return -2.0 * alpha * c0 * h * min(dot_rr2, 0.0) * inv_rho_sum


@plain(options="pairs")
def momentum_pair(p_a, p_b, inv_a, inv_b, wet, dot_rr2, inv_sum, fr, r2, inv_e, mass, h, alpha, c0, nu):
    """The pair's share of dv_a/dt (eqs. 5-6), as (s, λ): s r_ab + λ v_ab (m/s²).

    s = −m_b [wet·(P_a + P_b)/(ρ_a ρ_b) + Π_ab] F(r), λ = m_b 4ν F(r) r²/((ρ_a + ρ_b)(r² + η²));
    ``inv_a``, ``inv_b`` = 1/ρ, ``inv_sum`` = 1/(ρ_a + ρ_b), ``inv_e`` = 1/(r² + η²), ``wet`` the
    boundary neighbour's wet flag (1 for fluid). One law for the fluid pass's two loops and the
    boundary pass (with a and b swapped there, so that action equals reaction).
    """
    s = -mass * (wet * (p_a + p_b) * inv_a * inv_b + artificial_viscosity(dot_rr2, h, alpha, c0, inv_sum)) * fr
    lam = mass * 4.0 * nu * fr * r2 * inv_e * inv_sum
    return s, lam


@plain(options="pairs")
def continuity_pair(vol_b, dot, fr):
    """(m_b/ρ_b) v_ab·∇_aW_ab of eq. 7 (1/s; times ρ_a it is the pair's dρ_a/dt): ``vol_b`` =
    m_b/ρ_b, ``dot`` = v_ab·r_ab, ``fr`` = F(r)."""
    return vol_b * dot * fr


@plain(options="pairs")
def hydrostatic_density_series(u, rho0):
    """ρ0[(1 + u)^{1/7} − 1] by its binomial series to u⁵ (kg/m³).

    The truncation error is below 0.023 u⁶ ρ0 for |u| ≤ 0.3: 3e-10·ρ0 at |u| = 0.05. In the
    fluid pass u = ρ0 g dz/B with |dz| < 2h, so |u| < 14 g h/c0² ≤ 0.14 h/H_swl (c0 ≥
    10√(g H_swl)): below 0.05 for any still-water height above 2.8 h, below 0.28 (error
    < 1.1e-5·ρ0, a thousandth of the density's own fluctuations) for a layer one particle deep.
    A pow per pair would cost a third of the fluid pass and keep it from vectorising.
    """
    return rho0 * u * (1.0 / 7.0 + u * (-3.0 / 49.0 + u * (13.0 / 343.0 + u * (
        -65.0 / 2401.0 + u * (351.0 / 16807.0)))))


@plain(options="pairs")
def diffusion_pair(d_rho, rho_h, fr, r2, inv_e, vol_b):
    """[(ρ_b − ρ_a) − ρ^H_ab] (−r_ab·∇_aW_ab)/(r² + η²) · m_b/ρ_b of eq. 8 (kg/m³/s², times
    2δ h c0 it is the pair's Fourtakas diffusion); ``d_rho`` = ρ_b − ρ_a (formed where the
    densities are held: in float32 the difference of two densities near 1000 kg/m³ would keep
    only four digits), ``rho_h`` = ρ^H_ab, ``inv_e`` = 1/(r² + η²)."""
    return (d_rho - rho_h) * (-fr * r2) * inv_e * vol_b

