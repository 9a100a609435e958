"""Voxelised analytic shapes (masks) for the level-set tests."""

import numpy as np


def rotation(axis, angle):
    """Rotation matrix about ``axis`` by ``angle`` (Rodrigues)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def voxelise(inside, half_extent, offset=(0.13, -0.21, 0.07)):
    """Mask of a shape given by ``inside(points_body)``, voxel size 1, centred off-grid.

    Returns (mask, centre) with the centre in image coordinates (voxel i centred at i + 0.5).
    """
    n = int(np.ceil(2 * half_extent)) + 6
    centre = np.full(3, n / 2.0) + np.asarray(offset)
    c = np.arange(n) + 0.5
    pts = np.stack(np.meshgrid(c, c, c, indexing="ij"), axis=-1) - centre
    return inside(pts), centre
