"""The fluid pass: momentum, continuity and density diffusion (DualSPHysics v5 eqs. 5-8).

For every fluid particle a, gathered over fluid and boundary neighbours b within 2h:

  dv_a/dt = −Σ_b m_b (P_a + P_b)/(ρ_a ρ_b) ∇_aW_ab − Σ_b m_b Π_ab ∇_aW_ab
            + Σ_b m_b 4ν (r_ab·∇_aW_ab) / ((ρ_a + ρ_b)(r² + η²)) v_ab + g          (eq. 5, 6)
  Π_ab = −α c0 μ_ab / ρ̄_ab if v_ab·r_ab < 0, μ_ab = h v_ab·r_ab / (r² + η²)           (eq. 6)
  dρ_a/dt = ρ_a Σ_b (m_b/ρ_b) v_ab·∇_aW_ab + D_a                                       (eq. 7)
  D_a = 2δ h c0 Σ_b [(ρ_b − ρ_a) − ρ^H_ab] (−r_ab·∇_aW_ab)/(r² + η²) · m_b/ρ_b           (eq. 8)
  ρ^H_ab = ρ0 [(1 + ρ0 g (z_a − z_b)/B)^{1/7} − 1]   (Fourtakas et al. 2019; by its series,
           see :func:`hydrostatic_density_series`)

For a boundary neighbour b the pressure part (P_a + P_b)/(ρ_a ρ_b) is multiplied by its wet flag
(0 for an mDBC particle whose ghost node lies above the free surface, see
:mod:`sphidem.sph.boundary`; always 1 with DBC), unless P_a exceeds ``p_wet`` (ρ0 g·2h with the
default dry test "pressure", +∞ with "hydrostatic", −∞ with "none"): then every boundary
neighbour counts.

The density diffusion acts between fluid particles only (as DualSPHysics' Fourtakas form:
boundary densities are not fluid densities). Each particle writes only itself (gather). With
DBC the pass also hands each fluid–boundary pair's continuity term to the boundary particle
(its density rate, without a gather of its own), into fixed chunks' windows summed in a fixed
order (:mod:`sphidem.sph.chunks`): the pass gives the same bits on any number of threads. The
pair laws are those of :mod:`sphidem.physics.sph_pairs`, and the per-particle bodies here are
plain functions too, compiled for the CPU below and for CUDA in :mod:`sphidem.backends.cuda`. The neighbours are
read from columns in cell order (:mod:`sphidem.sph.columns`), and each cell row only over the x-cells that can
reach the kernel sphere (:func:`sphidem.sph.neighbours.row_window`).
"""

import math

import numba
from numba import prange

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu, cpu_mixed
from ..physics.eos import floored_pressure
from ..physics.kernel import wendland_f_near
from ..physics.sph_pairs import (continuity_pair, diffusion_pair, hydrostatic_density_series,
                                 momentum_pair)
from ..precision import JIT_PAIRS, JIT_PAIRS_PARALLEL, bits_float, float_bits, real, wide
from .cell_walk import REACH, cell_range, row_window


