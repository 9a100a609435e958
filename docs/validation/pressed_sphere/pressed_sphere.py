"""The fluid load on a sphere resting on the floor, against Archimedes, at several dp and depths.

    .venv/bin/python docs/validation/pressed_sphere/pressed_sphere.py DP[,DP...] DEPTH[,DEPTH...] [OUT.csv] [--L=0.12] [--t-end=0.2]
    .venv/bin/python docs/validation/pressed_sphere/pressed_sphere.py plot TABLE.csv [TABLE.csv ...] OUT.png

For each dp and still-water depth H, two runs of ``tests/test_coupling.py``'s set-up (sphere
R = 20 mm, 3000 kg/m³, mDBC, a tank ``--L`` wide, default 0.12 m): the sphere held at mid-depth
(its load there is the buoyancy this dp gives a wetted sphere, ρ_f g V up to the lattice's
counting error) and the sphere held touching the floor (centre at z = R; held, so that the gap
does not depend on the DEM's overlap). Loads are averaged every step over the second half of
t_end (``--t-end``, default 0.2 s).

The difference held − floor is the pressure the floor sphere misses on the patch of its
lower surface where no fluid fits between it and the floor. Reported as the radius r_dry of
the floor patch that carries that much hydrostatic force, ρ_f g ∫_0^r_dry (H − z(r)) 2πr dr
with z(r) = R − √(R² − r²), and as the gap at its rim, g_dry = z(r_dry): if the mechanism is
the unwetted gap, g_dry is a fixed fraction of dp, the same at every depth.

Also writes, per run on the floor, the vertical fluid force on the sphere's particles binned
by their distance r from the vertical axis (lower half), against the hydrostatic pressure's
share of each ring: ``<OUT stem>_rings.csv``.
"""
import csv
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))
import test_coupling as tc  # noqa: E402

R, RHO_S, RHO_F, G = 0.02, 3000.0, 1000.0, 9.81
OPTS = dict(a[2:].split("=", 1) for a in sys.argv[1:] if a.startswith("--") and "=" in a)
L = float(OPTS.get("L", 0.12))  # tank width, m
T_END = float(OPTS.get("t-end", 0.2))  # s


