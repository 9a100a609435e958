"""Surge front (Martin & Moyce 1952, a/dp = 16, quasi-2D slab 4 dp thick) and the hydrostatic
pressure profile (H = 0.1 m, dp = 1 cm, 0.3 s), DBC and mDBC.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/surge_front/run_surge_hydrostatic.py

Writes surge_<bc>.csv (T = t√(2g/a), Z = front/a) in this folder and hydrostatic_<bc>.csv
(z, p_sim, p_ref) in ../hydrostatic.
"""

import os

import numpy as np

from sphidem.sph import hydrostatic_case, probe_pressure, surge_case, surge_front

HERE = os.path.dirname(os.path.abspath(__file__))
HYDROSTATIC = os.path.join(os.path.dirname(HERE), "hydrostatic")  # the hydrostatic case's folder
A = 0.05715


def surge(bc, a_over_dp=16):
    s = surge_case(A / a_over_dp, a=A, boundary=bc).system
    scale = np.sqrt(2 * 9.81 / A)
    rows = [(0.0, surge_front(s) / A)]
    while s.t * scale < 3.0:
        s.step()
        if s.n_steps % 10 == 0:
            rows.append((s.t * scale, surge_front(s) / A))
    np.savetxt(os.path.join(HERE, f"surge_{bc}.csv"), rows, delimiter=",",
               header=f"surge front, a={A} m, a/dp={a_over_dp}, {bc}\nT_t_sqrt_2g_over_a,Z", comments="# ")


def hydrostatic(bc):
    case = hydrostatic_case(0.01, size=(0.1, 0.05, 0.12), depth=0.1, boundary=bc)
    s = case.system
    z = np.linspace(0.005, 0.095, 19)
    pts = np.c_[np.full_like(z, 0.05), np.full_like(z, 0.025), z]
    acc = []
    while s.t < 0.3:
        s.step()
        if s.t > 0.2:
            acc.append(probe_pressure(s, pts))
    p = np.mean(acc, axis=0)
    np.savetxt(os.path.join(HYDROSTATIC, f"hydrostatic_{bc}.csv"), np.c_[z, p, 1000 * 9.81 * (0.1 - z)],
               delimiter=",", header=f"hydrostatic tank 0.1x0.05 m, H=0.1 m, dp=0.01 m, {bc}, "
               "mean over t in (0.2, 0.3] s\nz_m,p_sim_Pa,p_ref_Pa", comments="# ")


if __name__ == "__main__":
    for bc in ("dbc", "mdbc"):
        hydrostatic(bc)
        surge(bc)
