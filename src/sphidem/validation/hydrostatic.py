"""Still water: the pressure at mid-depth against p = ρ g (H − z)."""

from __future__ import annotations

import numpy as np

from .registry import ValidationCase, keep, run_dir
from .runs import simulate
from .table import Row

TOLERANCE = 0.02  # WCSPH at 10 particles of depth: DualSPHysics' still-water pressures are within ~1-2 %


def still_water_profile(dp, boundary="dbc", size=(0.1, 0.05, 0.12), depth=0.1, t_from=0.2, t_to=0.3, **overrides):
    """Pressure (Pa) at 19 heights z = 5-95 % of ``depth`` on the tank's centre line, averaged over
    ``t_from`` < t ≤ ``t_to`` s of still water: (z (19,) m, p (19,) Pa, steps taken)."""
    from ..sph import hydrostatic_case, probe_pressure

    s = hydrostatic_case(dp, size=size, depth=depth, boundary=boundary, **overrides).system
    z = np.linspace(0.05, 0.95, 19) * depth
    pts = np.c_[np.full_like(z, 0.5 * size[0]), np.full_like(z, 0.5 * size[1]), z]
    acc = []
    while s.state.t < t_to:
        s.step()
        if s.state.t > t_from:
            acc.append(probe_pressure(s, pts))
    return z, np.mean(acc, axis=0), s.state.n_steps


def run(dp, out, runs, quick=False, threads=None):
    rd = run_dir(runs, dp, quick)
    case, summary = simulate("hydrostatic", dp=dp, run_dir=rd, threads=threads)
    keep(rd, out, {"hydrostatic_profile.png": "hydrostatic.png"})
    ref = summary["reference"]
    z, err = np.asarray(ref["z"]), np.asarray(ref["relative_error"])
    depth = max(b.max[2] for b in case.fluid.blocks)
    k = int(np.argmin(abs(z - 0.5 * depth)))
    t = case.case.t_end
    return [Row(f"pressure at mid-depth / ρg(H − z) − 1, t = {t:g} s", float(err[k]), 0.0,
                f"±{TOLERANCE:.0%}", bool(abs(err[k]) <= TOLERANCE))]


CASE = ValidationCase(
    name="hydrostatic", folder="hydrostatic", what="still water 0.1 m deep, DBC, 0.5 s",
    reference="p = ρg(H − z)", dp=0.01, quick_dp=0.01, seconds=22, quick_seconds=22, run=run)
