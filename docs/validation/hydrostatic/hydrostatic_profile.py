"""The hydrostatic pressure profile with DBC and mDBC (tank 0.1 × 0.05 m, H = 0.1 m, dp = 10 mm,
0.3 s; probes at 19 heights averaged over 0.2 < t ≤ 0.3 s), against ρ0 g (H − z).

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/hydrostatic/hydrostatic_profile.py

Writes hydrostatic_{dbc,mdbc}.csv (z, p_sim, p_ref) and hydrostatic_profile.png here.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphidem.validation.hydrostatic import still_water_profile  # noqa: E402

HERE = Path(__file__).parent


def profile(bc):
    z, p, _ = still_water_profile(0.01, bc)
    d = np.c_[z, p, 1000 * 9.81 * (0.1 - z)]
    np.savetxt(HERE / f"hydrostatic_{bc}.csv", d, delimiter=",", header=f"hydrostatic tank 0.1x0.05 m, H=0.1 m, "
               f"dp=0.01 m, {bc}, mean over t in (0.2, 0.3] s\nz_m,p_sim_Pa,p_ref_Pa", comments="# ")
    return d


if __name__ == "__main__":
    fig, ax = plt.subplots(figsize=(4, 4))
    for bc, m in (("dbc", "o"), ("mdbc", "s")):
        d = profile(bc)
        ax.plot(d[:, 1], d[:, 0], m, mfc="none", label=f"SPH {bc}")
    ax.plot(d[:, 2], d[:, 0], "k-", label="ρ0 g (H − z)")
    ax.set_xlabel("p (Pa)")
    ax.set_ylabel("z (m)")
    ax.legend()
    ax.set_title("still water, H = 0.1 m, dp = 1 cm")
    fig.tight_layout()
    fig.savefig(HERE / "hydrostatic_profile.png", dpi=110)
