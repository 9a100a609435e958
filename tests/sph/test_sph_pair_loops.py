"""The vectorised pair loops against a brute-force evaluation of the same equations.

The fluid and boundary passes walk cell rows, mask the pairs beyond 2h with selects and reduce
the viscous rate through the float's bit pattern (sphidem.sph.columns, sphidem.precision);
here they are compared with a plain all-pairs NumPy evaluation of DualSPHysics' equations
(momentum with artificial and laminar viscosity, continuity, Fourtakas diffusion with the exact
ρ^H) on a jittered block of fluid above a wall, random velocities and densities. Tolerance
1e-9 relative: sums of ~200 terms in a different order (≈1e-14) and the binomial series for
ρ^H (error < 3e-10·ρ0 here, |u| < 0.003).
"""

import math

import numpy as np

from sphidem.precision import bits_float, float_bits
from sphidem.sph import interaction as inter, boundary as bnd
from sphidem.sph.boundary import tank_walls
from sphidem.sph.columns import pack_columns
from sphidem.physics.eos import sound_speed, tait_b
from sphidem.backends.cpu.laws import wendland_alpha_d, wendland_f
from sphidem.sph.neighbours import CellGrid, build_cell_list
from sphidem.sph.chunks import ChunkBuffers, wall_rates

import numba
import pytest

DP, HDP, RHO0, NU, ALPHA, DELTA = 0.01, 2.0, 1000.0, 1e-6, 0.01, 0.1
G = np.array([0.0, 0.0, -9.81])


@numba.njit
def _bit_max(x):
    m = 0
    for i in range(x.shape[0]):
        m = max(m, float_bits(max(x[i], 0.0)))
    return bits_float(m)


def test_bit_pattern_max_is_the_max_of_the_non_negative_values():
    rng = np.random.default_rng(1)
    for x in (rng.normal(size=1000), -np.abs(rng.normal(size=50)), np.array([0.0, -0.0, 3e-310, 1e300])):
        assert _bit_max(x) == max(float(x.max()), 0.0)


def _scene():
    rng = np.random.default_rng(7)
    size = (0.1, 0.08, 0.1)
    axis = [(np.arange(int(round(s / DP))) + 0.5) * DP for s in (0.1, 0.08, 0.06)]
    fx = np.stack(np.meshgrid(*axis, indexing="ij"), -1).reshape(-1, 3)
    fx += rng.uniform(-0.2, 0.2, fx.shape) * DP
    fv = rng.normal(scale=0.3, size=fx.shape)
    frho = RHO0 * (1.0 + rng.uniform(-0.01, 0.02, len(fx)))
    walls = tank_walls(size, DP, 4)
    bx = walls.x
    bv = np.zeros_like(bx)
    brho = RHO0 * (1.0 + rng.uniform(0.0, 0.02, len(bx)))
    return fx, fv, frho, bx, bv, brho


def _brute(fx, fv, frho, bx, bv, brho, h, c0, b):
    a_d = wendland_alpha_d(h)
    eta2 = 0.01 * h * h
    m = RHO0 * DP ** 3
    pf = b * ((frho / RHO0) ** 7 - 1.0)
    pb = b * ((brho / RHO0) ** 7 - 1.0)
    g = float(np.linalg.norm(G))
    n = len(fx)
    acc = np.tile(G, (n, 1))
    drho, visc = np.zeros(n), np.zeros(n)
    for i in range(n):
        for x, v, rho, p, fluid in ((fx, fv, frho, pf, True), (bx, bv, brho, pb, False)):
            d = fx[i] - x
            r2 = np.einsum("ij,ij->i", d, d)
            sel = (r2 < 4 * h * h) & (r2 > 0)
            d, r2, dv, rj, pj = d[sel], r2[sel], fv[i] - v[sel], rho[sel], p[sel]
            fr = np.array([wendland_f(math.sqrt(q), h, a_d) for q in r2])
            dot = np.einsum("ij,ij->i", dv, d)
            mu = h * dot / (r2 + eta2)
            pi_ab = np.where(dot < 0, -ALPHA * c0 * mu / (0.5 * (frho[i] + rj)), 0.0)
            s = -m * ((pf[i] + pj) / (frho[i] * rj) + pi_ab) * fr
            lam = m * 4 * NU * fr * r2 / ((frho[i] + rj) * (r2 + eta2))
            acc[i] += (s[:, None] * d + lam[:, None] * dv).sum(axis=0)
            drho[i] += frho[i] * np.sum(m / rj * dot * fr)
            if fluid:
                rh = RHO0 * ((1 + RHO0 * g * d[:, 2] / b) ** (1 / 7) - 1)
                drho[i] += 2 * DELTA * h * c0 * np.sum(((rj - frho[i]) - rh) * (-fr * r2) / (r2 + eta2) * m / rj)
            visc[i] = max(visc[i], float(np.max(dot / (r2 + eta2), initial=0.0)))
    return acc, drho, visc


