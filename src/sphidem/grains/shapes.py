"""Analytic grains (sphere, box, ellipsoid) from their exact signed distance, and mesh grains.

Analytic shapes are built directly in their principal frame (centre at the origin, axes along
x, y, z) with exact volume and inertia; only the level-set grid is discrete. Spheres carry
Fibonacci-lattice nodes and boxes a lattice of nodes on each face (exactly on the surface, with
exact areas, so that a box lying flat touches with a constant node count); ellipsoids get
sampled nodes like images. Meshes (STL/OBJ) go through the grid pipeline: exact signed distance to the
triangles on a grid, then mass properties and principal frame as for an image.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..precision import REAL
from .grain_shape import DEFAULT_MARGIN, GrainShape, _finish, from_distance_grid
from .levelset import MassProperties
from .mesh_distance import signed_distance_grid

DEFAULT_RESOLUTION = 12
"""Grid cells per smallest half-size (radius, half side, smallest semi-axis)."""


def sphere_distance(points: np.ndarray, radius: float) -> np.ndarray:
    """φ = R − |x| (positive inside)."""
    return radius - np.linalg.norm(points, axis=-1)


def box_distance(points: np.ndarray, size) -> np.ndarray:
    """Exact signed distance to an axis-aligned box of side lengths ``size``, positive inside."""
    half = 0.5 * np.asarray(size, dtype=float)
    q = np.abs(points) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return -(outside + inside)


def ellipsoid_distance(points: np.ndarray, semi_axes, iterations: int = 80) -> np.ndarray:
    """Exact signed distance to the ellipsoid Σ(x_i/a_i)² = 1, positive inside.

    The closest surface point is q_i = a_i² x_i/(t + a_i²), with t the root of
    f(t) = Σ (a_i x_i/(t + a_i²))² − 1 on (−a_min², ∞), found by bisection (f decreases).
    Where no root exists (inside points on the medial disc) the closest point lies on the
    boundary of that disc; those points are deep inside and get the bound a_min·(1 − ρ).
    """
    a = np.asarray(semi_axes, dtype=float)
    p = np.asarray(points, dtype=float)
    a2 = a * a
    lo = np.full(p.shape[:-1], -a2.min() * (1.0 - 1e-12))
    hi = np.full(p.shape[:-1], np.linalg.norm(p, axis=-1) * a.max() + 1e-30)

    def f(t):
        return np.sum((a * p / (t[..., None] + a2)) ** 2, axis=-1) - 1.0

    has_root = f(lo) > 0
    imin = int(np.argmin(a))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        up = f(mid) > 0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    t = 0.5 * (lo + hi)
    q = a2 * p / (t[..., None] + a2)
    dist = np.linalg.norm(p - q, axis=-1)
    rho = np.sqrt(np.sum((p / a) ** 2, axis=-1))
    # no root (p on the plane of the smallest axis, inside the "medial" ellipse): t = −a_min²,
    # q_i = a_i² p_i/(a_i² − a_min²) for the other axes, q_min from the surface equation
    other = [k for k in range(3) if k != imin]
    qd = np.zeros_like(p)
    for k in other:
        qd[..., k] = a2[k] * p[..., k] / (a2[k] - a2[imin] + 1e-300)
    rest = 1.0 - sum((qd[..., k] / a[k]) ** 2 for k in other)
    qd[..., imin] = a[imin] * np.sqrt(np.maximum(rest, 0.0))
    dist_degenerate = np.linalg.norm(p - qd, axis=-1)
    dist = np.where(has_root | (rho >= 1.0), dist, dist_degenerate)
    return np.where(rho < 1.0, dist, -dist)


def _grid(half_extent: np.ndarray, spacing: float, margin: int):
    n = np.ceil(half_extent / spacing).astype(int) + margin + 1
    axes = [spacing * np.arange(-n[a], n[a] + 1) for a in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return pts, np.array([axes[a][0] for a in range(3)], dtype=REAL)


def _analytic(name, density, phi_fn, half_extent, smallest, volume, moments, resolution,
              node_spacing, node_count, node_fn=None, margin=DEFAULT_MARGIN) -> GrainShape:
    spacing = smallest / resolution
    pts, origin = _grid(np.asarray(half_extent, dtype=float), spacing, margin)
    phi = phi_fn(pts).astype(REAL)
    mass = density * volume
    props = MassProperties(volume, mass, np.zeros(3), np.diag(moments) * density, np.asarray(moments) * density, np.eye(3))
    node_set = None
    if node_fn is not None:
        node_set = node_fn(spacing if node_spacing is None else node_spacing, node_count)
    return _finish(name, density, props, phi, origin, spacing, node_spacing, node_count, node_set)


def sphere_nodes(radius: float, spacing: float, count: int | None = None):
    """Fibonacci-lattice nodes on a sphere: near-uniform, each with area 4πR²/n."""
    area = 4.0 * np.pi * radius**2
    n = int(count) if count else max(12, int(round(area / spacing**2)))
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    lon = np.pi * (1.0 + 5.0**0.5) * k
    r = np.sqrt(1.0 - z * z)
    unit = np.stack([r * np.cos(lon), r * np.sin(lon), z], axis=1)
    return unit * radius, np.full(n, area / n), unit


def box_nodes(size, spacing: float, count: int | None = None):
    """Nodes at the cell centres of a lattice on each face of a box, area = cell area.

    With ``count``, the lattice spacing is chosen so that the total is about ``count``.
    """
    size = np.asarray(size, dtype=float)
    if count:
        spacing = np.sqrt(2.0 * (size[0] * size[1] + size[0] * size[2] + size[1] * size[2]) / count)
    pts, areas, normals = [], [], []
    half = 0.5 * size
    for axis in range(3):
        u, v = [k for k in range(3) if k != axis]
        nu = max(1, int(round(size[u] / spacing)))
        nv = max(1, int(round(size[v] / spacing)))
        cu = -half[u] + (np.arange(nu) + 0.5) * size[u] / nu
        cv = -half[v] + (np.arange(nv) + 0.5) * size[v] / nv
        gu, gv = np.meshgrid(cu, cv, indexing="ij")
        for sign in (-1.0, 1.0):
            p = np.zeros((nu * nv, 3))
            p[:, u] = gu.ravel()
            p[:, v] = gv.ravel()
            p[:, axis] = sign * half[axis]
            nrm = np.zeros_like(p)
            nrm[:, axis] = sign
            pts.append(p)
            normals.append(nrm)
            areas.append(np.full(nu * nv, size[u] * size[v] / (nu * nv)))
    return np.concatenate(pts), np.concatenate(areas), np.concatenate(normals)


def sphere(radius: float, density: float = 1000.0, resolution: int = DEFAULT_RESOLUTION,
           node_spacing: float | None = None, node_count: int | None = None) -> GrainShape:
    """A sphere of radius R (m): V = 4/3 πR³, I = 2/5 mR²."""
    _positive("sphere", "radius", radius)
    v = 4.0 / 3.0 * np.pi * radius**3
    moments = np.full(3, 0.4 * v * radius**2)
    return _analytic("sphere", density, lambda p: sphere_distance(p, radius), np.full(3, radius), radius,
                     v, moments, resolution, node_spacing, node_count,
                     lambda s, n: sphere_nodes(radius, s, n))


def box(size, density: float = 1000.0, resolution: int = DEFAULT_RESOLUTION,
        node_spacing: float | None = None, node_count: int | None = None) -> GrainShape:
    """A box of side lengths (lx, ly, lz) (m): V = lx ly lz, I_x = m(ly² + lz²)/12, ..."""
    size = np.asarray(size, dtype=float)
    if size.shape != (3,):
        raise InputError("box", f"size must be three lengths, got {size.tolist()}", field="size")
    for s in size:
        _positive("box", "size", s)
    v = float(np.prod(size))
    l2 = size**2
    moments = v / 12.0 * np.array([l2[1] + l2[2], l2[0] + l2[2], l2[0] + l2[1]])
    return _analytic("box", density, lambda p: box_distance(p, size), 0.5 * size, 0.5 * size.min(),
                     v, moments, resolution, node_spacing, node_count,
                     lambda s, n: box_nodes(size, s, n))


def ellipsoid(semi_axes, density: float = 1000.0, resolution: int = DEFAULT_RESOLUTION,
              node_spacing: float | None = None, node_count: int | None = None) -> GrainShape:
    """An ellipsoid of semi-axes (a, b, c) (m): V = 4/3 πabc, I_x = m(b² + c²)/5, ..."""
    a = np.asarray(semi_axes, dtype=float)
    if a.shape != (3,):
        raise InputError("ellipsoid", f"semi_axes must be three lengths, got {a.tolist()}", field="semi_axes")
    for s in a:
        _positive("ellipsoid", "semi_axes", s)
    v = 4.0 / 3.0 * np.pi * float(np.prod(a))
    a2 = a**2
    moments = v / 5.0 * np.array([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]])
    return _analytic("ellipsoid", density, lambda p: ellipsoid_distance(p, a), a, a.min(),
                     v, moments, resolution, node_spacing, node_count)


def mesh(path: str | Path, density: float = 1000.0, scale: float = 1.0, resolution: int = DEFAULT_RESOLUTION,
         node_spacing: float | None = None, node_count: int | None = None) -> GrainShape:
    """A grain from a closed triangle mesh (STL/OBJ); ``scale`` converts its units to metres.

    ``resolution``: grid cells across the mesh's smallest bounding-box half-extent.
    """
    import trimesh

    path = Path(path)
    if not path.exists():
        raise InputError(path, "file not found")
    try:
        tm = trimesh.load(path, force="mesh")
    except Exception as exc:
        raise InputError(path, f"unreadable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(tm, trimesh.Trimesh) or len(tm.faces) == 0:
        raise InputError(path, "no triangles found")
    if not tm.is_watertight:
        raise InputError(path, "mesh is not closed (watertight): a grain needs an inside")
    tm.apply_scale(scale)
    lo, hi = tm.bounds
    spacing = 0.5 * float((hi - lo).min()) / resolution
    margin = DEFAULT_MARGIN + 1
    axes = [np.arange(lo[a] - margin * spacing, hi[a] + (margin + 1) * spacing, spacing) for a in range(3)]
    phi = signed_distance_grid(tm, axes)
    origin = np.array([axes[a][0] for a in range(3)])
    return from_distance_grid(phi, spacing, origin, density, path.stem, node_spacing, node_count)


def _positive(source, name, value):
    if not np.isfinite(value) or value <= 0:
        raise InputError(source, f"must be a positive length in metres, got {value}", field=name)
