"""Tait equation of state, speed of sound, hydrostatic initial density."""

import math

import numpy as np
import pytest

from sphidem.case.fluid_scene import fluid_parameters
from sphidem.case.loader import load_case
from sphidem.errors import InputError
from sphidem.backends.cpu.laws import hydrostatic_density, tait_density, tait_pressure
from sphidem.physics.eos import sound_speed, tait_b
from sphidem.sph.interaction import pressure_parallel


def test_speed_of_sound_and_stiffness():
    # Lobovsky column: H = 0.3 m, coefsound 20
    c0 = sound_speed(20.0, 9.81, 0.3)
    assert c0 == pytest.approx(20.0 * math.sqrt(9.81 * 0.3))
    assert c0 == pytest.approx(34.31, abs=0.01)
    assert tait_b(c0, 1000.0) == pytest.approx(c0 ** 2 * 1000.0 / 7.0)
    # never softer than 10·√(gH)
    assert sound_speed(5.0, 9.81, 0.3) == pytest.approx(10.0 * math.sqrt(9.81 * 0.3))


def test_pressure_values():
    b = tait_b(30.0, 1000.0)
    assert tait_pressure(1000.0, 1000.0, b) == 0.0
    assert tait_pressure(1010.0, 1000.0, b) == pytest.approx(b * (1.01 ** 7 - 1.0), rel=1e-14)
    # small compressions: P ≈ c0² (ρ − ρ0)
    assert tait_pressure(1000.01, 1000.0, b) == pytest.approx(900.0 * 0.01, rel=1e-4)


def test_round_trip():
    b = tait_b(25.0, 997.0)
    for rho in np.linspace(980.0, 1030.0, 21):
        assert tait_density(tait_pressure(rho, 997.0, b), 997.0, b) == pytest.approx(rho, rel=1e-13)


def test_hydrostatic_density_gives_hydrostatic_pressure():
    """P(ρ(z)) = ρ0 g (H − z) exactly for the Tait hydrostatic initial density."""
    b = tait_b(20.0 * math.sqrt(9.81 * 0.3), 1000.0)
    for depth in (0.0, 0.05, 0.3):
        rho = hydrostatic_density(depth, 1000.0, b, 9.81)
        assert tait_pressure(rho, 1000.0, b) == pytest.approx(1000.0 * 9.81 * depth, rel=1e-12,
                                                              abs=1e-9)


def test_pressure_floor():
    """sph.min_pressure: P = max(P_Tait, p_min) in the particle kernels; −∞ leaves the Tait value."""
    b = tait_b(20.0, 1000.0)
    rho = np.array([990.0, 999.9, 1000.0, 1000.1, 1010.0])
    tait = np.array([tait_pressure(r, 1000.0, b) for r in rho])
    assert tait[0] < -3e3 and tait[1] < 0.0 < tait[3]
    for kernel in (pressure_parallel,):
        out = np.empty_like(rho)
        kernel(rho, 1000.0, b, -math.inf, out)
        np.testing.assert_allclose(out, tait, rtol=1e-14)
        kernel(rho, 1000.0, b, 0.0, out)
        np.testing.assert_allclose(out, np.maximum(tait, 0.0), rtol=1e-14)
        kernel(rho, 1000.0, b, -50.0, out)
        assert out[0] == -50.0 and out[1] == pytest.approx(tait[1]) and out[4] == pytest.approx(tait[4])
    assert fluid_parameters(load_case("sphere-entry")[0]).p_min == -math.inf
    assert fluid_parameters(load_case("sphere-entry", ["sph.min_pressure=0"])[0]).p_min == 0.0
    with pytest.raises(InputError, match="min_pressure"):
        load_case("sphere-entry", ["sph.min_pressure=10"])  # a floor above the ambient pressure
