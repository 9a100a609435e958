"""Step-by-step record of a coupled run up to where it went unstable: per step and grain, the
velocity and spin before and after the impermeability correction, the fluid load and the
correction's impulse and moment, the deepest contact overlap and the fastest fluid particle.

    .venv/bin/python docs/validation/leaks/trace_instability.py RUN_DIR STEPS OUT.csv T_END [GRAIN ...]

RUN_DIR is resumed from its checkpoint for at most STEPS steps, its end time moved to T_END (s)
(copy it first: the run directory is advanced).
"""

import csv
import sys
from pathlib import Path

import numpy as np

from sphidem.coupling.coupled_step import CoupledSystem
from sphidem.run import simulation

run_dir, steps, out, t_end = Path(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3]), float(sys.argv[4])
grains = [int(g) for g in sys.argv[5:]] or None
rows = []
original_step, original_imp = CoupledSystem.step, CoupledSystem.impermeable_solids


def impermeable(self):
    before_v, before_w = self.state.v.copy(), self.state.omega.copy()
    moved = original_imp(self)
    self._trace_dv = self.state.v - before_v
    self._trace_dw = self.state.omega - before_w
    return moved


def step(self):
    self._trace_dv = np.zeros_like(self.state.v)
    self._trace_dw = np.zeros_like(self.state.omega)
    before = self.fluid.state.penetration["grain_corrections"]
    dt = original_step(self)
    s, f = self.state, self.fluid
    speed = np.linalg.norm(f.state.fluid_v[: f.n_fluid], axis=1)
    for g in grains or range(len(s.x)):
        rows.append({"step": f.state.n_steps, "t": f.state.t, "dt": dt, "grain": g,
                     **{f"v{a}": s.v[g, k] for k, a in enumerate("xyz")},
                     **{f"w{a}": s.omega[g, k] for k, a in enumerate("xyz")},
                     **{f"load_f{a}": self.load_force[g, k] for k, a in enumerate("xyz")},
                     **{f"load_t{a}": self.load_torque[g, k] for k, a in enumerate("xyz")},
                     **{f"corr_dv{a}": self._trace_dv[g, k] for k, a in enumerate("xyz")},
                     **{f"corr_dw{a}": self._trace_dw[g, k] for k, a in enumerate("xyz")},
                     "corrections_this_step": f.state.penetration["grain_corrections"] - before,
                     "max_overlap": self.dem.report.max_overlap, "max_fluid_speed": float(speed.max())})
    return dt


CoupledSystem.step, CoupledSystem.impermeable_solids = step, impermeable
summary = simulation.resume(run_dir, max_steps=steps, threads=1, t_end=t_end)
with open(out, "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print(summary["status"], summary.get("message", ""))
