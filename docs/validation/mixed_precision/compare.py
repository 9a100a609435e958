"""run.precision = "mixed" against "float64" on the CPU: still water and the Lobovsky dam break.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/mixed_precision/compare.py [--runs runs/mixed]

1. Still water, H = 0.1 m in a tank 0.1 × 0.05 m, dp = 5 mm, DBC and mDBC, 0.3 s: the pressure
   profile at 19 heights averaged over 0.2 < t ≤ 0.3 s, in each precision, against ρ0 g (H − z).
2. The Lobovsky et al. (2014) dam break (``sphidem validate lobovsky``'s set-up) at dp = 20 mm,
   DBC, 1.0 s, in each precision (resumable runs under ``--runs``): sensor 1's first-impact peak
   and gauge H2's mean error against the experiment, and the largest differences between the
   two precisions' records.

Writes mixed_precision.csv (the table), hydrostatic_mixed.csv and mixed_precision.png here.
"""

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphidem.validation import lobovsky  # noqa: E402
from sphidem.validation.hydrostatic import still_water_profile  # noqa: E402
from sphidem.validation.runs import simulate  # noqa: E402

HERE = Path(__file__).parent
RHO, G, H = 1000.0, 9.81, 0.1
DP_STILL, DP_LOBOVSKY = 0.005, 0.02


def still_profile(boundary, precision):
    return still_water_profile(DP_STILL, boundary, precision=precision)


def lobovsky_run(precision, runs):
    rd = Path(runs) / f"lobovsky-dbc-{precision}"
    sets = lobovsky.sets(DP_LOBOVSKY, "dbc") + [f'run.precision="{precision}"']
    simulate("dam-break", sets, dp=DP_LOBOVSKY, t_end=1.0, run_dir=rd, threads=1)
    rows = lobovsky.rows_from_probes(rd / "probes.csv", "dbc")
    probes = np.genfromtxt(rd / "probes.csv", delimiter=",", names=True)
    return rows, probes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="runs/mixed")
    a = ap.parse_args()
    table = []
    fig, (ax0, ax1, ax2) = plt.subplots(1, 3, figsize=(13, 4))
    still = {}
    for bc in ("dbc", "mdbc"):
        for prec in ("float64", "mixed"):
            still[bc, prec] = still_profile(bc, prec)
        z, p64, n64 = still[bc, "float64"]
        _, pmx, nmx = still[bc, "mixed"]
        ref = RHO * G * (H - z)
        mid = int(np.argmin(abs(z - 0.5 * H)))
        body = (z >= 0.2 * H) & (z <= 0.7 * H)
        table += [
            (f"still water {bc}: mid-depth p / ρg(H − z) − 1, float64", p64[mid] / ref[mid] - 1),
            (f"still water {bc}: mid-depth p / ρg(H − z) − 1, mixed", pmx[mid] / ref[mid] - 1),
            (f"still water {bc}: max |p_mixed − p_float64| / ρgH over z = 0.2-0.7 H",
             float(np.max(abs(pmx - p64)[body])) / (RHO * G * H)),
            (f"still water {bc}: steps to 0.3 s, float64 / mixed", f"{n64} / {nmx}"),
        ]
        ax0.plot(p64, z, "o" if bc == "dbc" else "s", mfc="none", label=f"{bc} float64")
        ax0.plot(pmx, z, "+" if bc == "dbc" else "x", label=f"{bc} mixed")
    ax0.plot(ref, z, "k-", lw=0.8, label="ρ0 g (H − z)")
    ax0.set(xlabel="p (Pa)", ylabel="z (m)", title=f"still water, dp = {DP_STILL * 1000:g} mm, mean 0.2-0.3 s")
    ax0.legend(fontsize=7)
    with open(HERE / "hydrostatic_mixed.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["z_m", "p_ref_Pa"] + [f"p_{bc}_{prec}_Pa" for bc, prec in still])
        for k in range(len(z)):
            w.writerow([f"{z[k]:.4f}", f"{ref[k]:.3f}"] + [f"{v[1][k]:.3f}" for v in still.values()])

    res = {prec: lobovsky_run(prec, a.runs) for prec in ("float64", "mixed")}
    pick = ("sensor 1 (3 mm), dbc: first-impact peak p/ρgH, largest sample", "sensor 1 (3 mm), dbc: T of the peak",
            "gauge H2")
    for prec, (rows, _) in res.items():
        for r in rows:
            if r.quantity.startswith(pick):
                table.append((f"Lobovsky dp = {DP_LOBOVSKY * 1000:g} mm, {prec}: {r.quantity}", r.measured))
    d64, dmx = res["float64"][1], res["mixed"][1]
    n = min(len(d64), len(dmx))
    T = d64["t"][:n] * np.sqrt(G / 0.3)
    impact = (T >= lobovsky.IMPACT[0]) & (T <= lobovsky.IMPACT[1])
    p64, pmx = d64["p_sensor1"][:n][impact].max(), dmx["p_sensor1"][:n][impact].max()
    table.append(("Lobovsky: sensor 1 first-impact peak, (mixed − float64) / float64", float(pmx / p64 - 1.0)))
    for name in ("p_sensor1", "level_H2"):
        diff = np.abs(dmx[name][:n] - d64[name][:n])
        scale, unit = (RHO * G * 0.3, "ρgH") if name.startswith("p_") else (0.3, "H")
        over = diff > 1e-6 * scale
        table.append((f"Lobovsky: max |{name} mixed − float64| / {unit} over the run", float(diff.max()) / scale))
        table.append((f"Lobovsky: T at which |{name} mixed − float64| first exceeds 1e-6 {unit}",
                      float(T[int(np.argmax(over))]) if over.any() else "never (to T = %.3g)" % T[-1]))
    ax1.plot(T, d64["p_sensor1"][:n] / (RHO * G * 0.3), lw=0.8, label="float64")
    ax1.plot(T, dmx["p_sensor1"][:n] / (RHO * G * 0.3), lw=0.8, ls="--", label="mixed")
    ax1.set(xlabel="T = t √(g/H)", ylabel="p / ρgH", title=f"Lobovsky sensor 1, dp = {DP_LOBOVSKY * 1000:g} mm, DBC")
    ax1.legend(fontsize=7)
    ax2.plot(T, d64["level_H2"][:n] / 0.3, lw=0.8, label="float64")
    ax2.plot(T, dmx["level_H2"][:n] / 0.3, lw=0.8, ls="--", label="mixed")
    ax2.set(xlabel="T = t √(g/H)", ylabel="h / H", title="gauge H2")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "mixed_precision.png", dpi=110)
    with open(HERE / "mixed_precision.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["quantity", "value"])
        for q, v in table:
            w.writerow([q, f"{v:.4g}" if isinstance(v, float) else v])
    for q, v in table:
        print(f"{q:100s} {v:.4g}" if isinstance(v, float) else f"{q:100s} {v}")


if __name__ == "__main__":
    main()
