"""Rigid motion and friction: torque-free spin, incline stick/slip/roll, momentum (issue 3)."""

import numpy as np
import pytest

from sphidem.dem import DemParameters, DemSolver, build_model, initial_state
from sphidem.dem.rigid_motion import rotation_matrices
from sphidem.grains import shapes
from dem_helpers import read_reference


@pytest.mark.slow
def test_torque_free_intermediate_axis_conserves_energy_and_momentum():
    """An asymmetric grain spun about (almost) its intermediate axis tumbles (the tennis-racket
    flip) but keeps its kinetic energy and world angular momentum: 1e-4 relative, 100 turns."""
    grain = shapes.box((0.01, 0.02, 0.03), density=1000.0, node_count=60)
    params = DemParameters(gravity=(0, 0, 0))
    model = build_model([grain], [0], params)
    omega = np.array([1e-3, 2 * np.pi, 1e-3])  # ~1 turn per second about body y (the middle moment)
    state = initial_state(model, [[0, 0, 0]], omega=[omega])
    solver = DemSolver(model)
    period = 1.0
    solver.dt = period / 2000
    L0 = state.L[0].copy()
    E0 = solver.kinetic_energy(state)
    flips = 0
    prev = None
    for _ in range(100 * 2000):
        solver.step(state)
        # count flips of the body y axis relative to L
        s = np.sign(rotation_matrices(state.q)[0][:, 1] @ L0)
        if prev is not None and s != prev:
            flips += 1
        prev = s
    assert flips >= 2  # the intermediate-axis instability did act
    assert np.linalg.norm(state.L[0] - L0) / np.linalg.norm(L0) < 1e-4
    assert abs(solver.kinetic_energy(state) / E0 - 1) < 1e-4


def incline_walls(theta):
    n = np.array([-np.sin(theta), 0.0, np.cos(theta)])
    return np.zeros((1, 3)), n[None, :]


def run_on_incline(shape, theta, mu, duration, q=None, dt_safety=0.05):
    params = DemParameters(kn=2e3, kt=2e3, friction=mu, restitution=0.3, gravity=(0, 0, -9.81),
                           dt_safety=dt_safety)
    model = build_model([shape], [0], params, walls=incline_walls(theta))
    n = incline_walls(theta)[1][0]
    # start resting on the plane: lowest node along -n just touching, settled by a short rest
    r = rotation_matrices(np.array([q]))[0] if q is not None else np.eye(3)
    depth = -(shape.nodes @ r.T @ n).min()
    x0 = n * (depth - 1e-7)
    state = initial_state(model, [x0], q=None if q is None else [q])
    solver = DemSolver(model)
    slope = np.array([np.cos(theta), 0.0, np.sin(theta)])  # up the slope
    ts, ss = [], []
    while state.t < duration:
        solver.step(state)
        ts.append(state.t)
        ss.append(-(state.x[0] - x0) @ slope)
    ts, ss = np.array(ts), np.array(ss)
    # fit s = s0 + v0 t + a t²/2 over the second half (after the contact has settled)
    half = ts > 0.3 * duration
    coef = np.polyfit(ts[half], ss[half], 2)
    return 2 * coef[0], solver, state


def rows(theta_values, mu):
    table = read_reference("dem_incline_analytic.csv")
    return [r for r in table if r["mu"] == mu and r["theta_deg"] in theta_values]


@pytest.mark.parametrize("row", rows((10, 25, 40), 0.3), ids=lambda r: f"theta{int(r['theta_deg'])}")
def test_block_on_incline(row):
    """Block: a = g(sin θ − μ cos θ) when tan θ > μ, else it sticks (a = 0)."""
    theta = np.radians(row["theta_deg"])
    block = shapes.box((0.02, 0.02, 0.01), density=2000.0, node_count=200)
    half = np.array([np.cos(theta / 2), 0, np.sin(theta / 2), 0])  # rotate about y by +θ? align with slope
    half = np.array([np.cos(-theta / 2), 0, np.sin(-theta / 2), 0])
    a, _, _ = run_on_incline(block, theta, row["mu"], 0.25, q=half)
    if row["a_block"] == 0:
        assert abs(a) < 0.02
    else:
        assert a == pytest.approx(row["a_block"], rel=0.03)


@pytest.mark.parametrize("row", rows((10, 25, 40), 0.1) + rows((25,), 0.3), ids=lambda r: f"theta{int(r['theta_deg'])}-mu{r['mu']}")
def test_sphere_on_incline(row):
    """Sphere: rolls without slip (a = 5/7 g sin θ) when tan θ ≤ 3.5 μ, else slips at g(sin θ − μ cos θ)."""
    theta = np.radians(row["theta_deg"])
    ball = shapes.sphere(0.01, density=2000.0, node_count=4000)
    a, _, _ = run_on_incline(ball, theta, row["mu"], 0.3)
    assert a == pytest.approx(row["a_sphere"], rel=0.03)
