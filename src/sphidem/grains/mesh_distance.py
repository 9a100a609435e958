"""Signed distance from grid points to a closed triangle mesh (positive inside).

Inside/outside from the generalised winding number w(p) = Σ_faces Ω_f(p)/4π (solid angle of
each triangle, Van Oosterom & Strackee 1983): w ≈ 1 inside, 0 outside, robust to small mesh
defects. Exact unsigned distance (trimesh's closest point) in a band of a few cells around
the surface; farther away the Euclidean distance transform of the inside mask, which is all
that the mass properties and the contact margin need there.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from ..precision import JIT_PARALLEL


@numba.njit(**JIT_PARALLEL)
def winding_number(points, v0, v1, v2):
    """Generalised winding number of each point (n, 3) for triangles (m, 3) ×3."""
    n = points.shape[0]
    out = np.empty(n)
    for p in numba.prange(n):
        total = 0.0
        for f in range(v0.shape[0]):
            ax = v0[f, 0] - points[p, 0]
            ay = v0[f, 1] - points[p, 1]
            az = v0[f, 2] - points[p, 2]
            bx = v1[f, 0] - points[p, 0]
            by = v1[f, 1] - points[p, 1]
            bz = v1[f, 2] - points[p, 2]
            cx = v2[f, 0] - points[p, 0]
            cy = v2[f, 1] - points[p, 1]
            cz = v2[f, 2] - points[p, 2]
            la = math.sqrt(ax * ax + ay * ay + az * az)
            lb = math.sqrt(bx * bx + by * by + bz * bz)
            lc = math.sqrt(cx * cx + cy * cy + cz * cz)
            det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
            den = (la * lb * lc + (ax * bx + ay * by + az * bz) * lc
                   + (bx * cx + by * cy + bz * cz) * la + (cx * ax + cy * ay + cz * az) * lb)
            total += 2.0 * math.atan2(det, den)
        out[p] = total / (4.0 * math.pi)
    return out


def signed_distance_grid(tm, axes, band_cells: float = 3.0) -> np.ndarray:
    """φ (m) on the grid ``axes`` = (xs, ys, zs) for the closed trimesh ``tm``, > 0 inside."""
    import trimesh

    shape = tuple(len(a) for a in axes)
    spacing = float(axes[0][1] - axes[0][0])
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    tri = np.asarray(tm.triangles, dtype=np.float64)
    w = winding_number(pts, np.ascontiguousarray(tri[:, 0]), np.ascontiguousarray(tri[:, 1]),
                       np.ascontiguousarray(tri[:, 2]))
    inside = (w > 0.5).reshape(shape)
    # grid-based estimate everywhere, exact distance in the band
    phi = np.where(inside, ndimage.distance_transform_edt(inside) - 0.5,
                   0.5 - ndimage.distance_transform_edt(~inside)) * spacing
    band = np.abs(phi.ravel()) < band_cells * spacing
    _, dist, _ = trimesh.proximity.closest_point(tm, pts[band])
    flat = phi.ravel()
    flat[band] = np.where(inside.ravel()[band], dist, -dist)
    return flat.reshape(shape)
