"""sph.integrator = "verlet" against "symplectic": the same cases, each against its reference.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/integrator/compare.py [--runs runs/integrator]

Both schemes take the same CFL time step (DualSPHysics v5 eq. 13, from the forces at n); the
Verlet step interacts once, the symplectic twice. Cases (the resumable runs under ``--runs``):

1. still water, H = 0.1 m, dp = 5 mm, DBC and mDBC, 0.3 s: the mid-depth pressure against
   ρ0 g (H − z) (mean over 0.2 < t ≤ 0.3 s), the profile's largest difference between schemes;
2. the Martin & Moyce (1952) surge front, a = 57.15 mm, dp = 3.57 mm, DBC: the largest
   |Z/Z_exp − 1| at T ≤ 2.55 (``sphidem validate surge-front``'s 10 %);
3. the Lobovsky et al. (2014) dam break at dp = 20 mm, DBC, 1.0 s: sensor 1's first-impact
   peak and its time, gauge H2's mean error, against the experiment;
4. the floating box (mDBC, dp = 10 mm, 1 s): draft error (±2 % of h) and heave period (its band);
5. the demo (DBC, six CT grains, 0.45 s): the grains' mean displacement, the fluid's kinetic
   energy at the end. The grains' paths through contacts are sensitive to any change: the scale
   of "different" is the symplectic run with a 10 % smaller time step (sph.cfl = 0.18), against
   which the Verlet run's distance from the symplectic one is read.

Writes integrator.csv (the table) and integrator.png here.
"""

import argparse
import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphidem.run.case_plots import reference  # noqa: E402
from sphidem.validation import lobovsky  # noqa: E402
from sphidem.validation.hydrostatic import still_water_profile  # noqa: E402
from sphidem.validation.runs import simulate  # noqa: E402
from sphidem.validation.surge_front import A, T_MAX, front_history  # noqa: E402

HERE = Path(__file__).parent
RHO, G, H = 1000.0, 9.81, 0.1
SCHEMES = ("symplectic", "verlet")
DP_STILL, DP_SURGE, DP_LOBOVSKY = 0.005, 0.00357, 0.02


def still(bc, scheme, runs):
    """z (m), p (Pa), steps of still water (:func:`still_water_profile`); kept in ``runs``."""
    path = Path(runs) / f"still-{bc}-{scheme}.csv"
    if not path.exists():
        z, p, n = still_water_profile(DP_STILL, bc, integrator=scheme)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, np.c_[z, p], delimiter=",", header=f"steps {n}")
    d = np.loadtxt(path, delimiter=",")
    return d[:, 0], d[:, 1], int(path.read_text().split()[2])


def surge(scheme, runs):
    """T, Z of the front every 10 steps to T = 3 (``sphidem validate surge-front``'s); kept in ``runs``."""
    return front_history(DP_SURGE, "dbc", Path(runs) / f"surge-{scheme}.csv", integrator=scheme)


def case_run(name, scheme, runs, sets=(), dp=None, t_end=None, name_tail=""):
    rd = Path(runs) / f"{name}-{scheme}{name_tail}"
    simulate(name, list(sets) + [f'sph.integrator="{scheme}"'], dp=dp, t_end=t_end, run_dir=rd, threads=1)
    return rd, json.loads((rd / "summary.json").read_text())


