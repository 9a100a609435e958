"""Tank walls, the mDBC 4×4 solve and ghost interpolation, the per-body load reduction."""

import numpy as np
import pytest

from sphidem.sph import hydrostatic_case
from sphidem.sph.boundary import body_force_torque, solve4, tank_walls, wall_layers
from sphidem.sph.neighbours import build_cell_list
from sphidem.sph.columns import position_columns
import sphidem.sph.boundary as bnd


def test_solve4_matches_lapack():
    rng = np.random.default_rng(5)
    for _ in range(20):
        a = rng.normal(size=(4, 4)) + 2 * np.eye(4)
        b = rng.normal(size=4)
        det, *x = solve4(*a.ravel(), *b)
        assert det == pytest.approx(np.linalg.det(a), rel=1e-10)
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-9, atol=1e-12)


def test_tank_walls_geometry():
    dp = 0.01
    size = np.array([0.1, 0.05, 0.08])
    n = wall_layers(0.02, dp)
    assert n == 4  # layers cover 2h = 4 dp
    w = tank_walls(size, dp, n)
    x = w.x
    inside = np.all((x > 0) & (x < size), axis=1)
    assert not inside.any()
    assert x[:, 2].max() < size[2]  # open top
    assert x[:, 2].min() == pytest.approx(-3.5 * dp)
    # count: outer shell minus the interior, open at the top
    assert len(w) == 18 * 13 * 12 - 10 * 5 * 8
    # floor particles: ghost = mirror through z = 0, normal +z
    floor = (x[:, 2] < 0) & np.all((x[:, :2] > 0) & (x[:, :2] < size[:2]), axis=1)
    np.testing.assert_allclose(w.ghost[floor], x[floor] * [1, 1, -1])
    np.testing.assert_allclose(w.normal[floor], np.tile([0, 0, 1.0], (floor.sum(), 1)))
    # an edge particle mirrors through the edge
    k = np.argmin(np.linalg.norm(x - [-0.005, 0.025, -0.005], axis=1))
    np.testing.assert_allclose(w.ghost[k], [0.005, 0.025, 0.005])
    assert np.all(w.body == -1)


def test_mdbc_ghost_interpolation_is_exact_for_a_linear_field():
    """A linear density field is reproduced at floor particles (first-order consistency)."""
    case = hydrostatic_case(0.01, size=(0.1, 0.05, 0.2), depth=0.1, boundary="mdbc")
    s = case.system
    g = s.model.grid
    rng = np.random.default_rng(0)
    fx = s.state.fluid_x + rng.uniform(-1e-3, 1e-3, s.state.fluid_x.shape)
    rho = 1003.0 + 20.0 * fx[:, 2] - 5.0 * fx[:, 0]
    fs, fo = build_cell_list(fx, g)
    out = np.zeros(s.n_bound)
    bnd.mdbc_density_parallel(s.state.bound.x, s.state.bound.ghost, fx, rho, s.model.fluid_mass, g.origin,
                            g.inv_cell, g.dims4, fs, fo, s.model.h, s.model.a_d, 1000.0, 1e-3, out)
    exact = 1003.0 + 20.0 * s.state.bound.x[:, 2] - 5.0 * s.state.bound.x[:, 0]
    bx = s.state.bound.x
    floor = (bx[:, 2] < 0) & np.all((bx[:, :2] > 0.02) & (bx[:, :2] < [0.08, 0.03]), axis=1)
    assert floor.sum() > 10
    np.testing.assert_allclose(out[floor], exact[floor], rtol=0, atol=1e-8)
    # boundary particles far above the water have no fluid neighbour: ρ0
    dry = bx[:, 2] > 0.1 + 2 * s.model.h + 0.01
    assert dry.any() and np.all(out[dry] == 1000.0)