def _columns():
    """The jittered scene, its constants, cell lists and columns."""
    fx, fv, frho, bx, bv, brho = _scene()
    h = HDP * DP
    c0 = sound_speed(20.0, 9.81, 0.06)
    b = tait_b(c0, RHO0)
    a_d = wendland_alpha_d(h)
    grid = CellGrid.covering(np.array([-0.05, -0.05, -0.05]), np.array([0.15, 0.13, 0.15]), 2 * h)
    f_start, f_order = build_cell_list(fx, grid)
    b_start, b_order = build_cell_list(bx, grid)
    pf, pb = np.empty(len(fx)), np.empty(len(bx))
    inter.pressure_parallel(frho, RHO0, b, -math.inf, pf)
    inter.pressure_parallel(brho, RHO0, b, -math.inf, pb)
    fcol = pack_columns(fx, fv, frho, pf, f_order)
    bcol = pack_columns(bx, bv, brho, pb, b_order)
    return (fx, fv, frho, bx, bv, brho, h, c0, b, a_d, grid, f_start, f_order, b_start, b_order, pf, pb,
            fcol, bcol)


def test_fluid_and_boundary_passes_match_brute_force():
    (fx, fv, frho, bx, bv, brho, h, c0, b, a_d, grid, f_start, f_order, b_start, b_order, pf, pb,
     fcol, bcol) = _columns()
    n, m = len(fx), len(bx)
    acc, drho, visc = np.empty((n, 3)), np.empty(n), np.empty(n)
    mass = RHO0 * DP ** 3
    layout, bsum = ChunkBuffers().layout(fcol, grid, b_start, True, count=8)  # several windows to sum
    inter.fluid_pass_parallel(layout, bsum, fcol, f_order, mass, bcol, np.ones(m), -math.inf, mass,
                            grid.origin, grid.inv_cell, grid.dims, f_start, b_start, h, a_d, 0.01 * h * h,
                            ALPHA, c0, NU, DELTA, RHO0, b, *G, acc, drho, visc)
    bdrho = np.full(m, 7.0)
    wall_rates(layout, bsum, b_order, brho, bdrho)
    ref_acc, ref_drho, ref_visc = _brute(fx, fv, frho, bx, bv, brho, h, c0, b)
    scale_a = np.abs(ref_acc - G).max()
    np.testing.assert_allclose(acc, ref_acc, rtol=0, atol=1e-9 * scale_a)
    np.testing.assert_allclose(drho, ref_drho, rtol=0, atol=1e-9 * np.abs(ref_drho).max())
    # a max of per-pair values, each rounded once differently (a reciprocal times a product)
    np.testing.assert_allclose(visc, ref_visc, rtol=1e-14, atol=0)
    assert visc.max() > 0
    # the DBC wall rate handed from the fluid pass: dρ_b/dt = ρ_b Σ_f (m/ρ_f) v_bf·∇_bW_bf
    ref_bdrho = np.zeros(m)
    for k in range(m):
        d = bx[k] - fx
        r2 = np.einsum("ij,ij->i", d, d)
        sel = r2 < 4 * h * h
        fr = np.array([wendland_f(math.sqrt(q), h, a_d) for q in r2[sel]])
        dot = np.einsum("ij,ij->i", bv[k] - fv[sel], d[sel])
        ref_bdrho[k] = brho[k] * np.sum(mass / frho[sel] * dot * fr)
    np.testing.assert_allclose(bdrho, ref_bdrho, rtol=0, atol=1e-9 * np.abs(ref_bdrho).max())
    assert (np.abs(ref_bdrho) > 0).sum() > 100 and np.all(bdrho[ref_bdrho == 0] == 0)
    # the boundary pass: the fluid's pull on each wall particle
    bacc = np.full((m, 3), 7.0)
    bnd.boundary_pass_parallel(np.arange(m), bx, bv, brho, pb, np.ones(m), -math.inf, fcol, mass,
                             grid.origin, grid.inv_cell, grid.dims, f_start, h, a_d, 0.01 * h * h, ALPHA,
                             c0, NU, bacc)
    # action = reaction pair by pair: Σ_b m a_b (walls) = −Σ_f m (a_f − g) from the walls
    acc_w, _, _ = _brute(fx, fv, frho, bx, bv, brho, h, c0, b)
    acc_f, _, _ = _brute(fx, fv, frho, bx[:0], bv[:0], brho[:0], h, c0, b)
    wall_on_fluid = mass * (acc_w - acc_f).sum(axis=0)
    np.testing.assert_allclose(mass * bacc.sum(axis=0), -wall_on_fluid, atol=1e-9 * np.abs(wall_on_fluid).max())
    # only the targets are written
    some = np.arange(0, m, 3)
    part = np.full((m, 3), 7.0)
    bnd.boundary_pass_parallel(some, bx, bv, brho, pb, np.ones(m), -math.inf, fcol, mass,
                             grid.origin, grid.inv_cell, grid.dims, f_start, h, a_d, 0.01 * h * h, ALPHA,
                             c0, NU, part)
    np.testing.assert_array_equal(part[some], bacc[some])
    assert np.all(np.delete(part, some, axis=0) == 7.0)


