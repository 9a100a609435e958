"""Still water: pressure against p = ρ0 g (H − z), mass, and the fluid load on the walls.

Coarse: 10 particles over the depth (dp = 1 cm, H = 0.1 m), settled for 0.3 s (about 60 acoustic
crossings of the depth); pressures are averaged over the last 0.1 s.
"""

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # the settling runs: about 30 s

from sphidem.sph import hydrostatic_case, probe_pressure

RHO0 = 1000.0
G = 9.81
H = 0.1
SIZE = (0.1, 0.05, 0.12)


_CACHE = {}


# "mdbc, predictor only": the ghost densities interpolated once a step (sph.mdbc_corrector =
# false, DualSPHysics' default); "… verlet": the one-interaction step (sph.integrator); still
# water must not tell the difference
VARIANTS = {"dbc": dict(boundary="dbc"), "mdbc": dict(boundary="mdbc"),
            "mdbc, predictor only": dict(boundary="mdbc", mdbc_corrector=False),
            "dbc, verlet": dict(boundary="dbc", integrator="verlet"),
            "mdbc, verlet": dict(boundary="mdbc", integrator="verlet")}


def _settle(boundary):
    if boundary in _CACHE:
        return _CACHE[boundary]
    # wall_loads: the test below sums the walls' reaction
    case = hydrostatic_case(0.01, size=SIZE, depth=H, wall_loads=True, **VARIANTS[boundary])
    s = case.system
    mid = np.array([[0.5 * SIZE[0], 0.5 * SIZE[1], 0.5 * H]])
    samples = []
    while s.state.t < 0.3:
        s.step()
        if s.state.t > 0.2:
            samples.append(probe_pressure(s, mid)[0])
    _CACHE[boundary] = case, float(np.mean(samples))
    return _CACHE[boundary]


@pytest.fixture(scope="module", params=list(VARIANTS))
def settled(request):
    import numba
    n = numba.get_num_threads()
    numba.set_num_threads(1)  # shared cores: see conftest.one_thread
    try:
        return request.param, *_settle(request.param)
    finally:
        numba.set_num_threads(n)


# Both boundary conditions meet the 2 %. mDBC used to read +7 % here: boundary particles
# whose ghost node lies above the free surface (side walls above the water) kept pushing the
# surface particles down (and the Shepard fallback there gave them the density of the water
# below); they are now dry and exert no pressure (see sphidem.sph.boundary).
TOLERANCE = dict.fromkeys(VARIANTS, 0.02)


def test_mid_depth_pressure_is_hydrostatic(settled):
    boundary, case, p_mid = settled
    p_ref = RHO0 * G * (H - 0.5 * H)
    assert abs(p_mid - p_ref) / p_ref < TOLERANCE[boundary], (boundary, p_mid, p_ref)


def test_mid_depth_pressure_mdbc_within_two_percent():
    _, p_mid = _settle("mdbc") if "mdbc" not in _CACHE else _CACHE["mdbc"]
    p_ref = RHO0 * G * (H - 0.5 * H)
    assert abs(p_mid - p_ref) / p_ref < 0.02, p_mid


def test_mass_is_exact(settled):
    _, case, _ = settled
    s = case.system
    n = round(SIZE[0] / 0.01) * round(SIZE[1] / 0.01) * round(H / 0.01)
    assert s.n_fluid == n
    assert s.total_mass() == pytest.approx(RHO0 * SIZE[0] * SIZE[1] * H, rel=1e-12)


def test_walls_carry_the_weight_and_the_side_thrust(settled):
    """Fluid force on all walls = weight of the water; on the wall x = 0: ρgWH²/2 at H/3."""
    boundary, case, _ = settled
    s = case.system
    bx = s.state.bound.x
    # regroup the fixed walls into bodies for the reduction: 0 all walls, 1 the wall x = 0
    body = np.zeros(s.n_bound, dtype=np.int64)
    walls = s.state.bound.body.copy()
    centres = np.array([[0.0, 0.0, 0.0], [0.0, 0.5 * SIZE[1], 0.0]])
    force_all, _ = s.body_loads(centres[:1])  # fixed walls have id −1: nothing counted
    assert np.all(force_all == 0.0)
    try:
        s.state.bound.body = body
        f_all, _ = s.body_loads(centres[:1])
        side = (bx[:, 0] < 0.0) & (bx[:, 2] >= 0.0)
        body[:] = -1
        body[side] = 1
        f_side, t_side = s.body_loads(centres)
    finally:
        s.state.bound.body = walls
    weight = RHO0 * G * SIZE[0] * SIZE[1] * H
    assert f_all[0, 2] == pytest.approx(-weight, rel=0.025)
    assert abs(f_all[0, 0]) < 0.01 * weight and abs(f_all[0, 1]) < 0.01 * weight
    thrust = 0.5 * RHO0 * G * SIZE[1] * H ** 2
    moment = RHO0 * G * SIZE[1] * H ** 3 / 6.0
    print(boundary, f_all[0], f_side[1], -thrust, t_side[1], -moment)
    assert f_side[1, 0] == pytest.approx(-thrust, rel=0.10)
    assert t_side[1, 1] == pytest.approx(-moment, rel=0.15)