def test_mdbc_still_water_wet_dry_and_fallback():
    """Still water: ghosts above the free surface are dry, all others wet; every wet boundary
    particle gets the hydrostatic density, the Shepard fallback (corners, water line) too."""
    from sphidem.backends.cpu.laws import hydrostatic_density

    case = hydrostatic_case(0.01, size=(0.1, 0.05, 0.12), depth=0.1, boundary="mdbc")
    s = case.system
    g = s.model.grid
    fs, fo = build_cell_list(s.state.fluid_x, g)
    rho = np.zeros(s.n_bound)
    wet = np.full(s.n_bound, -1.0)
    bnd.mdbc_state_parallel(s.state.bound.x, s.state.bound.ghost, position_columns(s.state.fluid_x, s.state.fluid_rho, fo),
                          s.model.fluid_mass, g.origin, g.inv_cell, g.dims4, fs, s.model.h, s.model.a_d, 1000.0, 1e-3,
                          *s.model.gravity, s.model.c0, False, rho, wet)
    gz = s.state.bound.ghost[:, 2]
    near = np.linalg.norm(s.state.bound.ghost - np.clip(s.state.bound.ghost, 0.0, [0.1, 0.05, 0.1]),
                          axis=1) < 2 * s.model.h  # ghosts with fluid in reach (or no fluid: dry)
    assert np.all(wet[gz > 0.1] == 0.0)  # above the water: nothing to mirror
    sub = (gz < 0.1) & near
    assert np.all(wet[sub] == 1.0)
    ref = np.array([hydrostatic_density(0.1 - z, 1000.0, s.model.b_tait, 9.81)
                    for z in s.state.bound.x[sub, 2]])
    # first order where well conditioned, hydrostatic Shepard fallback elsewhere: within
    # 0.01 kg/m³ (4 Pa); the plain Shepard value was 0.39 kg/m³ (150 Pa) low at floor corners
    np.testing.assert_allclose(rho[sub], ref, rtol=0, atol=1e-2)


def test_force_torque_reduction_by_body():
    rng = np.random.default_rng(2)
    n = 1000
    x = rng.uniform(size=(n, 3))
    acc = rng.normal(size=(n, 3))
    body = rng.integers(-1, 3, size=n)
    centres = rng.uniform(size=(3, 3))
    f, t = body_force_torque(x, acc, 0.5, body, centres)
    for k in range(3):
        sel = body == k
        fp = 0.5 * acc[sel]
        np.testing.assert_allclose(f[k], fp.sum(axis=0), rtol=1e-12)
        np.testing.assert_allclose(t[k], np.cross(x[sel] - centres[k], fp).sum(axis=0),
                                   rtol=1e-10, atol=1e-12)


def test_tank_walls_without_seam():
    # 0.15 m at dp = 0.02 m is 7.5 spacings (the Lobovsky tank's width at its default dp). On the
    # fluid's lattice the floor would jump from y = 0.13 to the far wall's first layer at 0.16,
    # a 1.5 dp seam the water ran through (32 particles below the floor by t = 0.38 s, mDBC).
    dp = 0.02
    size = np.array([0.2, 0.15, 0.1])
    w = tank_walls(size, dp, 3)
    floor_row = np.sort(w.x[(np.abs(w.x[:, 2] + 0.5 * dp) < 1e-9) & (np.abs(w.x[:, 0] - 0.01) < 1e-9), 1])
    gaps = np.diff(floor_row)
    n_in = round(0.15 / dp)
    assert gaps.max() <= dp * (1 + 0.5 / n_in) + 1e-12
    assert gaps.min() >= dp * (1 - 0.5 / n_in) - 1e-12
    # the far wall's first layer is still dp/2 outside its surface, the floor's sites within [0, W]
    assert floor_row.max() == pytest.approx(0.15 + 0.5 * dp + 2 * dp)
    inner = floor_row[(floor_row > 0) & (floor_row < 0.15)]
    assert inner.size == n_in and inner.min() > 0 and inner.max() < 0.15


def _reached(bound_x, fluid_x, h):
    """Boundary particles with a fluid particle closer than 2h (brute force)."""
    d2 = ((bound_x[:, None, :] - fluid_x[None, :, :]) ** 2).sum(axis=2)
    return (d2 < 4.0 * h * h).any(axis=1)


