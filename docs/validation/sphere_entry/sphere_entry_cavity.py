"""Is the air cavity behind an entering sphere open or closed? Read from the fluid snapshots.

For each ``vtk/fluid_NNNNN.vtp`` of a sphere-entry run, take the sphere's centre at that time
from ``grains.csv`` and look at the water in a vertical core above it: a cylinder of radius R/2
on the sphere's axis, from the sphere's top up to the still surface, cut in slices one dp thick.
A slice is *filled* when it holds at least half the particles a full slice would (π (R/2)² dp /
dp³). Printed and written per snapshot:

- ``fill``: the particles in the whole core over those a full core would hold (0 = open cavity
  all the way to the surface, 1 = water all the way);
- ``air_above_top_m``: the height from the sphere's top to the lowest filled slice (0 when
  water touches the sphere's top; the core's height when no slice is filled: open cavity);
- ``closed``: 1 when some slice is filled, i.e. water closes the core somewhere above the sphere.

    python sphere_entry_cavity.py RUN_DIR [OUT.csv]

RUN_DIR is a ``sphidem run sphere-entry`` directory (its ``case.toml`` gives the sphere's radius,
dp and the still surface).
"""

import csv
import sys
import tomllib
from pathlib import Path

import numpy as np

from sphidem.run.case_plots import crossing_time
from sphidem.sph.vtk_output import read_pvd, read_vtp


def core_fill(points, centre, radius, surface, dp):
    """(fill, air above the sphere's top, closed) for the core above a sphere at ``centre``."""
    top = centre[2] + radius
    height = surface - top
    if height < dp:
        return float("nan"), 0.0, 0
    r_core = 0.5 * radius
    d2 = (points[:, 0] - centre[0]) ** 2 + (points[:, 1] - centre[1]) ** 2
    z = points[(d2 < r_core ** 2) & (points[:, 2] > top) & (points[:, 2] < surface), 2]
    n_slices = int(height // dp)
    full_slice = np.pi * r_core ** 2 * dp / dp ** 3
    counts, _ = np.histogram(z, bins=n_slices, range=(top, top + n_slices * dp))
    filled = np.nonzero(counts >= 0.5 * full_slice)[0]
    fill = len(z) / (full_slice * n_slices)
    if len(filled) == 0:
        return fill, height, 0
    return fill, filled[0] * dp, 1


def main(run_dir, out=None):
    run_dir = Path(run_dir)
    case = tomllib.loads((run_dir / "case.toml").read_text())
    dp = float(case["fluid"]["dp"])
    surface = max(float(b["max"][2]) for b in case["fluid"]["blocks"])
    radius = float(case["grains"][0]["radius"])
    g = np.genfromtxt(run_dir / "grains.csv", delimiter=",", names=True)
    depth = surface - g["z"]
    t0 = crossing_time(g["t"], depth)
    rows = []
    for t, path in read_pvd(run_dir / "fluid.pvd"):
        centre = [np.interp(t, g["t"], g[k]) for k in ("x", "y", "z")]
        points, _ = read_vtp(path)
        fill, air, closed = core_fill(points, centre, radius, surface, dp)
        rows.append({"t_s": f"{t:.4f}", "t_since_crossing_s": f"{t - t0:.4f}",
                     "depth_m": f"{surface - centre[2]:.5f}", "fill": f"{fill:.2f}",
                     "air_above_top_m": f"{air:.4f}", "closed": closed})
        print("  ".join(f"{k}={v}" for k, v in rows[-1].items()))
    if out:
        with open(out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return rows


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
