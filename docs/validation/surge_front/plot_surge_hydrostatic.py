"""Plots of the hydrostatic and surge-front runs against the reference data; writes the surge error table.

    .venv/bin/python docs/validation/surge_front/plot_surge_hydrostatic.py

Reads the CSVs written by run_surge_hydrostatic.py (surge_<bc>.csv in this folder,
hydrostatic_<bc>.csv in ../hydrostatic) and the reference data in src/sphidem/data/reference.
Writes surge_front.png and surge_front_errors.csv here, hydrostatic_profile.png in ../hydrostatic.
"""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "..", "src", "sphidem", "data", "reference")
HYDROSTATIC = os.path.join(os.path.dirname(HERE), "hydrostatic")  # the hydrostatic case's folder


def ref(name):
    return np.loadtxt(os.path.join(DATA, name), delimiter=",", comments="#", skiprows=2)


def hydrostatic():
    fig, ax = plt.subplots(figsize=(4, 4))
    for bc, m in (("dbc", "o"), ("mdbc", "s")):
        f = os.path.join(HYDROSTATIC, f"hydrostatic_{bc}.csv")
        if os.path.exists(f):
            d = np.loadtxt(f, delimiter=",")
            ax.plot(d[:, 1], d[:, 0], m, mfc="none", label=f"SPH {bc}")
            ref_line = d
    ax.plot(ref_line[:, 2], ref_line[:, 0], "k-", label="ρ0 g (H − z)")
    ax.set_xlabel("p (Pa)")
    ax.set_ylabel("z (m)")
    ax.legend()
    ax.set_title("still water, H = 0.1 m, dp = 1 cm")
    fig.tight_layout()
    fig.savefig(os.path.join(HYDROSTATIC, "hydrostatic_profile.png"), dpi=110)


def surge():
    fig, ax = plt.subplots(figsize=(5, 4))
    mm = ref("martin_moyce_1952_surge_front_n2_2_a2.25in.csv")
    mm1 = ref("martin_moyce_1952_surge_front_n2_2_a1.125in.csv")
    ko = np.loadtxt(os.path.join(DATA, "koshizuka_oka_1996_surge_front.csv"), delimiter=",",
                    comments="#", skiprows=2)
    ax.plot(mm[:, 0], mm[:, 1], "ko", mfc="none", label="Martin & Moyce a = 2.25 in")
    ax.plot(mm1[:, 0], mm1[:, 1], "k^", mfc="none", label="Martin & Moyce a = 1.125 in")
    ax.plot(ko[:, 0], ko[:, 1], "kx", label="Koshizuka & Oka")
    rows = []
    for bc in ("dbc", "mdbc"):
        f = os.path.join(HERE, f"surge_{bc}.csv")
        if os.path.exists(f):
            d = np.loadtxt(f, delimiter=",")
            ax.plot(d[:, 0], d[:, 1], "-", label=f"SPH {bc}, a/dp = 16")
            sel = mm[:, 0] <= 3.0
            zs = np.interp(mm[sel, 0], d[:, 0], d[:, 1])
            for t, zr, z in zip(mm[sel, 0], mm[sel, 1], zs):
                rows.append((bc, t, zr, z, (z - zr) / zr))
    ax.set_xlim(0, 3.2)
    ax.set_ylim(0.8, 4)
    ax.set_xlabel("T = t √(2g/a)")
    ax.set_ylabel("Z = front / a")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "surge_front.png"), dpi=110)
    with open(os.path.join(HERE, "surge_front_errors.csv"), "w") as f:
        f.write("boundary,T,Z_martin_moyce,Z_sph,rel_error\n")
        for r in rows:
            f.write(f"{r[0]},{r[1]:.3f},{r[2]:.3f},{r[3]:.3f},{r[4]:+.3f}\n")


if __name__ == "__main__":
    hydrostatic()
    surge()
