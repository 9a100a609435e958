"""Small drivers shared by the DEM tests."""

import numpy as np

from sphidem.dem import DemParameters, DemSolver, build_model, initial_state


def read_reference(name):
    """A reference CSV from tests/data (``#`` lines are its source notes) as a structured array."""
    from pathlib import Path

    path = Path(__file__).parent / "data" / name
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return np.genfromtxt(lines, delimiter=",", names=True)


def collide_with_floor(shape, v0, params: DemParameters, height=None, max_steps=400000):
    """Drop ``shape`` at speed v0 onto the floor z = 0 (no gravity unless in params).

    Returns (restitution, contact duration) with the contact start and end found by linear
    interpolation of the lowest node's height between steps.
    """
    walls = (np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0]]))
    model = build_model([shape], [0], params, walls=walls)
    lowest = -shape.nodes[:, 2].min()
    z0 = lowest + (1e-6 if height is None else height)
    state = initial_state(model, [[0.0, 0.0, z0]], v=[[0.0, 0.0, -v0]])
    solver = DemSolver(model)
    t_in = t_out = None
    gap = z0 - lowest
    for _ in range(max_steps):
        solver.step(state)
        new_gap = state.x[0, 2] - lowest
        if t_in is None and new_gap < 0:
            t_in = state.t - solver.dt * new_gap / (new_gap - gap)
        elif t_in is not None and new_gap >= 0 and gap < 0:
            t_out = state.t - solver.dt * new_gap / (new_gap - gap)
            break
        gap = new_gap
    return state.v[0, 2] / v0, t_out - t_in, solver, state
