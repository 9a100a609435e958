"""The paper's Figs 17-20 quantities of one dam-break-into-a-pack run, from its tables.

From ``grains.csv`` (one row per grain per snapshot) and ``energy.csv``:

- mean X and Z displacement of the grains, ⟨x_i(t) − x_i(0)⟩ (Fig 18);
- X and Z of the top grain, the one highest at t = 0 after settling (Fig 19);
- mean grain speed ⟨|v_i|⟩ (Fig 20a);
- fluid kinetic energy Σ ½ m |v|² (Fig 17, as a time series);

and from ``probes.csv`` the water volume in the probe regions (water held behind the pack).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

COLUMNS = ("t", "mean_dx", "mean_dz", "top_x", "top_z", "mean_speed", "fluid_kinetic_energy")


def _table(path: Path):
    return np.genfromtxt(path, delimiter=",", names=True)


def pack_motion(run_dir: Path) -> dict:
    """{column: array} of :data:`COLUMNS`, one row per snapshot, plus 'top_id'."""
    run_dir = Path(run_dir)
    g = _table(run_dir / "grains.csv")
    e = _table(run_dir / "energy.csv")
    ids = np.unique(g["id"]).astype(int)
    times = np.unique(g["t"])
    n = len(ids)
    g = np.sort(g, order=["t", "id"])
    if len(g) != n * len(times):
        raise ValueError(f"{run_dir / 'grains.csv'}: {len(g)} rows is not {n} grains × {len(times)} snapshots")
    x = np.stack([g["x"], g["y"], g["z"]], axis=1).reshape(len(times), n, 3)
    v = np.stack([g["vx"], g["vy"], g["vz"]], axis=1).reshape(len(times), n, 3)
    top = int(np.argmax(x[0, :, 2]))
    d = x - x[0]
    out = {"t": times, "mean_dx": d[:, :, 0].mean(axis=1), "mean_dz": d[:, :, 2].mean(axis=1),
           "top_x": x[:, top, 0], "top_z": x[:, top, 2], "mean_speed": np.linalg.norm(v, axis=2).mean(axis=1),
           "fluid_kinetic_energy": np.interp(times, e["t"], e["fluid_kinetic_energy"]), "top_id": ids[top]}
    return out


def water_volumes(run_dir: Path) -> dict:
    """{region name: (t, m³)} from the ``volume_<name>`` columns of probes.csv (empty if none)."""
    path = Path(run_dir) / "probes.csv"
    if not path.exists():
        return {}
    p = _table(path)
    return {c[len("volume_"):]: (p["t"], p[c]) for c in p.dtype.names if c.startswith("volume_")}


def write_csv(path: Path, data: dict, columns=COLUMNS) -> Path:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for row in zip(*(data[c] for c in columns)):
            w.writerow([f"{v:.9g}" for v in row])
    return Path(path)


def plot_run(run_dir: Path, case) -> dict:
    """``pack_motion.csv`` and ``pack_motion.png`` of one run; returns its headline numbers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    m = pack_motion(run_dir)
    write_csv(run_dir / "pack_motion.csv", m)
    vol = water_volumes(run_dir)
    shape = case.pack.shape if case.pack is not None else "grains"
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    ax = axes[0, 0]
    ax.plot(m["t"], m["mean_dx"] * 1e3, label="mean X displacement")
    ax.plot(m["t"], m["mean_dz"] * 1e3, label="mean Z displacement")
    ax.set_ylabel("mm")
    ax = axes[0, 1]
    ax.plot(m["t"], m["top_x"], label=f"top grain ({m['top_id']}) X")
    ax.plot(m["t"], m["top_z"], label="top grain Z")
    ax.set_ylabel("m")
    ax = axes[1, 0]
    ax.plot(m["t"], m["mean_speed"], label="mean grain speed")
    ax.set_ylabel("m/s")
    ax = axes[1, 1]
    ax.plot(m["t"], m["fluid_kinetic_energy"], label="fluid kinetic energy (J)")
    if vol:
        ax2 = ax.twinx()
        for name, (t, v) in vol.items():
            ax2.plot(t, v * 1e3, ls="--", label=f"water {name} (L)")
        ax2.set_ylabel("litres")
        ax2.legend(fontsize=7, loc="center right")
    for a in axes.flat:
        a.set_xlabel("t (s)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{case.case.name}: {shape} pack, dp = {case.fluid.dp * 1e3:g} mm")
    fig.tight_layout()
    fig.savefig(run_dir / "pack_motion.png", dpi=110)
    plt.close(fig)
    return {"final_mean_dx_m": float(m["mean_dx"][-1]), "final_mean_dz_m": float(m["mean_dz"][-1]),
            "max_mean_speed_m_s": float(m["mean_speed"].max()),
            "max_fluid_kinetic_energy_J": float(m["fluid_kinetic_energy"].max())}


__all__ = ["COLUMNS", "pack_motion", "plot_run", "water_volumes", "write_csv"]
