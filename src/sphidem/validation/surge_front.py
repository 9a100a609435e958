"""Collapsing water column against Martin & Moyce (1952), column a wide and 2a high (n² = 2):
the front Z = x_front/a against T = t √(2g/a)."""

from __future__ import annotations

import numpy as np

from ..run.case_plots import reference
from .registry import BOUNDARY as LABEL, ValidationCase, run_dir
from .table import Row

A = 0.05715  # m, the a = 2.25 in series
T_MAX = 2.55  # the experiment's points to here; beyond, the front nears the tank's end wall
# 10 %: the experiment's two column sizes differ by up to 3.5 % in Z at the same T ≤ 2.55 (scale
# effects), and a front found to within one spacing is dp/a = 1/16 = 5 % of Z at T = 0.83
TOLERANCE = 0.10


def front_history(dp, boundary, path, **overrides):
    """T, Z of the front every 10 steps to T = 3, written to ``path`` (reused when there);
    ``overrides``: other :class:`~sphidem.sph.FluidParameters` (e.g. ``integrator``)."""
    if path.exists():
        d = np.loadtxt(path, delimiter=",")
        return d[:, 0], d[:, 1]
    from ..sph import surge_case, surge_front

    s = surge_case(dp, a=A, boundary=boundary, **overrides).system
    scale = np.sqrt(2 * 9.81 / A)
    rows = [(0.0, surge_front(s) / A)]
    while s.state.t * scale < 3.0:
        s.step()
        if s.state.n_steps % 10 == 0:
            rows.append((s.state.t * scale, surge_front(s) / A))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, rows, delimiter=",", header=f"surge front, a = {A} m, dp = {dp} m, {boundary}\n"
               "T_t_sqrt_2g_over_a,Z", comments="# ")
    return np.array(rows)[:, 0], np.array(rows)[:, 1]


def _plot(T, Z, boundary, dp, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    for name, m, label in (("martin_moyce_1952_surge_front_n2_2_a2.25in.csv", "o", "Martin & Moyce, a = 2.25 in"),
                           ("martin_moyce_1952_surge_front_n2_2_a1.125in.csv", "^", "Martin & Moyce, a = 1.125 in"),
                           ("koshizuka_oka_1996_surge_front.csv", "x", "Koshizuka & Oka 1996")):
        r = reference(name)
        ax.plot(r[r.dtype.names[0]], r[r.dtype.names[1]], "k" + m, mfc="none", label=label)
    ax.plot(T, Z, "-", label=f"sphidem {boundary}, a/dp = {A / dp:.3g}")
    ax.set_xlim(0, 3.2)
    ax.set_ylim(0.8, 4)
    ax.set_xlabel("T = t √(2g/a)")
    ax.set_ylabel("Z = front / a")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / ("surge-front.png" if boundary == "dbc" else f"surge-front-{boundary}.png"), dpi=110)
    plt.close(fig)


def runner(boundary):
    def run(dp, out, runs, quick=False, threads=None):
        T, Z = front_history(dp, boundary, run_dir(runs, dp, quick) / "surge.csv")
        _plot(T, Z, boundary, dp, out)
        r = reference("martin_moyce_1952_surge_front_n2_2_a2.25in.csv")
        tr, zr = r[r.dtype.names[0]], r[r.dtype.names[1]]
        sel = tr <= min(T_MAX, T.max())
        err = np.interp(tr[sel], T, Z) / zr[sel] - 1
        k = int(np.argmax(abs(err)))
        rows = [Row(f"front Z at T = {t:.3g}, {boundary}", float(np.interp(t, T, Z)), float(z),
                    f"±{TOLERANCE:.0%}", bool(abs(e) <= TOLERANCE)) for t, z, e in zip(tr[sel], zr[sel], err)]
        rows.append(Row(f"largest |Z/Z_exp − 1| at T ≤ {T_MAX:g} (T = {tr[sel][k]:.3g}), {boundary}",
                        float(abs(err[k])), 0.0, f"{TOLERANCE:.0%}", bool(abs(err[k]) <= TOLERANCE)))
        return rows
    return run


SECONDS = {"dbc": (51, 30), "mdbc": (138, 51)}  # (default, quick) on one core, 2026-12-21


def case(boundary):
    return ValidationCase(
        name="surge-front" + ("" if boundary == "dbc" else f"-{boundary}"), folder="surge_front",
        what=f"water column a = 57.15 mm wide, 2a high, quasi-2D slab 4 dp thick, {LABEL[boundary]}",
        reference="Martin & Moyce 1952 (a = 2.25 in)", dp=A / 16, quick_dp=A / 12,
        seconds=SECONDS[boundary][0], quick_seconds=SECONDS[boundary][1], run=runner(boundary))
