"""Surface nodes of a grain: points on φ = 0 with near-uniform spacing and an area weight.

1. Marching cubes on the body-frame grid gives a triangulated surface; its vertices lie on
   the zero of the trilinear interpolant along grid edges.
2. A greedy Poisson-disk pass keeps vertices at least ``spacing`` apart (fixed order, so the
   node set is deterministic).
3. Each vertex carries a third of the area of its triangles; that area goes to the nearest
   kept node, so node areas sum to the triangulated surface area.
4. Newton projection onto φ = 0: x ← x − φ∇φ/|∇φ|² (a few iterations).
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.spatial import cKDTree

from ..precision import JIT, REAL
from . import levelset_kernels as lk


def triangulate(phi: np.ndarray, origin: np.ndarray, spacing: float):
    """Marching-cubes surface φ = 0: vertices (n, 3) in the body frame and faces (m, 3)."""
    from skimage.measure import marching_cubes

    verts, faces, _, _ = marching_cubes(np.asarray(phi, dtype=np.float64), level=0.0,
                                        spacing=(spacing,) * 3)
    return verts + origin, faces


def vertex_areas(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """A third of the area of each triangle to each of its vertices."""
    tri = verts[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    out = np.zeros(len(verts))
    for c in range(3):
        np.add.at(out, faces[:, c], area / 3.0)
    return out


@numba.njit(**JIT)
def _poisson_disk(points, order, radius):
    """Indices of points kept greedily (in ``order``) at least ``radius`` apart (cell grid)."""
    n = points.shape[0]
    lo = np.empty(3)
    for a in range(3):
        lo[a] = points[:, a].min()
    cell = radius
    dims = np.empty(3, dtype=np.int64)
    for a in range(3):
        dims[a] = int((points[:, a].max() - lo[a]) / cell) + 1
    # each cell holds at most a few kept points (radius = cell size); store up to 8
    slots = 8
    grid = -np.ones((dims[0], dims[1], dims[2], slots), dtype=np.int64)
    kept = np.empty(n, dtype=np.int64)
    nkept = 0
    r2 = radius * radius
    for t in range(n):
        p = order[t]
        ci = int((points[p, 0] - lo[0]) / cell)
        cj = int((points[p, 1] - lo[1]) / cell)
        ck = int((points[p, 2] - lo[2]) / cell)
        ok = True
        for a in range(max(ci - 1, 0), min(ci + 2, dims[0])):
            for b in range(max(cj - 1, 0), min(cj + 2, dims[1])):
                for c in range(max(ck - 1, 0), min(ck + 2, dims[2])):
                    for s in range(slots):
                        q = grid[a, b, c, s]
                        if q < 0:
                            break
                        d0 = points[p, 0] - points[q, 0]
                        d1 = points[p, 1] - points[q, 1]
                        d2 = points[p, 2] - points[q, 2]
                        if d0 * d0 + d1 * d1 + d2 * d2 < r2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            for s in range(slots):
                if grid[ci, cj, ck, s] < 0:
                    grid[ci, cj, ck, s] = p
                    break
            kept[nkept] = p
            nkept += 1
    return kept[:nkept]


def project(phi: np.ndarray, origin: np.ndarray, spacing: float, points: np.ndarray,
            iterations: int = 8) -> np.ndarray:
    """Newton projection of points onto φ = 0: x ← x − φ∇φ/|∇φ|²."""
    x = np.array(points, dtype=REAL)
    for _ in range(iterations):
        value, grad = lk.evaluate(phi, origin, spacing, x)
        g2 = np.maximum(np.einsum("ij,ij->i", grad, grad), 1e-30)
        x -= (value / g2)[:, None] * grad
    return x


def surface_nodes(phi: np.ndarray, origin: np.ndarray, spacing: float,
                  node_spacing: float | None = None, node_count: int | None = None, seed: int = 0):
    """Nodes (n, 3), area weights (n,) and outward unit normals (n, 3), body frame.

    ``node_spacing`` (m) sets the minimum distance between nodes; ``node_count`` instead asks
    for about that many nodes (the spacing is found by bisection). Default: one voxel.
    Returns also the total triangulated area (m²) and the triangulation (verts, faces).
    """
    verts, faces = triangulate(phi, origin, spacing)
    areas = vertex_areas(verts, faces)
    order = np.random.default_rng(seed).permutation(len(verts))
    if node_count is not None:
        total = areas.sum()
        lo, hi = 0.05 * spacing, 4.0 * np.sqrt(total / max(node_count, 1))
        radius, best = hi, None
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            n = len(_poisson_disk(verts, order, mid))
            if best is None or abs(n - node_count) < best:
                radius, best = mid, abs(n - node_count)
            if best <= max(1, node_count // 100):
                break
            if n > node_count:
                lo = mid
            else:
                hi = mid
    else:
        radius = spacing if node_spacing is None else float(node_spacing)
    kept = np.sort(_poisson_disk(verts, order, radius))
    nodes = verts[kept]
    owner = cKDTree(nodes).query(verts)[1]
    node_area = np.bincount(owner, weights=areas, minlength=len(nodes))
    nodes = project(phi, origin, spacing, nodes)
    _, grad = lk.evaluate(phi, origin, spacing, nodes)
    normals = -grad / np.maximum(np.linalg.norm(grad, axis=1), 1e-30)[:, None]
    return nodes, node_area.astype(REAL), normals.astype(REAL), float(areas.sum()), (verts, faces)
