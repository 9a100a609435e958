"""Checks a finished grain-pack run against the issue's rest criteria and prints a table.

    .venv/bin/sphidem run grain-pack --out runs/grain-pack
    .venv/bin/python docs/validation/grain_pack/grain_pack_check.py runs/grain-pack

Criteria: final kinetic energy below 1e-6 of the potential energy released, largest node
overlap below 5 % of the mean equivalent radius, every grain inside the box. Copies the run's
final picture here as grain_pack_final.png and prints the table of README.md.
"""

import json
import shutil
import sys
from pathlib import Path

import numpy as np

from sphidem.case import loader
from sphidem.case.scene import build_scene
from sphidem.dem import DemSolver
from sphidem.run import checkpoint

HERE = Path(__file__).parent
run = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/grain-pack")
case, source, base = loader.load_case(str(run / "case.toml"))
scene = build_scene(case, source, base)
state, extra = checkpoint.load(run)
solver = DemSolver(scene.model, parallel=False)
pairs, pover, wover = solver.overlaps(state)
m = scene.model
req = np.array([m.shapes[s].equivalent_radius for s in m.grain_shape])
ke = solver.kinetic_energy(state)
g = np.asarray(m.params.gravity)
pe_released = float(extra["pe0"]) - float(-np.sum(m.grain_mass * (state.x @ g)))
max_overlap = float(max(pover.max(initial=0), wover.max(initial=0)))
size = np.asarray(case.domain.size)
inside = bool(np.all((state.x >= 0) & (state.x <= size)))
summary = json.loads((run / "summary.json").read_text())
rows = [
    ("final kinetic energy / potential energy released", ke / pe_released, "< 1e-6", ke / pe_released < 1e-6),
    ("largest node overlap / mean equivalent radius", max_overlap / req.mean(), "< 0.05", max_overlap / req.mean() < 0.05),
    ("grains outside the box", int((~np.all((state.x >= 0) & (state.x <= size), axis=1)).sum()), "0", inside),
]
print(f"Run: `{summary['case']}`, {summary['grains']} CT grains, {summary['nodes']} nodes, "
      f"t = {summary['final_time']:.4g} s in {summary['steps']} steps of {summary['dt']:.3g} s, "
      f"{summary['wall_time_s']:.0f} s wall ({summary['grain_steps_per_second']:.3g} grain-steps/s), "
      f"status {summary['status']}.\n")
print("| quantity | value | required | pass |\n|---|---|---|---|")
for name, value, req_text, ok in rows:
    print(f"| {name} | {value:.3g} | {req_text} | {'yes' if ok else 'NO'} |")
shutil.copy(run / "final.png", HERE / "grain_pack_final.png")