@plain(options="pairs")
def fluid_body(k, fcol, f_order, fmass, bcol, bwet, p_wet, bmass,
               origin, inv_cell, dims, f_start, b_start,
               h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz,
               acc, drho, visc, wall_rate, bsum, boff):
    """Fluid entry k (cell order) of the fluid pass: momentum, continuity and diffusion over its
    fluid and boundary neighbours, written to particle ``f_order[k]``; with ``wall_rate`` each
    fluid–boundary pair's continuity term is also added to ``bsum[j − boff]`` (the DBC walls'
    rate, :mod:`sphidem.sph.chunks`)."""
    # The inner loops read unit-stride columns, have no branch but selects and reduce the
    # viscous rate through float_bits: LLVM vectorises them (see sphidem.sph.columns).
    fx = fcol[0]
    fy = fcol[1]
    fz = fcol[2]
    fvx = fcol[3]
    fvy = fcol[4]
    fvz = fcol[5]
    frho = fcol[6]
    fpr = fcol[7]
    bx = bcol[0]
    by = bcol[1]
    bz = bcol[2]
    bvx = bcol[3]
    bvy = bcol[4]
    bvz = bcol[5]
    brho = bcol[6]
    bpr = bcol[7]
    xi = fx[k]
    yi = fy[k]
    zi = fz[k]
    vxi = fvx[k]
    vyi = fvy[k]
    vzi = fvz[k]
    # pair arithmetic in real(), sums in wide(), differences formed from the held values
    # (identities in float64; float32 and float64 under run.precision = "mixed")
    rho_held = frho[k]
    rhoi = real(rho_held)
    pri = real(fpr[k])
    pressed = fpr[k] > p_wet  # every boundary neighbour acts with its pressure (see boundary.py)
    hr = real(h)
    mass_f = real(fmass)
    mass_b = real(bmass)
    eta2r = real(eta2)
    alpha_r = real(alpha)
    c0_r = real(c0)
    nu_r = real(nu)
    rho0_r = real(rho0)
    inv_i = 1.0 / rhoi
    vol_i = mass_f * inv_i  # m_f/ρ_f of the DBC wall's continuity term
    r2max = 4.0 * hr * hr
    gmag = math.sqrt(gx * gx + gy * gy + gz * gz)
    k_hyd = real(rho0 * gmag / b_tait)  # u = k_hyd dz in the Fourtakas term
    inv_h = 1.0 / hr
    f_coef = real(-5.0 * a_d / (h * h))
    ax = wide(0.0)
    ay = wide(0.0)
    az = wide(0.0)
    cont = wide(0.0)
    diff = wide(0.0)
    vbits = 0  # float_bits of the largest v_ab·r_ab/(r²+η²) ≥ 0
    cx = min(max(int((xi - origin[0]) * inv_cell), 0), dims[0] - 1)
    cy = min(max(int((yi - origin[1]) * inv_cell), 0), dims[1] - 1)
    cz = min(max(int((zi - origin[2]) * inv_cell), 0), dims[2] - 1)
    for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            x0, x1 = row_window(xi, yi, zi, cx, yy, zz, origin, inv_cell, dims, r2max)
            base = dims[0] * (yy + dims[1] * zz)
            # fluid neighbours (the particle itself adds exactly 0: every term carries r_ab)
            lo, hi = cell_range(f_start, base, x0, x1)
            for j in range(lo, hi):
                dx = real(xi - fx[j])
                dy = real(yi - fy[j])
                dz = real(zi - fz[j])
                r2 = dx * dx + dy * dy + dz * dz
                near = r2 < r2max
                fr = wendland_f_near(r2, inv_h, f_coef) if near else 0.0
                rhoj = real(frho[j])
                inv_j = 1.0 / rhoj
                inv_sum = 1.0 / (rhoi + rhoj)
                dvx = real(vxi - fvx[j])
                dvy = real(vyi - fvy[j])
                dvz = real(vzi - fvz[j])
                dot = dvx * dx + dvy * dy + dvz * dz
                inv_e = 1.0 / (r2 + eta2r)
                dot_rr2 = dot * inv_e
                vbits = max(vbits, float_bits(wide(max(dot_rr2, 0.0)) if near else wide(0.0)))
                s, lam = momentum_pair(pri, real(fpr[j]), inv_i, inv_j, 1.0, dot_rr2, inv_sum, fr, r2, inv_e,
                                       mass_f, hr, alpha_r, c0_r, nu_r)
                ax += s * dx
                ay += s * dy
                az += s * dz
                if nu > 0.0:
                    ax += lam * dvx
                    ay += lam * dvy
                    az += lam * dvz
                vol = mass_f * inv_j
                cont += continuity_pair(vol, dot, fr)
                rh = hydrostatic_density_series(k_hyd * dz, rho0_r)
                diff += diffusion_pair(real(frho[j] - rho_held), rh, fr, r2, inv_e, vol)
            # boundary neighbours
            lo, hi = cell_range(b_start, base, x0, x1)
            for j in range(lo, hi):
                dx = real(xi - bx[j])
                dy = real(yi - by[j])
                dz = real(zi - bz[j])
                r2 = dx * dx + dy * dy + dz * dz
                near = r2 < r2max
                fr = wendland_f_near(r2, inv_h, f_coef) if near else 0.0
                rhoj = real(brho[j])
                inv_j = 1.0 / rhoj
                inv_sum = 1.0 / (rhoi + rhoj)
                dvx = real(vxi - bvx[j])
                dvy = real(vyi - bvy[j])
                dvz = real(vzi - bvz[j])
                dot = dvx * dx + dvy * dy + dvz * dz
                inv_e = 1.0 / (r2 + eta2r)
                dot_rr2 = dot * inv_e
                vbits = max(vbits, float_bits(wide(max(dot_rr2, 0.0)) if near else wide(0.0)))
                wet = 1.0 if pressed else real(bwet[j])
                s, lam = momentum_pair(pri, real(bpr[j]), inv_i, inv_j, wet, dot_rr2, inv_sum, fr, r2, inv_e,
                                       mass_b, hr, alpha_r, c0_r, nu_r)
                ax += s * dx
                ay += s * dy
                az += s * dz
                if nu > 0.0:
                    ax += lam * dvx
                    ay += lam * dvy
                    az += lam * dvz
                cont += continuity_pair(mass_b * inv_j, dot, fr)
                if wall_rate:
                    bsum[j - boff] += vol_i * dot * fr
    i = f_order[k]
    acc[i, 0] = ax + gx
    acc[i, 1] = ay + gy
    acc[i, 2] = az + gz
    drho[i] = rho_held * cont + 2.0 * delta * h * c0 * diff
    visc[i] = bits_float(vbits)


