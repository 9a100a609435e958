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


SQUARE_PRISM_AXIAL_CA = ((1.0, 0.68), (2.0, 0.36), (3.0, 0.24), (4.0, 0.19), (5.0, 0.15),
                         (6.0, 0.13), (7.0, 0.11), (10.0, 0.08))
"""Axial added-mass coefficient C_A of a square prism a × a × b in infinite fluid, on the volume
a²·b, against b/a (DNV-RP-H103 Table A-2)."""
SQUARE_PLATE_CA = 0.579
"""Square flat plate normal to its motion: C_A on the volume (π/4)·a³ (DNV-RP-H103 Table A-2)."""


def heave_added_mass(a: float, d: float) -> float:
    """Heave added mass of a floating square box of beam a and draft d, as a fraction of the
    displaced mass ρ_f a² d: half the infinite-fluid axial added mass of its double body (a
    square prism a × a × 2d), i.e. the rigid-lid (high-frequency) limit, without the tank walls.
    For 2d/a < 1 the double body's added mass m/(ρ a³) is interpolated linearly in 2d/a between
    the square plate (0.579·π/4 = 0.455 at 2d/a = 0) and the cube (0.68 at 2d/a = 1): an
    estimate, not a tabulated value."""
    ratio = 2.0 * d / a
    plate = SQUARE_PLATE_CA * np.pi / 4.0
    if ratio <= 1.0:
        m_double = plate + (SQUARE_PRISM_AXIAL_CA[0][1] - plate) * ratio  # ρ a³ units
    else:
        ba, ca = np.array(SQUARE_PRISM_AXIAL_CA).T
        m_double = float(np.interp(ratio, ba, ca)) * ratio
    return 0.5 * m_double / (d / a)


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


def oscillation_centre(t, z) -> float:
    """Mean of z(t) over the last whole period (between the last extremum and the one two
    before it), the centre of a heave oscillation without the bias of a part period; the mean
    over the second half of the record when there are fewer than three extrema."""
    t, z = np.asarray(t, float), np.asarray(z, float)
    te = extrema_times(t, z)
    if len(te) >= 3:
        sel = (t >= te[-3]) & (t <= te[-1])
        return float(np.trapezoid(z[sel], t[sel]) / (t[sel][-1] - t[sel][0]))
    return float(z[t >= 0.5 * t.max()].mean())


def free_surface_around_box(n_fluid: int, dp: float, tank_area: float, box_area: float, z_bottom: float) -> float:
    """Still-water level in a tank of plan area A around a floating box of plan area a² whose
    bottom is at z_b, from the fluid's volume V_f = N dp³ (each particle fills dp³; the weak
    compression, ~0.1 % at these depths, is neglected): V_f + a²(level − z_b) = A·level."""
    return (n_fluid * dp**3 - box_area * z_bottom) / (tank_area - box_area)


def floating_box(run_dir: Path, case, fluid=None) -> dict:
    """Centre height of grain 0 vs time, against the Archimedes equilibrium d = (ρs/ρf)·h, and
    the heave period against T0 = 2π√(d/g) (no added mass) and T0·√(1 + C_a) (C_a from
    :func:`heave_added_mass`). The draft is that of the oscillation's centre over its last
    period (:func:`oscillation_centre`), measured from the water level the fluid's volume
    gives (:func:`free_surface_around_box`; the blocks' top when ``fluid`` is None): cutting
    the box out of the lattice removes the sites inside it at its release height, not its
    equilibrium displacement."""
    spec = case.grains[0]
    h = spec.size[2]
    depth = max(b.max[2] for b in case.fluid.blocks)
    draft = spec.density / case.fluid.density * h
    g = _grains(run_dir)
    z_mean = oscillation_centre(g["t"], g["z"])
    if fluid is not None:
        size = case.domain.size
        depth = free_surface_around_box(fluid.n_fluid, fluid.params.dp, size[0] * size[1], spec.size[0] * spec.size[1],
                                        z_mean - h / 2)
    z_eq = depth - draft + h / 2
    measured_draft = depth - (z_mean - h / 2)
    grav = float(np.linalg.norm(case.dem.gravity))
    t0 = 2.0 * np.pi * np.sqrt(draft / grav)
    c_a = heave_added_mass(float(np.sqrt(spec.size[0] * spec.size[1])), draft)
    t_added = t0 * np.sqrt(1.0 + c_a)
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
            "water_level_m": depth,
            "heave_period_s": period, "heave_period_no_added_mass_s": t0, "heave_period_added_mass_s": t_added}


def crossing_time(t, depth) -> float:
    """Time at which a sinking grain's centre crosses the still surface (depth goes through 0);
    the first time when the series never crosses it."""
    return float(np.interp(0.0, depth, t)) if depth[0] <= 0 <= depth.max() else float(t[0])


def sphere_entry(run_dir: Path, case, fluid=None) -> dict:
    """Depth of the centre below the still surface vs time since it crossed it, vs Aristoff's band."""
    spec = case.grains[0]
    surface = max(b.max[2] for b in case.fluid.blocks)
    g = _grains(run_dir)
    depth = surface - g["z"]
    t0 = crossing_time(g["t"], depth)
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


def cube_settle(run_dir: Path, case, fluid=None) -> dict:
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
    if ((ref["t_s"] >= 0) & (ref["t_s"] <= g["t"].max())).sum() < 2:
        return {}
    rms, travel = displacement_rms(g["t"], disp, ref["t_s"], ref_disp, g["t"].max())
    return {"rms_error_m": rms, "rms_fraction_of_travel": rms / travel}


def displacement_rms(t, disp, ref_t, ref_disp, t_end) -> tuple[float, float]:
    """(RMS of run − experiment at the experiment's times in [0, t_end], the travel there):
    e = sqrt(mean((d(t_k) − d_ref(t_k))²)), travel = max |d_ref(t_k)|; the run is interpolated
    linearly to the experiment's times."""
    sel = (ref_t >= 0.0) & (ref_t <= t_end)
    err = np.interp(ref_t[sel], t, disp) - ref_disp[sel]
    return float(np.sqrt(np.mean(err ** 2))), float(np.abs(ref_disp[sel]).max())


def hydrostatic(run_dir: Path, case, fluid=None) -> dict:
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


def dam_break(run_dir: Path, case, fluid=None) -> dict:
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


def dam_break_grains(run_dir: Path, case, fluid=None) -> dict:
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


def case_plots(run_dir: Path, case, fluid=None) -> dict:
    """The case's reference plot (by case name), returning its measured quantities; ``fluid``:
    the run's final FluidSystem where the case needs it (the floating box's water level)."""
    fn = PLOTS.get(case.case.name)
    return fn(Path(run_dir), case, fluid) if fn else {}
