"""The measurements the case plots take from a run's tables, checked on analytic signals."""

import numpy as np

from sphidem.run.case_plots import extrema_times, heave_period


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
