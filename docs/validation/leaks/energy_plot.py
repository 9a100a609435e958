"""Fluid and grain kinetic energy against time of several runs, one panel per group:

    .venv/bin/python docs/validation/leaks/energy_plot.py OUT.png "TITLE" NAME=RUN_DIR ... [-- "TITLE" NAME=RUN_DIR ...]

Reads each run directory's energy.csv; a line per run, fluid solid, grains dashed.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    out, args = Path(sys.argv[1]), sys.argv[2:]
    groups, cur = [], None
    for a in args:
        if a == "--":
            cur = None
        elif cur is None:
            cur = (a, [])
            groups.append(cur)
        else:
            name, run = a.split("=", 1)
            cur[1].append((name, Path(run)))
    fig, axes = plt.subplots(1, len(groups), figsize=(6.5 * len(groups), 4.2), squeeze=False)
    for ax, (title, runs) in zip(axes[0], groups):
        for k, (name, run) in enumerate(runs):
            e = np.genfromtxt(run / "energy.csv", delimiter=",", names=True)
            c = f"C{k}"
            ax.plot(e["t"], e["fluid_kinetic_energy"], color=c, label=f"{name}: fluid")
            ax.plot(e["t"], e["kinetic_energy"], color=c, ls="--", label=f"{name}: grains")
        ax.set_yscale("log")
        top = ax.get_ylim()[1]
        ax.set_ylim(top * 1e-9, top)  # the grains at rest sit at round-off; nine decades show the rest
        ax.set_xlabel("t (s)")
        ax.set_ylabel("kinetic energy (J)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main()