def grain_displacement(rd):
    """Mean and largest displacement (m) of the grains' centres from t = 0 to the end."""
    d = np.genfromtxt(rd / "grains.csv", delimiter=",", names=True)
    first, last = d[d["t"] == d["t"].min()], d[d["t"] == d["t"].max()]
    dist = np.linalg.norm(np.c_[last["x"] - first["x"], last["y"] - first["y"], last["z"] - first["z"]], axis=1)
    return float(dist.mean()), float(dist.max()), last


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="runs/integrator")
    a = ap.parse_args()
    table = []  # (quantity, symplectic, verlet, reference / tolerance)
    fig, axes = plt.subplots(1, 4, figsize=(17, 4))

    # 1. still water
    ax = axes[0]
    for bc, mk in (("dbc", "o"), ("mdbc", "s")):
        prof = {}
        for scheme in SCHEMES:
            z, p, n = still(bc, scheme, a.runs)
            prof[scheme] = (p, n)
            ax.plot(p, z, mk if scheme == "symplectic" else "+", mfc="none", label=f"{bc} {scheme}")
        ref = RHO * G * (H - z)
        mid = int(np.argmin(abs(z - 0.5 * H)))
        body = (z >= 0.2 * H) & (z <= 0.7 * H)
        ps, pv = prof["symplectic"][0], prof["verlet"][0]
        table += [
            (f"still water {bc}, dp 5 mm: mid-depth p / ρg(H − z) − 1", ps[mid] / ref[mid] - 1, pv[mid] / ref[mid] - 1,
             "±2 %"),
            (f"still water {bc}: max |p_verlet − p_symplectic| / ρgH over z = 0.2-0.7 H", "",
             float(np.max(abs(pv - ps)[body])) / (RHO * G * H), ""),
            (f"still water {bc}: steps to 0.3 s", prof["symplectic"][1], prof["verlet"][1], ""),
        ]
    ax.plot(ref, z, "k-", lw=0.8, label="ρ0 g (H − z)")
    ax.set(xlabel="p (Pa)", ylabel="z (m)", title="still water, dp = 5 mm, mean 0.2-0.3 s")
    ax.legend(fontsize=7)

    # 2. surge front
    ax = axes[1]
    r = reference("martin_moyce_1952_surge_front_n2_2_a2.25in.csv")
    tr, zr = r[r.dtype.names[0]], r[r.dtype.names[1]]
    ax.plot(tr, zr, "ko", mfc="none", label="Martin & Moyce, a = 2.25 in")
    worst = {}
    for scheme in SCHEMES:
        T, Z = surge(scheme, a.runs)
        sel = tr <= min(T_MAX, T.max())
        worst[scheme] = float(np.max(abs(np.interp(tr[sel], T, Z) / zr[sel] - 1)))
        ax.plot(T, Z, "-" if scheme == "symplectic" else "--", label=scheme)
    ax.set(xlabel="T = t √(2g/a)", ylabel="Z = front / a", title=f"surge front, DBC, a/dp = {A / DP_SURGE:.3g}",
           xlim=(0, 3.2), ylim=(0.8, 4))
    ax.legend(fontsize=7)
    table += [(f"surge front, DBC: largest |Z/Z_exp − 1| at T ≤ {T_MAX:g}", worst["symplectic"], worst["verlet"],
               "10 %")]

    # 3. Lobovsky
    rows, probes = {}, {}
    for scheme in SCHEMES:
        rd, summ = case_run("dam-break", scheme, a.runs, lobovsky.sets(DP_LOBOVSKY, "dbc"), DP_LOBOVSKY, 1.0)
        rows[scheme] = {r.quantity: r for r in lobovsky.rows_from_probes(rd / "probes.csv", "dbc")}
        probes[scheme] = np.genfromtxt(rd / "probes.csv", delimiter=",", names=True), summ
    for q, r in rows["symplectic"].items():
        if q.startswith(("sensor 1 (3 mm), dbc: first-impact peak p/ρgH, largest sample",
                         "sensor 1 (3 mm), dbc: T of the peak", "gauge H2")):
            table.append((f"Lobovsky dp = 20 mm: {q}", r.measured, rows["verlet"][q].measured, f"{r.reference}, tolerance {r.tolerance}"))
    table.append(("Lobovsky: steps to 1 s", probes["symplectic"][1]["steps"], probes["verlet"][1]["steps"], ""))
    ax = axes[2]
    for scheme in SCHEMES:
        d = probes[scheme][0]
        ax.plot(d["t"] * np.sqrt(G / 0.3), d["p_sensor1"] / (RHO * G * 0.3), lw=0.8,
                ls="-" if scheme == "symplectic" else "--", label=scheme)
    e = reference("lobovsky2014_H300_pressure_sensor1.csv")
    ax.plot(e[e.dtype.names[0]], e[e.dtype.names[1]], "k-", lw=0.5, label="Lobovsky et al. 2014, one record")
    ax.set(xlabel="T = t √(g/H)", ylabel="p / ρgH", title="Lobovsky sensor 1, dp = 20 mm, DBC", xlim=(0, 7))
    ax.legend(fontsize=7)

    # 4. floating box
    box = {s: case_run("floating-box", s, a.runs)[1] for s in SCHEMES}
    table += [("floating box, mDBC: draft error / h", box["symplectic"]["reference"]["error_fraction_of_h"],
               box["verlet"]["reference"]["error_fraction_of_h"], "±2 %"),
              ("floating box: heave period (s)", box["symplectic"]["reference"].get("heave_period_s"),
               box["verlet"]["reference"].get("heave_period_s"),
               f'{box["symplectic"]["reference"]["heave_period_no_added_mass_s"]:.4g}-'
               f'{box["symplectic"]["reference"]["heave_period_added_mass_s"]:.4g}'),
              ("floating box: steps", box["symplectic"]["steps"], box["verlet"]["steps"], "")]

    # 5. the demo
    ax = axes[3]
    demo = {}
    for scheme in SCHEMES:
        rd, summ = case_run("demo", scheme, a.runs)
        mean, largest, last = grain_displacement(rd)
        demo[scheme] = (mean, largest, summ)
        ax.plot(last["x"], last["z"], "o" if scheme == "symplectic" else "x", mfc="none", label=f"{scheme}, t = 0.45 s")
    rd, summ = case_run("demo", "symplectic", a.runs, ["sph.cfl=0.18"], name_tail="-cfl0.18")
    mean, largest, small_dt = grain_displacement(rd)
    demo["symplectic, cfl 0.18"] = (mean, largest, summ)
    ax.plot(small_dt["x"], small_dt["z"], "+", label="symplectic, CFL 0.18")
    ends = {k: grain_displacement(Path(a.runs) / f"demo-{k}")[2] for k in ("symplectic", "verlet",
                                                                            "symplectic-cfl0.18")}
    apart = {k: 1000 * float(np.linalg.norm(np.c_[ends[k]["x"] - ends["symplectic"]["x"],
                                                  ends[k]["y"] - ends["symplectic"]["y"],
                                                  ends[k]["z"] - ends["symplectic"]["z"]], axis=1).mean())
             for k in ("verlet", "symplectic-cfl0.18")}
    table.append(("demo: mean distance of each grain at 0.45 s from the symplectic run's (mm): "
                  "symplectic with CFL 0.18 | Verlet", apart["symplectic-cfl0.18"], apart["verlet"], ""))
    table.append(("demo, symplectic with CFL 0.18: mean / largest grain displacement (mm)", 1000 * mean,
                  1000 * largest, ""))
    d0 = np.genfromtxt(Path(a.runs) / "demo-symplectic" / "grains.csv", delimiter=",", names=True)
    d0 = d0[d0["t"] == 0]
    ax.plot(d0["x"], d0["z"], "k.", label="t = 0")
    ax.set(xlabel="x (m)", ylabel="z (m)", title="demo: the grains' centres", aspect="equal")
    ax.legend(fontsize=7)
    table += [("demo: mean grain displacement (mm)", 1000 * demo["symplectic"][0], 1000 * demo["verlet"][0], ""),
              ("demo: largest grain displacement (mm)", 1000 * demo["symplectic"][1], 1000 * demo["verlet"][1], ""),
              ("demo: fluid kinetic energy at 0.45 s (J)", demo["symplectic"][2]["fluid_kinetic_energy"],
               demo["verlet"][2]["fluid_kinetic_energy"], ""),
              ("demo: steps", demo["symplectic"][2]["steps"], demo["verlet"][2]["steps"], "")]

    fig.tight_layout()
    fig.savefig(HERE / "integrator.png", dpi=110)
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    with open(HERE / "integrator.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["quantity", "symplectic", "verlet", "reference"])
        for row in table:
            w.writerow([row[0]] + [fmt(v) for v in row[1:]])
    for row in table:
        print(f"{row[0]:90s} " + " | ".join(fmt(v) for v in row[1:]))


if __name__ == "__main__":
    main()