def test_mdbc_reached_only_skips_exactly_the_particles_out_of_every_fluid_particles_reach():
    """With ``reached_only`` a boundary particle with fluid within 2h gets the same bits as the
    full evaluation; one without keeps what it had (the deep layers, whose ghosts lie in the
    water, are about a third of those with fluid at the ghost)."""
    case = hydrostatic_case(0.01, size=(0.1, 0.05, 0.12), depth=0.1, boundary="mdbc")
    s = case.system
    g = s.model.grid
    rng = np.random.default_rng(4)
    fx = s.state.fluid_x + rng.uniform(-2e-3, 2e-3, s.state.fluid_x.shape)
    frho = 1000.0 + rng.uniform(0.0, 5.0, fx.shape[0])
    fs, fo = build_cell_list(fx, g)
    cols = position_columns(fx, frho, fo)
    out = {}
    for reached_only in (False, True):
        rho = np.full(s.n_bound, -7.0)
        wet = np.full(s.n_bound, -7.0)
        bnd.mdbc_state_parallel(s.state.bound.x, s.state.bound.ghost, cols, s.model.fluid_mass, g.origin,
                                g.inv_cell, g.dims4, fs, s.model.h, s.model.a_d, 1000.0, 1e-3,
                                *s.model.gravity, s.model.c0, reached_only, rho, wet)
        out[reached_only] = rho, wet
    reached = _reached(s.state.bound.x, fx, s.model.h)
    full_rho, full_wet = out[False]
    rho, wet = out[True]
    assert np.array_equal(rho[reached], full_rho[reached]) and np.array_equal(wet[reached], full_wet[reached])
    kept = rho == -7.0
    assert not kept[reached].any()
    assert np.all(kept[~reached] | (rho[~reached] == full_rho[~reached]))
    # worth having: the kept ones are a fifth or more of those interpolated at a ghost in the water
    assert kept.sum() > 0.2 * (full_rho > 1000.0).sum()


def test_a_flow_onto_new_walls_is_bitwise_the_same_with_the_unreached_boundary_particles_skipped():
    """The skipped particles' densities are read by no pair: a dam break thrown at the floor and
    the far wall, whose set of reached boundary particles changes as it goes, steps to the same
    bits with every boundary particle evaluated."""
    from sphidem.sph import dam_break_case

    states, reached = [], []
    for reached_only in (True, False):
        case = dam_break_case(0.03, boundary="mdbc")
        s = case.system
        s.state.fluid_v[:] = (3.0, 0.0, -1.0)
        backend = s.backend
        full = backend._mdbc

        def every(*a, _full=full, _flag=reached_only):
            return _full(*a[:16], _flag, *a[17:])
        backend._mdbc = every
        before = _reached(s.state.bound.x, s.state.fluid_x, s.model.h)
        for _ in range(30):
            s.step()
        reached.append((before, _reached(s.state.bound.x, s.state.fluid_x, s.model.h)))
        states.append((s.state.fluid_x.copy(), s.state.fluid_v.copy(), s.state.fluid_rho.copy(), s.state.t))
    before, after = reached[0]
    assert (after & ~before).sum() > 20  # the water reached boundary particles it did not reach at first
    for a, b in zip(*states):
        assert np.array_equal(a, b)


def test_mdbc_corrector_off_interpolates_once_a_step_and_the_corrector_uses_the_predictors_densities():
    """``mdbc_corrector = False`` (DualSPHysics' default): the ghost interpolation runs in the
    predictor only, and the corrector's forces see the wall densities and wet flags it left;
    the default interpolates in both (twice a step)."""
    from sphidem.sph import dam_break_case

    for corrector, per_step in ((True, 2), (False, 1)):
        case = dam_break_case(0.03, boundary="mdbc", mdbc_corrector=corrector)
        s = case.system
        s.state.fluid_v[:] = (3.0, 0.0, -1.0)
        backend = s.backend
        full = backend._mdbc
        calls = []

        def counted(*a, _full=full, _calls=calls):
            _calls.append(1)
            return _full(*a)
        backend._mdbc = counted
        seen = []
        forces = backend.forces

        def recorded(fx, fv, frho, brho, ghosts=True, _forces=forces, _seen=seen):
            out = _forces(fx, fv, frho, brho, ghosts)
            _seen.append((brho.copy(), s.state.bound_wet.copy()))
            return out
        backend.forces = recorded
        for _ in range(5):
            s.step()
        assert len(calls) == per_step * 5
        for k in range(0, len(seen), 2):
            (rho_p, wet_p), (rho_c, wet_c) = seen[k], seen[k + 1]
            if corrector:
                assert not np.array_equal(rho_p, rho_c)  # the water moved: new ghost densities
            else:
                assert np.array_equal(rho_p, rho_c) and np.array_equal(wet_p, wet_c)
