"""DEM contacts against analytic collisions (issue 3).

Contact convention: the per-node dashpot is linear and never clipped, so the contact ends
when the overlap returns to zero ('overlap' columns of the reference table); that is the
convention in which the textbook e = exp(−πζ/√(1 − ζ²)) and γ(e) of DESIGN §4 hold, so the
restitution a user asks for is the one a linear contact delivers.
"""

import numpy as np
import pytest

from sphidem.dem import DemParameters, DemSolver, build_model, initial_state
from sphidem.backends.cpu.laws import damping_ratio
from sphidem.grains import shapes
from dem_helpers import collide_with_floor, read_reference


@pytest.mark.parametrize("zeta_row", [3, 6, 9, 11])
def test_box_falling_flat_matches_linear_spring_dashpot(zeta_row):
    """All nodes of the bottom face touch at once: a linear spring of stiffness N_face·k_n."""
    ref = read_reference("dem_linear_spring_dashpot_analytic.csv")[zeta_row]
    zeta = ref["zeta"]
    e = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    box = shapes.box((0.02, 0.02, 0.02), density=2000.0, node_count=150)
    params = DemParameters(kn=1e3, kt=9e2, friction=0.4, restitution=e, gravity=(0, 0, 0), dt_safety=0.01)
    e_got, tc, solver, _ = collide_with_floor(box, 0.5, params)
    n_face = int(np.sum(np.isclose(box.nodes[:, 2], -0.01)))
    omega0 = np.sqrt(n_face * 1e3 / box.mass)
    assert e_got == pytest.approx(ref["e_overlap"], rel=0.01)
    assert omega0 * tc == pytest.approx(ref["omega0_tc_overlap"], rel=0.01)


@pytest.mark.parametrize("e", [0.3, 0.5, 0.7, 0.9])
def test_sphere_on_plane_restitution(e):
    """More nodes touch as the overlap grows (a nonlinear contact); the per-node dashpot scaled by
    the stiffness in contact keeps ζ(e) for the whole contact: e within 5 %."""
    ball = shapes.sphere(0.01, density=2500.0, node_count=3000)
    params = DemParameters(kn=50.0, kt=45.0, friction=0.4, restitution=e, gravity=(0, 0, 0), dt_safety=0.02)
    e_got, _, _, _ = collide_with_floor(ball, 0.5, params)
    assert e_got == pytest.approx(e, rel=0.05)


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
def test_spheres_head_on(e):
    ball = shapes.sphere(0.01, density=2500.0, node_count=3000)
    params = DemParameters(kn=50.0, kt=45.0, friction=0.4, restitution=e, gravity=(0, 0, 0), dt_safety=0.02)
    model = build_model([ball], [0, 0], params)
    state = initial_state(model, [[0, 0, 0], [0.02 + 1e-6, 0, 0]], v=[[0.25, 0, 0], [-0.25, 0, 0]])
    solver = DemSolver(model)
    p0 = (model.grain_mass[:, None] * state.v).sum(axis=0)
    for _ in range(200000):
        solver.step(state)
        if state.v[0, 0] < 0 and solver.report.contact_nodes == 0:
            break
    rel = (state.v[1, 0] - state.v[0, 0]) / 0.5
    assert rel == pytest.approx(e, rel=0.05)
    p1 = (model.grain_mass[:, None] * state.v).sum(axis=0)
    np.testing.assert_allclose(p1, p0, atol=1e-15)


def test_damping_ratio_formula():
    table = read_reference("dem_restitution_to_damping.csv")
    for row in table:
        assert damping_ratio(row["e"]) == pytest.approx(row["zeta"], rel=1e-5)