def load_on(dp, depth, z, fixed, t_end, out):
    grain = tc.sphere(RHO_S, z, radius=R, fixed=fixed)
    run = tc.coupled(out, grain, name=f"p{dp * 1e3:g}-{depth * 1e3:g}-{z * 1e3:.1f}", t_end=t_end,
                     L=L, H=depth + 0.04, depth=depth, dp=dp, boundary="mdbc")
    f, cs = run.fluid, run.coupled
    mine = f.state.bound.body == 0
    loads, rows = [], []
    t0 = time.time()
    while f.state.t < t_end:
        cs.step()
        if f.state.t > t_end / 2:
            loads.append(cs.load_force[0, 2])
            rows.append(f.model.bound_mass * f.state.bound_acc[mine, 2])
    rel = f.state.bound.x[mine] - run.state.x[0]
    print(f"dp {dp * 1e3:g} mm H {depth * 1e3:g} mm z {z * 1e3:.2f} mm: fluid {f.n_fluid}, "
          f"sphere particles {cs.n_grain_particles}, {f.state.n_steps} steps, {time.time() - t0:.0f} s", flush=True)
    late = float(np.mean(loads[len(loads) // 2:]))  # the last quarter of t_end: is it settled?
    return float(np.mean(loads)), float(np.std(loads)), late, rel, np.mean(rows, axis=0)


def patch_force(r, depth):
    """Hydrostatic force on the sphere's floor cap out to radius r (N)."""
    return tc.floor_patch_force(R - np.sqrt(max(R * R - r * r, 0.0)), R, depth)


def gap_load(gap, depth):
    """Load / ρ_f g V of a wetted sphere on the floor that misses the floor patch of rim gap ``gap``."""
    return 1.0 - tc.floor_patch_force(gap, R, depth) / (RHO_F * G * 4 / 3 * np.pi * R**3)


def plot(tables, png):
    """Three panels: the rim gap / dp against R/dp; the floor load / Archimedes against R/dp with
    the load a sphere would feel missing the patch under the mean gap of the runs with R ≥ 4 dp;
    and per ring of the lower half, the fluid's vertical force over the hydrostatic share."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, rings = [], []
    for t in [t for t in tables if not t.endswith("_rings.csv")]:
        rows += list(csv.DictReader(open(t)))
        ring_csv = Path(t).with_name(Path(t).stem + "_rings.csv")
        if ring_csv.exists():
            rings += list(csv.DictReader(open(ring_csv)))

    def col(rs, k):
        return np.array([float(r[k]) for r in rs])

    q_run, ratio = col(rows, "R_over_dp"), col(rows, "g_dry_over_dp")
    c = float(np.mean(ratio[q_run >= 4]))
    depths = sorted(set(col(rows, "depth_mm")))
    fig, (ax0, ax, ax2) = plt.subplots(1, 3, figsize=(16, 5), gridspec_kw=dict(width_ratios=[1, 1.5, 1.2]))
    for k, depth in enumerate(depths):
        sel = [r for r in rows if float(r["depth_mm"]) == depth]
        ax0.plot(col(sel, "R_over_dp"), col(sel, "g_dry_over_dp"), "o", ms=9 - 1.5 * k, color=f"C{k}",
                 label=f"H = {depth:g} mm")
    ax0.axhline(c, color="k", lw=1, label=f"mean for R ≥ 4 dp: {c:.2f}")
    ax0.set_xscale("log")
    ax0.set_xticks([2, 4, 8, 16], ["2", "4", "8", "16"])
    ax0.minorticks_off()
    ax0.set_ylim(0, 1.2)
    ax0.set_xlabel("R / dp")
    ax0.set_ylabel("rim gap of the unloaded floor patch / dp")
    ax0.set_title("The gap under which the sphere\nmisses the floor's pressure", fontsize=10)
    ax0.legend(fontsize=8)
    ax0.grid(alpha=0.3, which="both")

    ax.axhspan(0.95, 1.05, color="0.85", label="test tolerance (±5 % of Archimedes)")
    q = np.geomspace(3.0, 400, 300)
    for k, depth in enumerate(depths):
        color = f"C{k}"
        sel = [r for r in rows if float(r["depth_mm"]) == depth]
        ax.plot(col(sel, "R_over_dp"), col(sel, "floor_over_arch"), "o", color=color, label=f"on the floor, H = {depth:g} mm")
        ax.plot(col(sel, "R_over_dp"), col(sel, "held_over_arch"), "s", mfc="none", color=color,
                label=f"held at mid-depth, H = {depth:g} mm")
        law = np.array([gap_load(c * R / v, depth / 1e3) for v in q])
        ax.plot(q, law, "-", color=color, lw=1)
        if np.any(law > 0.95):
            need = q[np.argmax(law > 0.95)]
            ax.annotate(f"{need:.0f}", (need, 0.95), color=color, textcoords="offset points",
                        xytext=(-4, -14 - 11 * k))
    ax.set_xscale("log")
    ax.set_xlabel("R / dp")
    ax.set_ylabel("fluid load / ρ_f g V")
    ax.set_ylim(-3.0, 1.3)
    ax.set_title(f"Sphere R = 20 mm touching the floor, mDBC. Lines: no load where the gap\n"
                 f"is under {c:.2f} dp; numbers: R/dp where a line reaches 0.95", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)

    runs = sorted({(float(r["dp_mm"]), float(r["depth_mm"])) for r in rings if R * 1e3 / float(r["dp_mm"]) >= 4},
                  key=lambda t: (-t[0], t[1]))
    for k, (dp, depth) in enumerate(runs):
        sel = [r for r in rings if float(r["dp_mm"]) == dp and float(r["depth_mm"]) == depth]
        mid = 0.5 * (col(sel, "r_in_mm") + col(sel, "r_out_mm")) / (R * 1e3)
        ax2.plot(mid, col(sel, "fluid_Fz_N") / col(sel, "hydrostatic_Fz_N"), "o-", color=f"C{k}",
                 label=f"dp = {dp:g} mm, H = {depth:g} mm")
        gap = [float(r["g_dry_mm"]) for r in rows if float(r["dp_mm"]) == dp and float(r["depth_mm"]) == depth][0]
        ax2.axvline(np.sqrt(2 * R * 1e3 * gap - gap * gap) / (R * 1e3), color=f"C{k}", ls=":", lw=1)
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_xlabel("ring radius r / R (lower half; dotted: the unloaded patch's radius)")
    ax2.set_ylabel("fluid vertical force / hydrostatic share of the ring")
    ax2.set_title("Where the load is missing (R ≥ 4 dp; the last ring, at the equator,\n"
                  "shares its force with the upper half's particles)", fontsize=10)
    ax2.set_ylim(-0.6, 1.4)
    ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"mean rim gap for R >= 4 dp: {c:.3f} dp; wrote {png}")


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if args and args[0] == "plot":
        return plot(args[1:-1], args[-1])
    dps = [float(v) for v in args[0].split(",")]
    depths = [float(v) for v in args[1].split(",")]
    out_csv = Path(args[2] if len(args) > 2 else "runs/pressed-sphere/pressed_sphere.csv")
    work = Path("runs/pressed-sphere")
    work.mkdir(parents=True, exist_ok=True)
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    V = 4 / 3 * np.pi * R**3
    arch = RHO_F * G * V
    table, rings = [], []
    for dp in dps:
        for depth in depths:
            z_held = R + dp * round((depth / 2 - R) / dp)  # same lattice offset as on the floor
            if z_held + R > depth - 2 * dp + 1e-9 or z_held - R < 2 * dp - 1e-9:
                raise SystemExit(f"depth {depth} m leaves no room to hold the sphere off the floor and surface at dp {dp}")
            held, *_ = load_on(dp, depth, z_held, True, T_END, work)
            floor, floor_sd, floor_late, rel, fz = load_on(dp, depth, R, True, T_END, work)
            missing = held - floor
            g_dry = tc.unwetted_gap(missing, R, depth) if 0.0 < missing < tc.floor_patch_force(R, R, depth) else float("nan")
            r_dry = np.sqrt(2 * R * g_dry - g_dry**2)
            table.append(dict(dp_mm=dp * 1e3, R_over_dp=R / dp, depth_mm=depth * 1e3, tank_m=L, t_end_s=T_END,
                              archimedes_N=round(arch, 4),
                              held_N=round(held, 4), held_over_arch=round(held / arch, 4),
                              floor_N=round(floor, 4), floor_sd_N=round(floor_sd, 4), floor_late_N=round(floor_late, 4),
                              floor_over_arch=round(floor / arch, 4), missing_N=round(missing, 4),
                              r_dry_mm=round(r_dry * 1e3, 2), g_dry_mm=round(float(g_dry) * 1e3, 3),
                              g_dry_over_dp=round(float(g_dry) / dp, 3)))
            print(table[-1], flush=True)
            low = rel[:, 2] < 0.0
            r = np.hypot(rel[low, 0], rel[low, 1])
            edges = np.arange(0.0, R + dp, dp)
            for a, b in zip(edges[:-1], edges[1:]):
                sel = (r >= a) & (r < b)
                rings.append(dict(dp_mm=dp * 1e3, depth_mm=depth * 1e3, r_in_mm=round(a * 1e3, 2),
                                  r_out_mm=round(b * 1e3, 2), particles=int(sel.sum()),
                                  fluid_Fz_N=round(float(fz[low][sel].sum()), 5),
                                  hydrostatic_Fz_N=round(patch_force(min(b, R), depth) - patch_force(a, depth), 5)))
            for path, rows in ((out_csv, table), (out_csv.with_name(out_csv.stem + "_rings.csv"), rings)):
                with open(path, "w", newline="") as fh:  # after every pair, so that a stopped study keeps its rows
                    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                    w.writeheader()
                    w.writerows(rows)
                print("wrote", path)


if __name__ == "__main__":
    main()
