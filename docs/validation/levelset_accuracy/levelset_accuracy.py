"""Accuracy of image level sets against analytic shapes at several resolutions.

Writes levelset_accuracy.csv beside this script and prints the table of README.md. Run:

    .venv/bin/python docs/validation/levelset_accuracy/levelset_accuracy.py
"""

import csv
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[2] / "tests"))
from shape_helpers import rotation, voxelise  # noqa: E402

from sphidem.grains import from_mask  # noqa: E402


def cases(k):
    """(name, inside-function, half extent, volume, moments) with smallest half-size k voxels."""
    r = k
    v = 4 / 3 * np.pi * r**3
    yield "sphere", lambda p: np.linalg.norm(p, axis=-1) < r, r, v, np.full(3, 0.4 * v * r * r)
    size = np.array([2.0, 2.4, 3.0]) * k
    vb = np.prod(size)
    l2 = size**2
    yield ("box", lambda p: np.all(np.abs(p) < size / 2, axis=-1), size.max() / 2, vb,
           vb / 12 * np.array([l2[1] + l2[2], l2[0] + l2[2], l2[0] + l2[1]]))
    a = np.array([1.0, 1.4, 2.0]) * k
    rot = rotation([1.0, 2.0, 0.5], 0.7)
    ve = 4 / 3 * np.pi * np.prod(a)
    a2 = a**2
    yield ("rotated ellipsoid", lambda p: np.sum(((p @ rot) / a) ** 2, axis=-1) < 1, a.max(), ve,
           ve / 5 * np.array([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]]))


rows = []
for k in (5, 7, 10, 15, 20):
    for name, inside, half, v, moments in cases(k):
        mask, centre = voxelise(inside, half)
        g = from_mask(mask, 1.0, 1.0)
        dm = np.sort(g.principal_moments) / np.sort(moments) - 1
        rows.append(dict(shape=name, smallest_half_size_voxels=k, voxel_count_error=mask.sum() / v - 1,
                         volume_error=g.volume / v - 1, moment_error_max=float(np.abs(dm).max()),
                         com_error_voxels=float(np.linalg.norm(g.image_center_of_mass - centre)),
                         nodes=g.node_count))
with open(HERE / "levelset_accuracy.csv", "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print("| shape | smallest half-size (voxels) | voxel-count error | volume error | max moment error | COM error (voxels) | nodes |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['shape']} | {r['smallest_half_size_voxels']} | {r['voxel_count_error']:+.2%} | {r['volume_error']:+.2%} | "
          f"{r['moment_error_max']:.2%} | {r['com_error_voxels']:.3f} | {r['nodes']} |")
