"""The dam-break-shapes study at several dp: each headline quantity against dp, and whether it
has converged.

Converged means the two finest resolutions that reached the quantity's time differ by less than
:data:`TOLERANCE` of the finer one's value, |q(dp₁) − q(dp₂)| / |q(dp₁)| < 10 % (dp₁ < dp₂). A
displacement is compared against at least the grains' equivalent radius R,
|Δ| / max(|q(dp₁)|, R) < 10 %: a pack that barely moves vertically has a Z displacement of a
fraction of a millimetre, and its difference from the next resolution, relative to that, says
nothing about convergence (2 000 000 % for 0.6 mm against 3e-5 mm); a tenth of R (3.75 mm for the
paper's grains) is a length the pack's arrangement resolves. A quantity measured at one
resolution only has no verdict.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .pack_motion import pack_motion, water_volumes

TOLERANCE = 0.10
TIMES = (0.3, 0.9, 1.3)

QUANTITIES = (
    *((f"mean_dx_{t:g}s", f"mean X displacement at {t:g} s", "mm") for t in TIMES),
    *((f"mean_dz_{t:g}s", f"mean Z displacement at {t:g} s", "mm") for t in TIMES),
    ("peak_mean_speed", "peak mean grain speed", "m/s"),
    ("peak_mean_speed_time", "time of the peak mean grain speed", "s"),
    ("peak_fluid_kinetic_energy", "fluid kinetic energy at impact (its peak)", "J"),
    ("fluid_kinetic_energy_0.9s", "fluid kinetic energy at 0.9 s", "J"),
    ("fluid_kinetic_energy_1.3s", "fluid kinetic energy at 1.3 s", "J"),
    ("water_upstream_1.3s", "water held upstream at 1.3 s", "L"),
    ("top_grain_dx_1.3s", "top grain's X travel at 1.3 s", "mm"),
    ("top_grain_dz_1.3s", "top grain's Z travel at 1.3 s", "mm"),
    ("top_grain_peak_z", "top grain's highest rise", "mm"),
)
"""(key, description, unit) of each headline quantity; those in mm are displacements, judged
against at least the grains' equivalent radius (:func:`verdict`)"""


def grain_radius_mm(run_dir: Path | None = None) -> float:
    """The pack's equivalent radius R (mm): of the run's ``case.toml``, or of the built-in
    ``dam-break-grains`` case without one."""
    from ..case import loader

    own = Path(run_dir) / "case.toml" if run_dir is not None else None
    spec = str(own) if own is not None and own.exists() else "dam-break-grains"
    case, _, _ = loader.load_case(spec)
    return 1e3 * float(case.pack.equivalent_radius)


def dp_label(dp: float) -> str:
    """Folder name of one resolution: ``dp12.5mm``."""
    return f"dp{dp * 1e3:g}mm"


def _at(t, y, when):
    """y at time ``when``; NaN when the run did not reach it."""
    return float(np.interp(when, t, y)) if t[-1] >= when - 1e-9 else float("nan")


def headline(run_dir: Path) -> dict:
    """{quantity key: value in its unit} of one run (NaN where the run did not reach the time)."""
    m = pack_motion(run_dir)
    t = m["t"]
    q = {}
    for when in TIMES:
        q[f"mean_dx_{when:g}s"] = 1e3 * _at(t, m["mean_dx"], when)
        q[f"mean_dz_{when:g}s"] = 1e3 * _at(t, m["mean_dz"], when)
    k = int(np.argmax(m["mean_speed"]))
    q["peak_mean_speed"] = float(m["mean_speed"][k])
    q["peak_mean_speed_time"] = float(t[k])
    q["peak_fluid_kinetic_energy"] = float(m["fluid_kinetic_energy"].max())
    q["fluid_kinetic_energy_0.9s"] = _at(t, m["fluid_kinetic_energy"], 0.9)
    q["fluid_kinetic_energy_1.3s"] = _at(t, m["fluid_kinetic_energy"], 1.3)
    vol = water_volumes(run_dir)
    q["water_upstream_1.3s"] = 1e3 * _at(*vol["upstream"], 1.3) if "upstream" in vol else float("nan")
    q["top_grain_dx_1.3s"] = 1e3 * (_at(t, m["top_x"], 1.3) - m["top_x"][0])
    q["top_grain_dz_1.3s"] = 1e3 * (_at(t, m["top_z"], 1.3) - m["top_z"][0])
    q["top_grain_peak_z"] = 1e3 * float(m["top_z"].max() - m["top_z"][0])
    return q


def _radius_of(runs: dict[float, dict[str, Path]]) -> float:
    """:func:`grain_radius_mm` of the first run directory in {dp: {shape: run}} (the built-in
    case's when there is none)."""
    return grain_radius_mm(next((d for by_shape in runs.values() for d in by_shape.values()), None))


def verdict(values: dict[float, float], floor: float = 0.0) -> tuple[float, bool | None]:
    """(relative difference of the two finest finite values, converged?) of {dp: value}:
    |q(dp₁) − q(dp₂)| / max(|q(dp₁)|, ``floor``).

    (NaN, None) with fewer than two resolutions; a finer value of exactly 0 (and no floor)
    compares the difference against the coarser one's magnitude instead.
    """
    finite = sorted((dp, v) for dp, v in values.items() if np.isfinite(v))
    if len(finite) < 2:
        return float("nan"), None
    (_, fine), (_, coarse) = finite[0], finite[1]
    scale = max(abs(fine), floor) if (fine != 0 or floor > 0) else abs(coarse)
    rel = abs(fine - coarse) / scale if scale > 0 else 0.0
    return float(rel), bool(rel < TOLERANCE)


