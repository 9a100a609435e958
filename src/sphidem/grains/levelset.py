"""Level set of a grain from a binary voxel image (DESIGN §3.2-3.4).

1. Signed Euclidean distance, positive inside, shifted half a voxel toward the interface:
   φ = EDT_in − ½ inside, φ = −(EDT_out − ½) outside (voxel centres next to the interface sit
   at ±½ voxel from it).
2. Gaussian smoothing of φ with σ voxels. Smoothing a distance field moves its zero level by
   ≈ (σ²/2)Δφ = −σ²(κ₁ + κ₂)/2 (a sphere of radius R shrinks by σ²/R, its volume by 3σ²/R²).
   With ``relevel=True`` (default) that first-order shift is undone,
   φ ← φ_s − (σ²/2)·Δφ_s, with Δ the 7-point Laplacian of the smoothed field.
3. Mass properties from a smoothed Heaviside H(φ/ε) (Osher & Fedkiw),
   H = ½(1 + φ/ε + sin(πφ/ε)/π) for |φ| < ε, over the voxel grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..precision import REAL

HEAVISIDE_EPS = 0.58
"""Half-width ε of the smoothed Heaviside, in voxels."""


def signed_distance(mask: np.ndarray) -> np.ndarray:
    """Signed EDT of a boolean mask in voxels, positive inside, with the half-voxel shift."""
    mask = np.asarray(mask, dtype=bool)
    inside = ndimage.distance_transform_edt(mask)
    outside = ndimage.distance_transform_edt(~mask)
    return np.where(mask, inside - 0.5, 0.5 - outside).astype(REAL)


def smooth(phi: np.ndarray, sigma: float, relevel: bool = True) -> np.ndarray:
    """Gaussian-smoothed φ (σ in voxels); ``relevel`` removes the first-order shrink."""
    if sigma <= 0:
        return phi.astype(REAL, copy=True)
    smoothed = ndimage.gaussian_filter(phi.astype(np.float64), sigma, mode="nearest")
    if relevel:
        laplacian = ndimage.laplace(smoothed, mode="nearest")
        smoothed = smoothed - 0.5 * sigma * sigma * laplacian
    return smoothed.astype(REAL)


def heaviside(phi: np.ndarray, eps: float = HEAVISIDE_EPS) -> np.ndarray:
    """Smoothed Heaviside H(φ/ε) ∈ [0, 1] (φ and ε in the same unit)."""
    x = np.clip(phi / eps, -1.0, 1.0)
    return 0.5 * (1.0 + x + np.sin(np.pi * x) / np.pi)


@dataclass
class MassProperties:
    """Volume, centre of mass and inertia of a grain in the image (or any grid) frame."""

    volume: float
    """m³"""
    mass: float
    """kg"""
    center_of_mass: np.ndarray
    """(3,) m, in the frame of the grid's coordinates"""
    inertia: np.ndarray
    """(3, 3) kg·m² about the centre of mass, axes of that frame"""
    principal_moments: np.ndarray
    """(3,) kg·m², ascending"""
    principal_axes: np.ndarray
    """(3, 3) columns = principal axes in that frame, right-handed"""


def refine_linear(phi: np.ndarray, refine: int) -> np.ndarray:
    """φ interpolated (trilinear, as the contacts evaluate it) at the centres of the ``refine``³
    sub-cells of every grid cell: shape (refine·(n − 1),) per axis. Sub-point m of an axis sits
    at index (m + ½)/refine."""
    out = np.asarray(phi, float)
    f = (np.arange(refine) + 0.5) / refine
    for a in range(3):
        lo = np.take(out, np.arange(out.shape[a] - 1), axis=a)
        hi = np.take(out, np.arange(1, out.shape[a]), axis=a)
        shape = [1] * out.ndim
        shape[a] = refine
        lo = np.expand_dims(lo, a + 1)
        hi = np.expand_dims(hi, a + 1)
        w = f.reshape([1] * (a + 1) + [refine] + [1] * (out.ndim - a - 1))
        mixed = lo * (1.0 - w) + hi * w
        new_shape = list(out.shape)
        new_shape[a] = (out.shape[a] - 1) * refine
        out = mixed.reshape(new_shape)
    return out


