"""Surface nodes of a grain: points on φ = 0 with near-uniform spacing and an area weight.

1. Marching cubes on the body-frame grid gives a triangulated surface; its vertices lie on
   the zero of the trilinear interpolant along grid edges.
2. A greedy Poisson-disk pass keeps vertices at least ``spacing`` apart (fixed order, so the
   node set is deterministic; neighbours from a k-d tree).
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
def _greedy_independent(order, adj_start, adj):
    """Greedy maximal independent set of a neighbour graph, visiting vertices in ``order``."""
    n = order.shape[0]
    removed = np.zeros(n, dtype=np.bool_)
    kept = np.empty(n, dtype=np.int64)
    nkept = 0
    for t in range(n):
        p = order[t]
        if removed[p]:
            continue
        kept[nkept] = p
        nkept += 1
        for s in range(adj_start[p], adj_start[p + 1]):
            removed[adj[s]] = True
    return kept[:nkept]


def _poisson_disk(points, order, radius):
    """Indices of points kept greedily (in ``order``) at least ``radius`` apart."""
    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
    both = np.concatenate([pairs, pairs[:, ::-1]]) if len(pairs) else np.zeros((0, 2), np.int64)
    both = both[np.argsort(both[:, 0], kind="stable")]
    adj_start = np.searchsorted(both[:, 0], np.arange(len(points) + 1)).astype(np.int64)
    return _greedy_independent(order.astype(np.int64), adj_start, both[:, 1].astype(np.int64))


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
    if node_count is not None and node_count >= len(verts):
        radius = 0.0
    elif node_count is not None:
        total = areas.sum()
        lo, hi = 0.0, 4.0 * np.sqrt(total / max(node_count, 1))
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
