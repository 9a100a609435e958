"""Packs at two resolutions over the time all runs reached: mean X displacement, mean grain
speed and fluid kinetic energy (see README.md here).

    .venv/bin/python docs/validation/dam_break_grains/resolution_check.py \
        runs/study-20mm/cube runs/study-12.5mm/cube runs/study-20mm/irregular runs/study-12.5mm/irregular
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphidem.study.pack_motion import pack_motion  # noqa: E402

runs = [Path(a) for a in sys.argv[1:]]
data = {r: pack_motion(r) for r in runs}
t_common = min(d["t"][-1] for d in data.values())
fig, axes = plt.subplots(1, 3, figsize=(14, 4))
rows = []
for r, d in data.items():
    sel = d["t"] <= t_common + 1e-9
    dp = json.loads((r / "summary.json").read_text())["dp"]
    label = f"{r.name} (dp = {dp * 1000:g} mm)"
    axes[0].plot(d["t"][sel], 1e3 * d["mean_dx"][sel], label=label)
    axes[1].plot(d["t"][sel], d["mean_speed"][sel], label=label)
    axes[2].plot(d["t"][sel], d["fluid_kinetic_energy"][sel], label=label)
    k = np.searchsorted(d["t"], t_common - 1e-9)
    rows.append((label, d["t"][k], d["mean_dx"][k], d["mean_speed"][k], d["fluid_kinetic_energy"][k]))
for ax, yl in zip(axes, ("mean X displacement (mm)", "mean grain speed (m/s)", "fluid kinetic energy (J)")):
    ax.set_xlabel("t (s)")
    ax.set_ylabel(yl)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
fig.suptitle("resolution check over the common time", fontsize=10)
fig.tight_layout()
out = Path(__file__).parent
fig.savefig(out / "resolution_check.png", dpi=110)
with open(out / "resolution_check.csv", "w") as fh:
    fh.write("run,t_s,mean_dx_m,mean_speed_m_s,fluid_kinetic_energy_J\n")
    for row in rows:
        fh.write(f"{row[0]},{row[1]:.6g},{row[2]:.6g},{row[3]:.6g},{row[4]:.6g}\n")
print(open(out / "resolution_check.csv").read())