def load_series(path: Path) -> dict[float, dict[str, dict[str, float]]]:
    """{dp: {shape: {quantity: value}}} from a ``series.json`` written by :func:`write_series`
    (the values of earlier runs, whose run directories need not be kept)."""
    known: dict[float, dict[str, dict[str, float]]] = {}
    for r in json.loads(Path(path).read_text()):
        for dp, v in r["values"].items():
            known.setdefault(float(dp), {}).setdefault(r["shape"], {})[r["quantity"]] = float(v)
    return known


def series_table(runs: dict[float, dict[str, Path]], known=None, radius_mm: float | None = None) -> list[dict]:
    """Rows {shape, quantity, description, unit, values {dp: v}, relative_difference, converged}
    from {dp: {shape: run directory}}, and ``known`` {dp: {shape: {quantity: value}}}
    (:func:`load_series`) for the runs not given as directories. Displacements are judged
    against at least ``radius_mm`` (default: :func:`grain_radius_mm` of the first run, or of the
    built-in case)."""
    if radius_mm is None:
        radius_mm = _radius_of(runs)
    heads = {dp: dict(by_shape) for dp, by_shape in (known or {}).items()}
    for dp, by_shape in runs.items():
        heads.setdefault(dp, {}).update({s: headline(d) for s, d in by_shape.items()})
    shapes = sorted({s for by_shape in heads.values() for s in by_shape})
    rows = []
    for shape in shapes:
        for key, desc, unit in QUANTITIES:
            values = {dp: heads[dp][shape].get(key, float("nan")) for dp in sorted(heads) if shape in heads[dp]}
            rel, ok = verdict(values, radius_mm if unit == "mm" else 0.0)
            rows.append({"shape": shape, "quantity": key, "description": desc, "unit": unit, "values": values,
                         "relative_difference": rel, "converged": ok})
    return rows


def _word(ok) -> str:
    return {True: "converged", False: "not converged", None: "one resolution"}[ok]


def write_series(out: Path, runs: dict[float, dict[str, Path]], known=None, radius_mm: float | None = None) -> list[dict]:
    """``series.csv``, ``series.md``, ``series.json`` and ``series.png`` in ``out``; the rows
    (``known``, ``radius_mm``: see :func:`series_table`)."""
    out = Path(out)
    if radius_mm is None:
        radius_mm = _radius_of(runs)
    rows = series_table(runs, known, radius_mm)
    dps = sorted(set(runs) | set(known or {}), reverse=True)  # coarse to fine, left to right
    with open(out / "series.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["shape", "quantity", "unit", *(f"dp_{dp * 1e3:g}mm" for dp in dps),
                    "relative_difference", "converged"])
        for r in rows:
            w.writerow([r["shape"], r["quantity"], r["unit"],
                        *("" if not np.isfinite(r["values"].get(dp, np.nan)) else f"{r['values'][dp]:.6g}" for dp in dps),
                        "" if not np.isfinite(r["relative_difference"]) else f"{r['relative_difference']:.4f}",
                        "" if r["converged"] is None else str(r["converged"]).lower()])
    lines = [f"| pack | quantity | unit | {' | '.join(f'dp = {dp * 1e3:g} mm' for dp in dps)} | "
             "two finest differ by | verdict |", "|---" * (5 + len(dps)) + "|"]
    for r in rows:
        vals = " | ".join("–" if not np.isfinite(r["values"].get(dp, np.nan)) else f"{r['values'][dp]:.4g}" for dp in dps)
        rel = "–" if not np.isfinite(r["relative_difference"]) else f"{100 * r['relative_difference']:.1f} %"
        lines.append(f"| {r['shape']} | {r['description']} | {r['unit']} | {vals} | {rel} | {_word(r['converged'])} |")
    n_conv = sum(r["converged"] is True for r in rows)
    n_judged = sum(r["converged"] is not None for r in rows)
    lines += ["", f"{n_conv} of {n_judged} quantities converged (the two finest dp within "
              f"{100 * TOLERANCE:g} % of the finer value; displacements (mm) within {100 * TOLERANCE:g} % of the "
              f"larger of the finer value and the grains' equivalent radius, R = {radius_mm:.4g} mm)."]
    (out / "series.md").write_text("\n".join(lines) + "\n")
    (out / "series.json").write_text(json.dumps(
        [{**r, "values": {f"{dp:g}": v for dp, v in r["values"].items()}} for r in rows], indent=1, default=float))
    _plot(out / "series.png", rows, dps)
    return rows


def _plot(path, rows, dps):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(QUANTITIES)
    cols = 4
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4.2 * cols, 3.1 * ((n + cols - 1) // cols)))
    colour = {"cube": "tab:red", "irregular": "tab:blue", "angular": "tab:green"}
    for ax, (key, desc, unit) in zip(axes.flat, QUANTITIES):
        for r in (r for r in rows if r["quantity"] == key):
            d = np.array([dp for dp in dps if dp in r["values"]])
            v = np.array([r["values"][dp] for dp in d])
            ax.plot(1e3 * d, v, "o-", color=colour.get(r["shape"]),
                    label=f"{r['shape']}: {_word(r['converged'])}")
        ax.set_title(desc, fontsize=8)
        ax.set_xlabel("dp (mm)", fontsize=8)
        ax.set_ylabel(unit, fontsize=8)
        ax.invert_xaxis()  # finer to the right
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"dam break into a pack: headline quantities against dp (converged: the two finest within "
                 f"{100 * TOLERANCE:g} %; displacements: of at least the grains' radius)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


__all__ = ["QUANTITIES", "TOLERANCE", "dp_label", "grain_radius_mm", "headline", "load_series", "series_table", "verdict",
           "write_series"]
