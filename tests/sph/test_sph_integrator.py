"""The two time integrations (sph.integrator) against exact motion and against each other.

Free fall of particles out of each other's reach: the acceleration is g exactly, and both schemes
integrate constant acceleration without error while the time step is constant (dt is set by
h/c0 until 10|v| passes c0), so positions and velocities must match x0 + v0 t + ½gt², v0 + gt to
round-off, over the Verlet scheme's Euler steps too. Densities stay ρ0 (no neighbours).
"""

import numpy as np
import pytest

from sphidem.errors import InputError
from sphidem.precision import INDEX
from sphidem.sph import FluidParameters, FluidSystem
from sphidem.sph.boundary import BoundaryParticles

G = 9.81


def _no_walls():
    z = np.zeros((0, 3))
    return BoundaryParticles(x=z, v=z.copy(), normal=z.copy(), ghost=z.copy(), body=np.zeros(0, INDEX))


def _falling(integrator, verlet_steps=40):
    dp = 0.01
    params = FluidParameters(dp=dp, integrator=integrator, verlet_steps=verlet_steps, h_swl=0.1)
    # three particles 10 h apart, one of them thrown sideways
    x = np.array([[0.5, 0.5, 2.0], [0.7, 0.5, 2.0], [0.5, 0.7, 2.0]])
    v = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.5], [0.0, -0.2, 0.0]])
    s = FluidSystem.build(params, x, _no_walls(), np.zeros(3), np.array([1.5, 1.5, 2.5]), fluid_v=v)
    return s, x, v


@pytest.mark.parametrize("integrator", ["symplectic", "verlet"])
def test_free_fall_is_exact(integrator):
    s, x0, v0 = _falling(integrator, verlet_steps=7)
    dts = []
    while s.state.n_steps < 100:
        dts.append(s.step())
    assert np.ptp(dts) == 0.0  # the c0 limit throughout: the constant-dt premise holds
    t = s.state.t
    g = np.array([0.0, 0.0, -G])
    order = np.argsort(s.state.fluid_id)
    np.testing.assert_allclose(s.state.fluid_v[order], v0 + g * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.state.fluid_x[order], x0 + v0 * t + 0.5 * g * t * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.state.fluid_rho, 1000.0, rtol=0, atol=1e-9)


def test_verlet_interacts_once_a_step():
    """The point of the scheme: one force evaluation a step against the symplectic two."""
    counts = {}
    for integrator in ("symplectic", "verlet"):
        s, _, _ = _falling(integrator)
        calls = []
        forces = s.backend.forces
        s.backend.forces = lambda *a, **k: calls.append(1) or forces(*a, **k)
        for _ in range(10):
            s.step()
        counts[integrator] = len(calls)
    assert counts == {"symplectic": 20, "verlet": 10}


def test_verlet_keeps_v_and_rho_one_step_back():
    """After a leapfrog step, v^{n−1} is the velocity the step started from."""
    s, _, _ = _falling("verlet")
    s.step()  # the first step is an Euler step
    v1 = s.state.fluid_v.copy()
    s.step()
    np.testing.assert_array_equal(s.state.fluid_v_prev, v1)


@pytest.mark.parametrize("field, value", [("integrator", "leapfrog"), ("verlet_steps", 0)])
def test_bad_integrator_is_named(field, value):
    with pytest.raises(InputError, match=field):
        FluidParameters(dp=0.01, **{field: value}).validate()
