"""Sphere water entry: depth of the centre against the Aristoff et al. model band, for any runs.

    .venv/bin/python docs/validation/sphere_entry/sphere_entry_collect.py NAME RUN [RUN ...] [TABLE.csv ...]

Each RUN is a run directory of ``sphidem run sphere-entry ...`` (its ``grains.csv`` and
``case.toml`` give the depth, the density, dp and the tank); a ``.csv`` argument is an earlier
table of this script, whose depths are drawn as markers (for runs whose directories are gone);
its rows for densities that no RUN argument has are copied into the new table.
Writes ``NAME.png`` and ``NAME.csv`` here: the depth of the centre below the still surface every
5 ms after the centre crossed it, with the model's C_d = 0.2-0.5 band and where it lies in the
band (0 at C_d = 0.5, 1 at C_d = 0.2), until the run's centre nears the floor. The table gives
the model as if there were no floor; the position in a band is left blank once the band's
C_d = 0.5 edge has reached the floor (the plot stops the model curves there).

The band is the model started at the crossing with the experiment's 2.17 m/s. The run's sphere
reaches the crossing slower: its lower half has met the water by then (the entry slam). The
plot and the table therefore also give the same model started from the run's own speed at
the crossing (columns ``own_*``): a comparison of the drag alone, without the slam. Curves of
the same density share a colour; the line style tells the tank width apart.
"""
import csv
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.integrate import solve_ivp

from sphidem.run.case_plots import crossing_time, reference

HERE = Path(__file__).resolve().parent
SURFACE, FLOOR_DEPTH = 0.11, 0.0973  # still surface; centre depth at which the sphere nears the floor
R, RHO_F, G, U0 = 0.0127, 1000.0, 9.81, 2.17
TABLE_COLUMNS = ["run", "density", "dp_m", "tank_m", "t_s", "depth_m", "band_cd0.5_m", "band_cd0.2_m",
                 "position_in_band", "speed_at_crossing_m_s", "own_cd0.5_m", "own_cd0.2_m", "position_in_own_band"]
COLOURS = {860: "tab:green", 1140: "tab:blue", 2300: "tab:red"}
STYLES = {0.2: "-", 0.1: "-."}


def model_a(rho_s, cd, v0, t):
    """Depth (m) at times ``t`` of the reference's model A, m z'' = m g − ½ ρ C_d π R² z'², z(0) = 0,
    z'(0) = v0 (it reproduces ``sphere_water_entry_theory.csv`` to 1e-6 m with v0 = 2.17 m/s)."""
    k = 0.5 * RHO_F * cd * np.pi * R * R / (rho_s * 4.0 / 3.0 * np.pi * R ** 3)
    sol = solve_ivp(lambda _, y: [y[1], G - k * y[1] * abs(y[1])], (0.0, float(t[-1])), [0.0, v0],
                    t_eval=t, rtol=1e-10, atol=1e-12)
    return sol.y[0]


def band(ref, rho):
    """The reference's depth band (C_d = 0.5 edge, C_d = 0.2 edge) for density ``rho``."""
    cols = [c for c in ref.dtype.names if c.startswith(f"zA_rho{rho}_")]
    return np.min([ref[c] for c in cols], axis=0), np.max([ref[c] for c in cols], axis=0)


def read_run(run: Path):
    """(density, dp, tank width, t since the crossing, depth, speed at the crossing) of one run."""
    case = tomllib.loads((run / "case.toml").read_text())
    rho = int(round(case["grains"][0]["density"]))
    g = np.genfromtxt(run / "grains.csv", delimiter=",", names=True)
    g = g[g["id"] == 0]
    depth = SURFACE - g["z"]
    t0 = crossing_time(g["t"], depth)
    v_cross = float(np.interp(t0, g["t"], -g["vz"]))
    return rho, case["fluid"]["dp"], case["domain"]["size"][0], g["t"] - t0, depth, v_cross


def position(d, b_lo, b_hi):
    """Where depth ``d`` lies in the band (0 at its C_d = 0.5 edge ``b_lo``, 1 at ``b_hi``); blank
    once that edge has reached the floor."""
    return round(float((d - b_lo) / (b_hi - b_lo)), 2) if b_lo < FLOOR_DEPTH else ""


