"""Each case's plot against its reference (DESIGN §7), written into the run directory."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np


def reference(name: str) -> np.ndarray:
    """A shipped reference CSV (``#`` lines skipped) as a structured array."""
    text = (resources.files("sphidem") / "data" / "reference" / name).read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return np.genfromtxt(lines, delimiter=",", names=True)


def _grains(run_dir: Path):
    g = np.genfromtxt(Path(run_dir) / "grains.csv", delimiter=",", names=True)
    return g[g["id"] == 0]


HEAVE_ADDED_MASS = 0.68
"""Heave added mass of a floating square box of beam a and draft d as a fraction of its mass
ρ_f a² d: half the infinite-fluid added mass of its double body (a square prism a × a × 2d,
C_A ≈ 0.68 on the volume a²·2d for 2d/a = 1, DNV-RP-H103 Table A-2), i.e. the rigid-lid
(high-frequency) limit, without the tank walls."""


def extrema_times(t, z):
    """Times of the interior local maxima and minima of z(t), refined by a parabola through
    each extremum and its two neighbours (s, ascending)."""
    t, z = np.asarray(t, float), np.asarray(z, float)
    dz = np.diff(z)
    k = np.nonzero(dz[:-1] * dz[1:] < 0)[0] + 1
    out = []
    for i in k:
        z0, z1, z2 = z[i - 1], z[i], z[i + 1]
        den = z0 - 2.0 * z1 + z2
        frac = 0.5 * (z0 - z2) / den if den != 0.0 else 0.0
        out.append(t[i] + frac * 0.5 * (t[i + 1] - t[i - 1]))
    return np.array(out)


def heave_period(t, z, amplitude_floor=0.05):
    """Period of a damped heave oscillation z(t) (s): twice the mean time between successive
    extrema, counting only swings larger than ``amplitude_floor`` of the first one (so that the
    noise of a settled body does not count); NaN with fewer than three such extrema."""
    te = extrema_times(t, z)
    if te.size < 3:
        return float("nan")
    ze = np.interp(te, t, z)
    swing = np.abs(np.diff(ze))
    keep = swing >= amplitude_floor * swing[0]
    last = np.argmin(keep) if not keep.all() else keep.size  # first swing below the floor ends the count
    if last < 2:
        return float("nan")
    return float(2.0 * (te[last] - te[0]) / last)


def floating_box(run_dir: Path, case) -> dict:
    """Centre height of grain 0 vs time, against the Archimedes equilibrium d = (ρs/ρf)·h, and
    the heave period against T0 = 2π√(d/g) (no added mass) and T0·√(1 + C_a) (C_a =
    :data:`HEAVE_ADDED_MASS`)."""
    spec = case.grains[0]
    h = spec.size[2]
    depth = max(b.max[2] for b in case.fluid.blocks)
    draft = spec.density / case.fluid.density * h
    z_eq = depth - draft + h / 2
    g = _grains(run_dir)
    late = g["t"] >= 0.5 * g["t"].max()
    z_mean = float(g["z"][late].mean())
    measured_draft = depth - (z_mean - h / 2)
    grav = float(np.linalg.norm(case.dem.gravity))
    t0 = 2.0 * np.pi * np.sqrt(draft / grav)
    t_added = t0 * np.sqrt(1.0 + HEAVE_ADDED_MASS)
    period = heave_period(g["t"], g["z"])
    fig, ax = _fig()
    ax.plot(g["t"], g["z"], label="sphidem: box centre")
    ax.axhline(z_eq, color="k", ls="--", label=f"Archimedes: draft {draft * 1000:.1f} mm")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("z of the centre (m)")
    ax.set_title(f"floating box: draft {measured_draft * 1000:.1f} mm vs {draft * 1000:.1f} mm "
                 f"({(measured_draft - draft) / h:+.1%} of h); heave period {period:.3f} s "
                 f"(2π√(d/g) = {t0:.3f} s, with added mass {t_added:.3f} s)", fontsize=8)
    _save(fig, ax, run_dir, "floating_box_draft.png")
    return {"draft_measured_m": measured_draft, "draft_archimedes_m": draft, "error_fraction_of_h": (measured_draft - draft) / h,
            "heave_period_s": period, "heave_period_no_added_mass_s": t0, "heave_period_added_mass_s": t_added}


def sphere_entry(run_dir: Path, case) -> dict:
    """Depth of the centre below the still surface vs time since it crossed it, vs Aristoff's band."""
    spec = case.grains[0]
    surface = max(b.max[2] for b in case.fluid.blocks)
    g = _grains(run_dir)
    depth = surface - g["z"]
    t0 = np.interp(0.0, depth, g["t"]) if depth[0] <= 0 <= depth.max() else g["t"][0]
    ref = reference("sphere_water_entry_theory.csv")
    rho = int(round(spec.density))
    cols = [c for c in ref.dtype.names if c.startswith(f"zA_rho{rho}_")]
    fig, ax = _fig()
    if cols:
        lo = np.min([ref[c] for c in cols], axis=0)
        hi = np.max([ref[c] for c in cols], axis=0)
        ax.fill_between(ref["t_s"], lo, hi, color="0.8", label="Aristoff et al. model, C_d 0.2-0.5")
    ax.plot(g["t"] - t0, depth, label=f"sphidem, ρs = {rho} kg/m³")
    ax.axhline(0.0973, color="k", lw=0.6, ls=":", label="centre near the floor")
    ax.set_xlabel("t since the centre crossed the surface (s)")
    ax.set_ylabel("depth of the centre (m)")
    ax.set_xlim(0, 0.1)
    _save(fig, ax, run_dir, "sphere_entry_depth.png")
    out = {"density": rho}
    for tq in (0.02, 0.05):
        if g["t"].max() - t0 >= tq:
            out[f"depth_at_{tq}s"] = float(np.interp(t0 + tq, g["t"], depth))
    return out


def cube_settle(run_dir: Path, case) -> dict:
    """Vertical displacement of the cube vs Wu et al. 2014 (displacements, not heights)."""
    g = _grains(run_dir)
    ref = reference("wu2014_sinking_cube_exp_y_vs_t.csv")
    disp = g["z"] - g["z"][0]
    ref_disp = ref["y_m"] - ref["y_m"][0]
    fig, ax = _fig()
    ax.plot(ref["t_s"], ref_disp, "o", mfc="none", label="Wu et al. 2014 experiment")
    ax.plot(g["t"], disp, label="sphidem")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("vertical displacement (m)")
    _save(fig, ax, run_dir, "cube_settle_displacement.png")
    sel = (ref["t_s"] >= 0) & (ref["t_s"] <= g["t"].max())
    if sel.sum() < 2:
        return {}
    model = np.interp(ref["t_s"][sel], g["t"], disp)
    travel = abs(ref_disp[sel]).max()
    rms = float(np.sqrt(np.mean((model - ref_disp[sel]) ** 2)))
    return {"rms_error_m": rms, "rms_fraction_of_travel": rms / travel}


def hydrostatic(run_dir: Path, case) -> dict:
    """Probe pressures at the end against ρg(H − z)."""
    p = np.genfromtxt(Path(run_dir) / "probes.csv", delimiter=",", names=True)
    depth = max(b.max[2] for b in case.fluid.blocks)
    rho, g = case.fluid.density, abs(case.dem.gravity[2])
    zs = np.array([pt.point[2] for pt in case.probes.pressure])
    last = np.array([p[f"p_{pt.name}"][-1] for pt in case.probes.pressure])
    exact = rho * g * (depth - zs)
    fig, ax = _fig()
    ax.plot(exact, zs, "k-", label="ρg(H − z)")
    ax.plot(last, zs, "o", label=f"sphidem at t = {p['t'][-1]:.3g} s")
    ax.set_xlabel("pressure (Pa)")
    ax.set_ylabel("z (m)")
    _save(fig, ax, run_dir, "hydrostatic_profile.png")
    return {"relative_error": (last / exact - 1).tolist(), "z": zs.tolist()}


def dam_break(run_dir: Path, case) -> dict:
    """Sensors and gauges against Lobovsky et al. 2014 (nondimensional)."""
    p = np.genfromtxt(Path(run_dir) / "probes.csv", delimiter=",", names=True)
    H = max(b.max[2] for b in case.fluid.blocks)
    rho, g = case.fluid.density, abs(case.dem.gravity[2])
    T = p["t"] * np.sqrt(g / H)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 4, figsize=(14, 6))
    for k in range(4):
        ax = axes[0, k]
        ref = reference(f"lobovsky2014_H300_pressure_sensor{k + 1}.csv")
        ax.plot(ref[ref.dtype.names[0]], ref[ref.dtype.names[1]], "k", lw=0.8, label="Lobovsky 2014")
        name = f"p_sensor{k + 1}"
        if name in p.dtype.names:
            ax.plot(T, p[name] / (rho * g * H), label="sphidem")
        ax.set_title(f"sensor {k + 1}", fontsize=9)
        ax.set_xlabel("t√(g/H)")
        ax = axes[1, k]
        ref = reference(f"lobovsky2014_H300_water_level_H{k + 1}.csv")
        ax.plot(ref[ref.dtype.names[0]], ref[ref.dtype.names[1]], "k", lw=0.8, label="Lobovsky 2014")
        name = f"level_H{k + 1}"
        if name in p.dtype.names:
            ax.plot(T, p[name] / H, label="sphidem")
        ax.set_title(f"gauge H{k + 1}", fontsize=9)
        ax.set_xlabel("t√(g/H)")
    axes[0, 0].set_ylabel("p/ρgH")
    axes[1, 0].set_ylabel("h/H")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(Path(run_dir) / "dam_break_probes.png", dpi=110)
    plt.close(fig)
    return {}


def dam_break_grains(run_dir: Path, case) -> dict:
    """The paper's Figs 17-20 quantities of one pack (compare packs with ``sphidem study``)."""
    from ..study.pack_motion import plot_run

    return plot_run(run_dir, case)


PLOTS = {"floating-box": floating_box, "sphere-entry": sphere_entry, "cube-settle": cube_settle,
         "hydrostatic": hydrostatic, "dam-break": dam_break, "dam-break-grains": dam_break_grains}


def _fig():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6, 4.5))


def _save(fig, ax, run_dir, name):
    import matplotlib.pyplot as plt

    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.savefig(Path(run_dir) / name, dpi=120, bbox_inches="tight")
    plt.close(fig)


def case_plots(run_dir: Path, case) -> dict:
    """The case's reference plot (by case name), returning its measured quantities."""
    fn = PLOTS.get(case.case.name)
    return fn(Path(run_dir), case) if fn else {}
