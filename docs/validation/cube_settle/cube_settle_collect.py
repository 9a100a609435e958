"""Cube settling (Wu et al. 2014): displacement of the cube's centre against the experiment, for runs
and earlier tables.

    .venv/bin/python docs/validation/cube_settle/cube_settle_collect.py NAME RUN|TABLE.csv [RUN|TABLE.csv ...]

Each RUN is a run directory of ``sphidem run cube-settle ...`` (its ``grains.csv``); a ``.csv``
argument is an earlier table of this script or of the case (columns ``t_s``, ``displacement_m``).
Writes ``NAME.png`` (the curves with the experiment) and ``NAME.csv`` here: per source, the RMS
error of the displacement against the experiment's points as a fraction of the travel, over
all of them (to 0.402 s) and over the window all sources cover (so that an unfinished run can be compared with a
finished one), the RMS difference from the first source over that window (in m, every 5 ms),
and the displacement at 0.1, 0.2, 0.3 and 0.36 s. A run's own table
(``displacement_m`` every output step) is written beside it as ``NAME_<run>.csv``.
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sphidem.run.case_plots import displacement_rms, reference

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "sphere_entry"))  # write_table lives with the sphere-entry scripts
from sphere_entry_collect import write_table  # noqa: E402


def displacement(src: Path):
    """(label, t, displacement of the centre from its start) of a run directory or a table."""
    if src.suffix == ".csv":
        tab = np.genfromtxt(src, delimiter=",", names=True)
        return src.stem, tab["t_s"], tab["displacement_m"]
    g = np.genfromtxt(src / "grains.csv", delimiter=",", names=True)
    g = g[g["id"] == 0]
    return src.name, g["t"], g["z"] - g["z"][0]


def rms_fraction(t, disp, ref_t, ref_disp, t_end):
    """RMS of (run − experiment) at the experiment's times in [0, t_end], over the travel there."""
    rms, travel = displacement_rms(t, disp, ref_t, ref_disp, t_end)
    return rms / travel


def main(name: str, sources: list[Path]):
    ref = reference("wu2014_sinking_cube_exp_y_vs_t.csv")
    ref_t, ref_disp = ref["t_s"], ref["y_m"] - ref["y_m"][0]
    t_ref_end = float(ref_t.max())
    curves = [displacement(s) for s in sources]
    common = min([t_ref_end] + [float(t.max()) for _, t, _ in curves])
    t_cmp = np.arange(0.0, common + 1e-9, 0.005)
    first = np.interp(t_cmp, curves[0][1], curves[0][2])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(ref_t, ref_disp, "ko", mfc="none", ms=4, label="Wu et al. 2014, experiment (digitised)")
    rows = []
    for src, (label, t, disp) in zip(sources, curves):
        kind = "table of an earlier run" if src.suffix == ".csv" else "run directory"
        ax.plot(t, disp, label=f"{label}, {kind} (to t = {t.max():.3g} s)")
        row = {"source": label, "t_reached_s": round(float(t.max()), 4), "common_window_s": round(common, 4),
               "rms_fraction_common": round(rms_fraction(t, disp, ref_t, ref_disp, common), 4),
               "rms_fraction_all": (round(rms_fraction(t, disp, ref_t, ref_disp, t_ref_end), 4)
                                    if t.max() >= t_ref_end else ""),
               "rms_vs_first_m": round(float(np.sqrt(np.mean((np.interp(t_cmp, t, disp) - first) ** 2))), 5)}
        for tq in (0.1, 0.2, 0.3, 0.36):
            row[f"disp_at_{tq}s_m"] = round(float(np.interp(tq, t, disp)), 5) if t.max() >= tq else ""
        rows.append(row)
        if src.suffix != ".csv":
            with open(HERE / f"{name}_{label}.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["t_s", "displacement_m"])
                w.writerows([[f"{a:.6g}", f"{b:.6g}"] for a, b in zip(t, disp)])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("vertical displacement of the centre (m)")
    ax.set_title("20 mm cube of 2120 kg/m³ released at the surface, dp = 4 mm, mDBC", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / f"{name}.png", dpi=130)
    write_table(HERE / f"{name}.csv", rows)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], [Path(a) for a in sys.argv[2:]])
