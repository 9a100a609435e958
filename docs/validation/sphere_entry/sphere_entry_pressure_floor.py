"""Sphere entry with and without the pressure floor (sph.min_pressure = 0): depth, drag, cavity.

    .venv/bin/python docs/validation/sphere_entry/sphere_entry_pressure_floor.py runs/diag 0.004 2300

reads ``<runs>/sphere-<ρ>-<dp mm>mm-base`` and ``...-floor``, made by

    sphidem run sphere-entry --dp 0.004 --set grains.0.density=2300 [--set sph.min_pressure=0] \\
        --set output.every=0.001 --set 'output.vtk_times=[0.0,0.016,0.026,0.036]' --t-end 0.036 \\
        --serial --out runs/diag/sphere-2300-4mm-base   (or -floor)

and writes ``sphere_entry_floor_<ρ>_<dp>mm.png`` (depth against the model band, the drag
coefficient the fluid force gives, and the water around the sphere in the mid-plane at the last
snapshot) and ``.csv`` (every 2 ms after the centre crossed the surface).

The drag coefficient is that of the model the band comes from (Aristoff et al. 2010, model A,
m z'' = m g − ½ ρ C_d π R² z'², no buoyancy term): C_d = 2 F_z / (ρ π R² v²) with F_z the whole
vertical fluid force on the sphere (buoyancy included) and v its downward speed. grains.csv's
``fz`` is the sphere's whole force, its weight included, so F_z = fz + m g.

Part of F_z is hydrostatic: with the cavity open to the air (P = 0) above the sphere and water
under it, the wetted lower half carries ρ g π R² (z + 2R/3) (the head at the centre's depth z on
the projected area, plus the water of the half sphere), i.e. a share 2 g (z + 2R/3) / v² of C_d
that model A has no term for. The table gives C_d with that share removed (``cd_dyn_*``), and the
plot draws it dashed.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sphere_entry_collect import write_table  # this folder is on sys.path when run as a script
from sphidem.run.case_plots import crossing_time, reference
from sphidem.sph.vtk_output import read_pvd, read_vtp

HERE = Path(__file__).resolve().parent
SURFACE, R, RHO_F, X0 = 0.11, 0.0127, 1000.0, 0.1
VARIANTS = (("base", "tension allowed (default)", "tab:red"),
            ("floor", "pressure floor P ≥ 0 (sph.min_pressure = 0)", "tab:purple"))


def series(run, rho):
    g = np.genfromtxt(run / "grains.csv", delimiter=",", names=True)
    g = g[g["id"] == 0]
    depth = SURFACE - g["z"]
    t0 = crossing_time(g["t"], depth)
    v = -g["vz"]
    weight = rho * 4.0 / 3.0 * np.pi * R ** 3 * 9.81
    cd = 2.0 * (g["fz"] + weight) / (RHO_F * np.pi * R * R * np.maximum(v, 1e-9) ** 2)
    head = 2.0 * 9.81 * np.maximum(depth + 2.0 * R / 3.0, 0.0) / np.maximum(v, 1e-9) ** 2
    return g["t"] - t0, depth, v, cd, g["z"], cd - head, t0


def last_snapshot(run):
    """(time, points, fields) of the last fluid VTK snapshot in fluid.pvd, or None."""
    entries = read_pvd(run / "fluid.pvd")
    if not entries:
        return None
    t, path = entries[-1]
    pts, fields = read_vtp(path)
    return t, pts, fields


def main(runs: Path, dp: float, rho: int):
    tag = f"{dp * 1000:g}mm"
    ref = reference("sphere_water_entry_theory.csv")
    cols = [c for c in ref.dtype.names if c.startswith(f"zA_rho{rho}_")]
    lo, hi = np.min([ref[c] for c in cols], axis=0), np.max([ref[c] for c in cols], axis=0)
    fig, axes = plt.subplots(1, 4, figsize=(15, 4.2), gridspec_kw={"width_ratios": [1.2, 1.2, 1, 1]})
    axes[0].fill_between(ref["t_s"], lo, hi, color="0.8", lw=0, label="Aristoff model, C_d 0.2-0.5")
    data = {}
    for k, (name, label, colour) in enumerate(VARIANTS):
        run = runs / f"sphere-{rho}-{tag}-{name}"
        if not (run / "grains.csv").exists():
            continue
        t, depth, v, cd, z, cd_dyn, t0 = series(run, rho)
        data[name] = (t, depth, v, cd, cd_dyn)
        axes[0].plot(t, depth, color=colour, label=label)
        axes[1].plot(t, cd, color=colour, lw=0.8, label=label)
        after = t > 0
        axes[1].plot(t[after], cd_dyn[after], color=colour, lw=0.8, ls="--",
                     label="the same less the open cavity's hydrostatic share")
        snap = last_snapshot(run)
        ax = axes[2 + k]
        if snap is not None:
            ts, pts, fields = snap
            slab = np.abs(pts[:, 1] - X0) < 0.75 * dp  # the lattice rows either side of the plane
            sc = ax.scatter(pts[slab, 0], pts[slab, 2], c=fields["pressure"][slab], s=3, cmap="coolwarm",
                            vmin=-3000, vmax=3000)
            ax.add_patch(plt.Circle((X0, float(np.interp(ts - t0, t, z))), R, fill=False, color="k", lw=1.0))
            ax.set_xlim(X0 - 0.06, X0 + 0.06)
            ax.set_ylim(0.0, 0.16)
            ax.set_aspect("equal")
            t_cross = ts - t0
            ax.set_title(f"{name}: mid-plane, {t_cross * 1000:.0f} ms after the crossing", fontsize=8)
            fig.colorbar(sc, ax=ax, shrink=0.7, label="P (Pa)")
    axes[0].set_xlim(0, max(0.035, max((d[0][-1] for d in data.values()), default=0.035)))
    axes[0].set_ylim(0, 0.1)
    axes[0].invert_yaxis()
    axes[0].set_xlabel("t since the centre crossed the surface (s)")
    axes[0].set_ylabel("depth of the centre (m)")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"ρs = {rho} kg/m³, dp = {tag} (R/dp = {R / dp:.1f}), mDBC", fontsize=9)
    axes[1].axhspan(0.2, 0.5, color="0.85", lw=0)
    axes[1].set_ylim(0.0, 2.0)
    axes[1].set_xlim(-0.005, axes[0].get_xlim()[1])
    axes[1].set_xlabel("t since the centre crossed the surface (s)")
    axes[1].set_ylabel("C_d = 2 F_z / (ρ π R² v²)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / f"sphere_entry_floor_{rho}_{tag}.png", dpi=120)
    rows = []
    t_max = min((d[0][-1] for d in data.values()), default=0.0)
    for tq in np.arange(0.0, t_max + 1e-9, 0.002):
        row = {"t_s": round(float(tq), 4), "band_cd0.5_m": round(float(np.interp(tq, ref["t_s"], lo)), 5),
               "band_cd0.2_m": round(float(np.interp(tq, ref["t_s"], hi)), 5)}
        for name, (t, depth, v, cd, cd_dyn) in data.items():
            row[f"depth_{name}_m"] = round(float(np.interp(tq, t, depth)), 5)
            row[f"speed_{name}_m_s"] = round(float(np.interp(tq, t, v)), 4)
            # the drag coefficient averaged over the 2 ms before the sample (the force is noisy)
            w = (t > tq - 0.002) & (t <= tq)
            row[f"cd_{name}"] = round(float(np.mean(cd[w])), 3) if np.any(w) else ""
            row[f"cd_dyn_{name}"] = round(float(np.mean(cd_dyn[w])), 3) if np.any(w) and tq > 0 else ""
        rows.append(row)
    write_table(HERE / f"sphere_entry_floor_{rho}_{tag}.csv", rows)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "runs/diag"),
         float(sys.argv[2] if len(sys.argv) > 2 else 0.004), int(sys.argv[3] if len(sys.argv) > 3 else 2300))