def test_pass_is_the_same_bits_on_any_number_of_threads():
    """The walls' continuity terms land in fixed chunks' windows summed in chunk order: the
    parallel pass on one thread and on all give the same bits (fluid and wall rates)."""
    fx, fv, frho, bx, bv, brho = _scene()
    h = HDP * DP
    c0 = sound_speed(20.0, 9.81, 0.06)
    b = tait_b(c0, RHO0)
    grid = CellGrid.covering(np.array([-0.05, -0.05, -0.05]), np.array([0.15, 0.13, 0.15]), 2 * h)
    f_start, f_order = build_cell_list(fx, grid)
    b_start, b_order = build_cell_list(bx, grid)
    pf, pb = b * ((frho / RHO0) ** 7 - 1.0), b * ((brho / RHO0) ** 7 - 1.0)
    fcol = pack_columns(fx, fv, frho, pf, f_order)
    bcol = pack_columns(bx, bv, brho, pb, b_order)
    n, m = len(fx), len(bx)
    mass = RHO0 * DP ** 3
    outs = []
    threads = numba.config.NUMBA_NUM_THREADS
    if threads < 2:
        pytest.skip("one thread in numba's pool: nothing to compare")
    for nt in (1, threads):
        layout, bsum = ChunkBuffers().layout(fcol, grid, b_start, True, count=8)
        acc, drho, visc, bdrho = np.empty((n, 3)), np.empty(n), np.empty(n), np.empty(m)
        numba.set_num_threads(nt)
        try:
            inter.fluid_pass_parallel(layout, bsum, fcol, f_order, mass, bcol, np.ones(m), -math.inf, mass,
                                      grid.origin, grid.inv_cell, grid.dims, f_start, b_start, h,
                                      wendland_alpha_d(h), 0.01 * h * h, ALPHA, c0, NU, DELTA, RHO0, b, *G,
                                      acc, drho, visc)
            wall_rates(layout, bsum, b_order, brho, bdrho)
        finally:
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        outs.append((acc, drho, visc, bdrho))
    for a, b_ in zip(*outs):
        np.testing.assert_array_equal(a, b_)


def _passes(fluid_pass, boundary_pass):
    """acc, dρ/dt, visc of the fluid pass and a_b of the boundary pass on the jittered scene."""
    (fx, fv, frho, bx, bv, brho, h, c0, b, a_d, grid, f_start, f_order, b_start, b_order, pf, pb,
     fcol, bcol) = _columns()
    n, m = len(fx), len(bx)
    acc, drho, visc, bacc = np.empty((n, 3)), np.empty(n), np.empty(n), np.zeros((m, 3))
    mass = RHO0 * DP ** 3
    layout, bsum = ChunkBuffers().layout(fcol, grid, b_start, True)
    fluid_pass(layout, bsum, fcol, f_order, mass, bcol, np.ones(m), -math.inf, mass, grid.origin, grid.inv_cell,
               grid.dims, f_start, b_start, h, a_d, 0.01 * h * h, ALPHA, c0, NU, DELTA, RHO0, b, *G, acc, drho, visc)
    boundary_pass(np.arange(m), bx, bv, brho, pb, np.ones(m), -math.inf, fcol, mass, grid.origin, grid.inv_cell,
                  grid.dims, f_start, h, a_d, 0.01 * h * h, ALPHA, c0, NU, bacc)
    return acc, drho, visc, bacc


def test_mixed_precision_passes_are_float32_pairs_summed_in_float64():
    """run.precision = "mixed" against float64 on the same particles.

    Each pair term is formed in float32 from the float64 differences r_ab, v_ab, ρ_b − ρ_a: a
    relative error of a few u = 2⁻²⁴ ≈ 6e-8 per term; the float64 sums add nothing, and the
    errors of ~250 terms of random sign grow as √250 ≈ 16 times one term's. Tolerance 2e-6 of
    the largest value (≈ 30 u; measured 1.5-2.5 u on this scene); below 1e-9 would mean the
    mixed loops ran in float64."""
    ref = _passes(inter.fluid_pass_parallel, bnd.boundary_pass_parallel)
    mixed = _passes(inter.fluid_pass_mixed, bnd.boundary_pass_mixed)
    for name, r, x in zip(("acc", "drho", "visc", "bacc"), ref, mixed):
        scale = np.abs(r - G).max() if name == "acc" else np.abs(r).max()
        err = np.abs(x - r).max() / scale
        assert 1e-9 < err < 2e-6, (name, err)
