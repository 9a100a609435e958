"""Grain–grain collisions of irregular CT grains: momentum conservation and order independence."""

import numpy as np
import pytest

from sphidem.dem import DemParameters, DemSolver, build_model, initial_state
from sphidem.grains import library


@pytest.fixture(scope="module")
def ct_shapes():
    return [g.shape for g in library.ct_sample(1e-3, 2650.0, node_spacing=1.5)[:3]]


def setup(shapes, order):
    params = DemParameters(kn=200.0, kt=150.0, friction=0.5, restitution=0.5, gravity=(0, 0, 0), dt_safety=0.05)
    x = np.array([[0.0, 0.0, 0.0], [0.0125, 0.002, -0.001], [0.003, 0.012, 0.002]])
    v = np.array([[0.2, 0.05, 0.0], [-0.2, 0.0, 0.03], [0.0, -0.25, 0.0]])
    w = np.array([[0.0, 3.0, 1.0], [2.0, 0.0, -1.0], [0.0, 0.0, 4.0]])
    q = np.array([[1.0, 0.2, 0.0, 0.1], [0.9, 0.0, 0.3, 0.0], [1.0, 0.0, 0.0, -0.4]])
    q /= np.linalg.norm(q, axis=1)[:, None]
    order = list(order)
    model = build_model([shapes[k] for k in order], [0, 1, 2], params)
    state = initial_state(model, x[order], q[order], v[order], w[order])
    return model, state, DemSolver(model)


def momenta(model, state):
    p = (model.grain_mass[:, None] * state.v).sum(axis=0)
    L = state.L.sum(axis=0) + (model.grain_mass[:, None] * np.cross(state.x, state.v)).sum(axis=0)
    return p, L


def test_collisions_conserve_linear_and_angular_momentum(ct_shapes):
    model, state, solver = setup(ct_shapes, [0, 1, 2])
    p0, L0 = momenta(model, state)
    touched = 0
    for _ in range(4000):
        solver.step(state)
        touched = max(touched, solver.report.contact_nodes)
    assert touched > 5  # the grains did collide
    p1, L1 = momenta(model, state)
    scale_p = np.abs(model.grain_mass[:, None] * state.v).sum()
    np.testing.assert_allclose(p1, p0, atol=1e-12 * scale_p)
    scale_L = np.linalg.norm(L0) + np.abs(state.L).sum()
    np.testing.assert_allclose(L1, L0, atol=1e-10 * scale_L)


def test_swapping_grain_order_gives_the_same_forces(ct_shapes):
    runs = []
    for order in ([0, 1, 2], [2, 0, 1]):
        model, state, solver = setup(ct_shapes, order)
        forces = []
        for _ in range(1500):
            solver.step(state)
            forces.append(solver.force.copy())
        inverse = np.argsort(order)
        runs.append((np.array(forces)[:, inverse], state.x[inverse]))
    assert np.abs(runs[0][0]).max() > 0
    np.testing.assert_allclose(runs[0][0], runs[1][0], rtol=1e-9, atol=1e-12 * np.abs(runs[0][0]).max())
    np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=0, atol=1e-12)