@plain(options="pairs")
def fluid_chunk(c, layout, bsum, fcol, f_order, fmass, bcol, bwet, p_wet, bmass,
                 origin, inv_cell, dims, f_start, b_start,
                 h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz,
                 acc, drho, visc):
    wall_rate = bsum.shape[0] > 0
    lo = layout[c, 2]
    row = bsum[layout[c, 4]:layout[c, 4] + layout[c, 3] - lo]
    row[:] = 0.0
    boff = numba.uint64(lo)
    for k in range(layout[c, 0], layout[c, 1]):
        fluid_body(k, fcol, f_order, fmass, bcol, bwet, p_wet, bmass,
                    origin, inv_cell, dims, f_start, b_start,
                    h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz,
                    acc, drho, visc, wall_rate, row, boff)


@plain(options="pairs-parallel")
def fluid_pass_loop(layout, bsum, fcol, f_order, fmass, bcol, bwet, p_wet, bmass,
                        origin, inv_cell, dims, f_start, b_start,
                        h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz,
                        acc, drho, visc):
    """Momentum + continuity + diffusion for all fluid particles (prange over the fixed chunks
    of :mod:`sphidem.sph.chunks`, gather within).

    ``fcol``/``bcol``: fluid and boundary columns (8, N) in cell order
    (:mod:`sphidem.sph.columns`), ``bwet``: wet flags in the boundary columns' order; the
    results go to particle ``f_order[k]`` of entry k. ``layout`` (C, 5) and ``bsum``: see
    :meth:`sphidem.sph.chunks.ChunkBuffers.layout`; chunk c writes the DBC walls' sums
    Σ (m_f/ρ_f) v·∇W into its window of ``bsum`` (empty: no wall rate, as with mDBC), which
    :func:`sphidem.sph.chunks.wall_rates` adds up.
    """
    for c in prange(layout.shape[0]):
        fluid_chunk(c, layout, bsum, fcol, f_order, fmass, bcol, bwet, p_wet, bmass,
                     origin, inv_cell, dims, f_start, b_start,
                     h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz,
                     acc, drho, visc)


fluid_pass_parallel = cpu(fluid_pass_loop)
fluid_pass_mixed = cpu_mixed(fluid_pass_loop)
"""The fluid pass with float32 pair arithmetic (``run.precision = "mixed"``)."""


@plain(options="pairs")
def pressure_body(i, rho, rho0, b, p_min, out):
    """Tait pressure of particle i with the floor p_min."""
    out[i] = floored_pressure(rho[i], rho0, b, p_min)


_pressure_body = cpu(pressure_body)


@numba.njit(**JIT_PAIRS_PARALLEL)
def pressure_parallel(rho, rho0, b, p_min, out):
    """Tait pressure of every particle, P = max(B[(ρ/ρ0)^7 − 1], p_min) (p_min = −∞: no floor)."""
    for i in prange(rho.shape[0]):
        _pressure_body(i, rho, rho0, b, p_min, out)