def mass_properties(phi_vox: np.ndarray, voxel_size: float, density: float,
                    origin=(0.0, 0.0, 0.0), eps: float = HEAVISIDE_EPS) -> MassProperties:
    """Mass properties of the region φ > 0 of a grid whose point (i, j, k) is at
    ``origin + (i, j, k)·voxel_size`` (φ in voxels, the grid point stands for its voxel).

    V = Σ H dV, x_c = Σ H x dV / V, I = ρ Σ H (|r|² 1 − r rᵀ) dV + ρ Σ H dV·(s²/6) 1,
    the last term being each voxel's own inertia about its centre (a cube of side s).
    """
    weight = heaviside(phi_vox, eps)
    dv = voxel_size**3
    volume = float(weight.sum() * dv)
    mass = density * volume
    axes = [origin[a] + voxel_size * np.arange(phi_vox.shape[a]) for a in range(3)]
    # first moments by summing over the other axes first (no full coordinate grids)
    w_x = weight.sum(axis=(1, 2))
    w_y = weight.sum(axis=(0, 2))
    w_z = weight.sum(axis=(0, 1))
    total = weight.sum()
    com = np.array([w_x @ axes[0], w_y @ axes[1], w_z @ axes[2]]) / total
    r = [axes[a] - com[a] for a in range(3)]
    second = np.empty((3, 3))
    second[0, 0] = w_x @ r[0] ** 2
    second[1, 1] = w_y @ r[1] ** 2
    second[2, 2] = w_z @ r[2] ** 2
    second[0, 1] = second[1, 0] = r[0] @ weight.sum(axis=2) @ r[1]
    second[0, 2] = second[2, 0] = r[0] @ weight.sum(axis=1) @ r[2]
    second[1, 2] = second[2, 1] = r[1] @ weight.sum(axis=0) @ r[2]
    second *= density * dv
    inertia = np.trace(second) * np.eye(3) - second + mass * voxel_size**2 / 6.0 * np.eye(3)
    moments, vectors = principal_frame(inertia)
    return MassProperties(volume, mass, com, inertia, moments, vectors)


def enclosed_volume(phi: np.ndarray, spacing: float, refine: int = 3) -> float:
    """Volume of the region trilinear φ > 0 (φ and ``spacing`` in one unit), sampled at the
    centres of ``refine``³ sub-cells per grid cell: the region the contacts and the coupling see.

    For the CT grains (≈ 15 voxels across) it is 0.5-2 % below the smoothed-Heaviside volume of
    :func:`mass_properties`, which follows the voxel count: the Gaussian smoothing rounds off
    small convex features that the relevelling does not fully restore.
    """
    fine = refine_linear(phi, refine)
    return float(np.count_nonzero(fine > 0.0) * (spacing / refine) ** 3)


def principal_frame(inertia: np.ndarray):
    """Ascending principal moments and a right-handed set of principal axes (columns).

    Each axis is signed so that its largest component is positive; the third is e1 × e2.
    """
    moments, vectors = np.linalg.eigh(0.5 * (inertia + inertia.T))
    for a in range(2):
        if vectors[np.argmax(np.abs(vectors[:, a])), a] < 0:
            vectors[:, a] *= -1
    vectors[:, 2] = np.cross(vectors[:, 0], vectors[:, 1])
    return moments, vectors


def resample_to_body(phi_vox: np.ndarray, voxel_size: float, grid_origin: np.ndarray,
                     com: np.ndarray, axes: np.ndarray, margin: int):
    """Resample φ (voxels, on the image grid) into the principal frame, in metres.

    Returns (phi_body, body_origin): a grid of spacing ``voxel_size`` covering the rotated
    region φ > −margin, plus ``margin`` voxels; point x_body maps to x = com + axes·x_body.
    """
    inside = np.argwhere(phi_vox > -margin)
    pts = grid_origin + inside * voxel_size
    body = (pts - com) @ axes
    lo = body.min(axis=0) - margin * voxel_size
    hi = body.max(axis=0) + margin * voxel_size
    shape = np.ceil((hi - lo) / voxel_size).astype(int) + 1
    grids = np.meshgrid(*[lo[a] + voxel_size * np.arange(shape[a]) for a in range(3)], indexing="ij")
    body_pts = np.stack([g.ravel() for g in grids], axis=1)
    image_pts = com + body_pts @ axes.T
    # cubic B-spline resampling: a second trilinear interpolation on top of the one the
    # contacts do would shrink convex parts (−1 % of the volume of a 15-voxel CT grain)
    index = ((image_pts - grid_origin) / voxel_size).T
    values = ndimage.map_coordinates(np.asarray(phi_vox, float), index, order=3, mode="nearest") * voxel_size
    return values.reshape(tuple(shape)).astype(REAL), lo.astype(REAL)


def pad_width(sigma: float, margin: int) -> int:
    """Background voxels to add around a mask so that smoothing and the margin fit."""
    return int(margin + math.ceil(3.0 * max(sigma, 0.0)) + 2)
