"""Dam-break surge front against Martin & Moyce (1952), column a wide and 2a high.

Quasi-2D: a slab 4 dp thick between two DBC side walls (not periodic), a/dp = 12.
Front = largest particle x + dp/2, Z = front/a, T = t √(2g/a); the experiment is the
a = 2.25 in series (src/sphidem/data/reference, digitised from Martin & Moyce 1952 Fig. 3).
"""

import os

import numpy as np
import pytest

from sphidem.sph import surge_case, surge_front

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "src", "sphidem", "data", "reference")
A = 0.05715
G = 9.81


def _reference():
    d = np.loadtxt(os.path.join(DATA, "martin_moyce_1952_surge_front_n2_2_a2.25in.csv"),
                   delimiter=",", comments="#", skiprows=2)
    return d[:, 0], d[:, 1]


@pytest.mark.slow
@pytest.mark.parametrize("boundary, integrator", [("dbc", "symplectic"), ("dbc", "verlet")])
def test_surge_front_follows_martin_moyce(one_thread, boundary, integrator):
    t_ref, z_ref = _reference()
    sel = t_ref <= 2.5
    dp = A / 12
    case = surge_case(dp, a=A, boundary=boundary, integrator=integrator)
    s = case.system
    scale = np.sqrt(2 * G / A)
    times, fronts = [0.0], [surge_front(s) / A]
    while s.state.t * scale < 2.6:
        s.step()
        times.append(s.state.t * scale)
        fronts.append(surge_front(s) / A)
    z_sim = np.interp(t_ref[sel], times, fronts)
    err = np.abs(z_sim - z_ref[sel]) / z_ref[sel]
    print(boundary, np.c_[t_ref[sel], z_ref[sel], z_sim])
    assert fronts[0] == pytest.approx(1.0)
    assert err.max() < 0.10
    assert s.total_mass() == pytest.approx(1000.0 * A * 2 * A * 4 * dp, rel=1e-12)