def main(name: str, sources: list[Path]):
    ref = reference("sphere_water_entry_theory.csv")
    fig, ax = plt.subplots(figsize=(7.5, 5))
    rows, dps, drawn = [], set(), set()
    runs = {src: read_run(src) for src in sources if src.suffix != ".csv"}
    t_max = max([ref["t_s"].max()] + [float(r[3].max()) for r in runs.values()])
    t_own = np.arange(1, int(round(t_max / 5e-4)) + 1) * 5e-4
    run_rhos = {r[0] for r in runs.values()}
    for src in sources:
        if src.suffix == ".csv":
            with open(src, newline="") as fh:
                table = list(csv.DictReader(fh))
            if table and set(table[0]) == set(TABLE_COLUMNS):  # older tables (no own_* columns) are only drawn
                rows.extend(r for r in table if int(r["density"]) not in run_rhos)
            for rho in sorted({int(r["density"]) for r in table}):
                sel = [r for r in table if int(r["density"]) == rho]
                tank = f"{float(sel[0]['tank_m']):g}" if "tank_m" in sel[0] else "0.2"  # older tables: 0.2 m
                ax.plot([float(r["t_s"]) for r in sel], [float(r["depth_m"]) for r in sel], "o", ms=3.5, mfc="none",
                        color=COLOURS[rho], label=f"ρs = {rho} kg/m³, earlier run ({src.name}, {tank} m tank)")
                if "own_cd0.5_m" in sel[0]:  # the model from that run's own crossing speed, as for a run
                    ts = [0.0] + [float(r["t_s"]) for r in sel]
                    for col in ("own_cd0.5_m", "own_cd0.2_m"):
                        own = [0.0] + [min(float(r[col]), FLOOR_DEPTH) for r in sel]
                        ax.plot(ts, own, color=COLOURS[rho], lw=0.7, ls="--")
                drawn.add(rho)
                if "dp_m" in sel[0]:
                    dps.add(float(sel[0]["dp_m"]))
            continue
        rho, dp, tank, t, depth, v_cross = runs[src]
        dps.add(dp)
        drawn.add(rho)
        colour = COLOURS[rho]
        ax.plot(t, depth, color=colour, ls=STYLES.get(round(tank, 3), ":"),
                label=f"ρs = {rho} kg/m³, dp {dp * 1000:g} mm, {tank:g} m tank: {v_cross:.2f} m/s at the "
                f"crossing ({v_cross / U0 - 1:+.0%})")
        lo, hi = band(ref, rho)
        own_lo, own_hi = model_a(rho, 0.5, v_cross, t_own), model_a(rho, 0.2, v_cross, t_own)
        ax.plot(t_own, np.minimum(own_lo, FLOOR_DEPTH), color=colour, lw=0.7, ls="--")
        ax.plot(t_own, np.minimum(own_hi, FLOOR_DEPTH), color=colour, lw=0.7, ls="--")
        for tq in np.arange(0.005, t.max() + 1e-9, 0.005):
            d = float(np.interp(tq, t, depth))
            if d > FLOOR_DEPTH:
                break
            b_lo, b_hi = (float(np.interp(tq, ref["t_s"], b, right=np.nan)) for b in (lo, hi))
            if np.isnan(b_lo):  # past the reference table's end (0.1 s): use the model itself
                b_lo, b_hi = model_a(rho, 0.5, U0, [tq])[0], model_a(rho, 0.2, U0, [tq])[0]
            o_lo, o_hi = np.interp(tq, t_own, own_lo), np.interp(tq, t_own, own_hi)
            rows.append({"run": src.name, "density": rho, "dp_m": dp, "tank_m": tank, "t_s": round(float(tq), 4),
                         "depth_m": round(d, 5), "band_cd0.5_m": round(b_lo, 5),
                         "band_cd0.2_m": round(b_hi, 5),
                         "position_in_band": position(d, b_lo, b_hi),
                         "speed_at_crossing_m_s": round(v_cross, 3),
                         "own_cd0.5_m": round(float(o_lo), 5), "own_cd0.2_m": round(float(o_hi), 5),
                         "position_in_own_band": position(d, o_lo, o_hi)})
    for rho in sorted(drawn):
        lo, hi = band(ref, rho)
        ax.fill_between(ref["t_s"], np.minimum(lo, FLOOR_DEPTH), np.minimum(hi, FLOOR_DEPTH),
                        color=COLOURS[rho], alpha=0.18, lw=0)
    ax.axhline(FLOOR_DEPTH, color="k", lw=0.6, ls=":", label="centre near the floor")
    ax.fill_between([], [], [], color="0.7", label="Aristoff et al. model A, C_d 0.2-0.5, from 2.17 m/s")
    ax.plot([], [], color="k", lw=0.7, ls="--", label="model A, C_d 0.5 and 0.2, from the run's speed at the crossing")
    ax.set_xlim(0, max([0.07] + [float(r["t_s"]) + 0.005 for r in rows]))
    ax.set_ylim(0, 0.11)
    ax.invert_yaxis()
    ax.set_xlabel("t since the centre crossed the surface (s)")
    ax.set_ylabel("depth of the centre (m)")
    res = ", ".join(f"dp = {dp * 1000:g} mm (R/dp = {R / dp:.1f})" for dp in sorted(dps))
    ax.set_title(f"sphere entry, R = 12.7 mm at 2.17 m/s, {res}, mDBC", fontsize=9)
    ax.legend(fontsize=6.5, loc="upper right")
    fig.tight_layout()
    fig.savefig(HERE / f"{name}.png", dpi=130)
    write_table(HERE / f"{name}.csv", rows)


def write_table(path, rows):
    """Write ``rows`` (dicts with the same keys) as CSV and print them."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["t_s"])
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(r)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], [Path(a) for a in sys.argv[2:]])
