"""The measurements the case plots take from a run's tables, checked on analytic signals."""

import numpy as np
import pytest

from sphidem.run.case_plots import (displacement_rms, extrema_times, free_surface_around_box, heave_added_mass, heave_period,
                                    oscillation_centre)


def test_heave_period_of_a_damped_oscillation():
    """A damped cosine sampled every 5 ms (the floating-box table): the period comes back within
    0.5 % (parabolic refinement of the extrema; the damping shifts them by less than that)."""
    period, tau = 0.41, 0.35
    t = np.arange(0.0, 1.0, 0.005)
    z = 0.095 - 0.015 * np.exp(-t / tau) * np.cos(2 * np.pi * t / period)
    assert abs(heave_period(t, z) - period) < 0.005 * period
    # a settled body's noise (tiny late wiggles) does not count as swings
    z_noisy = z + 1e-6 * np.sin(2 * np.pi * t / 0.013)
    assert abs(heave_period(t, z_noisy) - period) < 0.01 * period


def test_extrema_and_no_oscillation():
    t = np.linspace(0.0, 1.0, 201)
    te = extrema_times(t, np.sin(2 * np.pi * 2 * t))
    assert np.allclose(te, [0.125, 0.375, 0.625, 0.875], atol=1e-3)
    assert np.isnan(heave_period(t, 0.1 - 0.05 * t))  # monotonic: no period


def test_heave_added_mass_against_the_table():
    """Half the double body's axial added mass over the displaced mass: the cube (2d/a = 1)
    gives DNV's 0.68 and a slender prism (2d/a = 4) 0.19; a flat box lies between the square
    plate's limit (0.455 ρ a³ for the double body) and the cube."""
    assert heave_added_mass(0.06, 0.03) == pytest.approx(0.68)
    assert heave_added_mass(0.05, 0.1) == pytest.approx(0.19)
    flat = heave_added_mass(0.1, 0.03)  # m_a/(ρ a² d) with m_a between 0.5·0.455 and 0.5·0.68 ρ a³
    assert 0.5 * 0.4548 / 0.3 < flat < 0.5 * 0.68 / 0.3


def test_free_surface_from_the_fluid_volume():
    """A box of plan 0.1 × 0.1 m with its bottom 30 mm under a level of 80 mm, in a 0.2 × 0.2 m
    tank: the water (A·level − a²·d) gives back the level."""
    A, a2, level, d, dp = 0.04, 0.01, 0.08, 0.03, 0.01
    n = (A * level - a2 * d) / dp**3
    assert free_surface_around_box(n, dp, A, a2, level - d) == pytest.approx(level)


def test_oscillation_centre_of_a_damped_heave():
    """A damped cosine about 0.0778 m, cut mid-swing: the mean over the last whole period is
    within 2 % of the amplitude of the centre, the mean over the second half is not."""
    t = np.arange(0.0, 1.0, 0.005)
    z = 0.0778 - 0.008 * np.exp(-t / 0.6) * np.cos(2 * np.pi * t / 0.4)
    assert abs(oscillation_centre(t, z) - 0.0778) < 0.02 * 0.008
    assert abs(z[t >= 0.5].mean() - 0.0778) > 0.04 * 0.008


def test_displacement_rms_of_a_known_error():
    """A run offset from the experiment by 2 mm everywhere has an RMS error of 2 mm; the run is
    interpolated to the experiment's times, and only those in [0, t_end] count (travel there)."""
    ref_t = np.array([-0.01, 0.0, 0.1, 0.2, 0.3, 0.4])
    ref_d = np.array([0.0, 0.0, -0.02, -0.05, -0.08, -0.11])
    t = np.linspace(0.0, 0.4, 401)
    run = np.interp(t, ref_t, ref_d) - 0.002
    rms, travel = displacement_rms(t, run, ref_t, ref_d, 0.3)
    assert rms == pytest.approx(0.002, rel=1e-9)
    assert travel == pytest.approx(0.08)
    # an error growing linearly, e = 0.01·t: RMS over t = 0, 0.1, 0.2 is 0.01·sqrt(0.05/3)
    rms, travel = displacement_rms(t, np.interp(t, ref_t, ref_d) + 0.01 * t, ref_t, ref_d, 0.2)
    assert rms == pytest.approx(0.01 * np.sqrt(0.05 / 3), rel=1e-9)
    assert travel == pytest.approx(0.05)
