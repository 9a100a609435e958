"""Static DEM data (the Model): grain shapes packed into flat arrays, walls, parameters."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..grains.grain_shape import GrainShape
from ..precision import INDEX, REAL

DAMPING_MODES = ("none", "local", "viscous")


@dataclass
class DemParameters:
    """Contact and integration parameters (SI)."""

    kn: float = 3.0e4
    """N/m per node (N/m³ per unit node area with ``per_area``): normal stiffness"""
    kt: float = 2.7e4
    """N/m per node (N/m³ with ``per_area``): tangential stiffness"""
    friction: float = 0.4
    """Coulomb coefficient μ (grain–grain)"""
    wall_friction: float | None = None
    """μ for grain–wall contacts (default: ``friction``)"""
    restitution: float = 0.6
    """normal restitution coefficient e of a whole contact"""
    per_area: bool = False
    """scale each node's stiffness by its area weight"""
    gravity: tuple = (0.0, 0.0, -9.81)
    """m/s²"""
    damping: str = "none"
    """numerical damping for settling: 'none', 'local' (Cundall) or 'viscous' (global)"""
    damping_coefficient: float = 0.0
    """Cundall α (dimensionless) or viscous c (1/s)"""
    dt: float | None = None
    """s: time step; None = the stable estimate (see :mod:`sphidem.dem.timestep`)"""
    dt_safety: float = 0.1
    """Δt = dt_safety·√(m_min/k_eff)"""


@dataclass
class DemModel:
    """Shapes (flat arrays), grain → shape map, per-grain mass and inertia, walls."""

    shapes: list
    """list[GrainShape]: the distinct shapes"""
    grain_shape: np.ndarray
    """(G,) index of each grain's shape"""
    grain_mass: np.ndarray
    """(G,) kg"""
    grain_inertia: np.ndarray
    """(G, 3) kg·m², principal moments along the body axes"""
    grain_radius: np.ndarray
    """(G,) m, bounding radius"""
    grain_fixed: np.ndarray
    """(G,) bool: grains that do not move"""
    grain_node_start: np.ndarray
    """(G + 1,) first global node index of each grain"""
    params: DemParameters
    wall_point: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), REAL))
    """(W, 3) m: a point on each wall plane"""
    wall_normal: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), REAL))
    """(W, 3): unit normal of each wall, pointing into the domain"""
    # packed shape data
    phi_flat: np.ndarray = None
    phi_start: np.ndarray = None
    phi_dims: np.ndarray = None
    phi_origin: np.ndarray = None
    phi_inv_h: np.ndarray = None
    node_start: np.ndarray = None
    """(S + 1,) first node of each shape in ``nodes``"""
    nodes: np.ndarray = None
    """(N_shape_nodes, 3) body-frame nodes of all shapes"""
    node_area: np.ndarray = None

    @property
    def n_grains(self) -> int:
        return int(self.grain_shape.shape[0])

    @property
    def n_nodes(self) -> int:
        return int(self.grain_node_start[-1])


def build_model(shapes: list[GrainShape], grain_shape, params: DemParameters,
                walls: tuple | None = None, grain_mass=None, grain_inertia=None, fixed=None) -> DemModel:
    """Pack ``shapes`` and the grain list into a :class:`DemModel`.

    ``grain_mass``/``grain_inertia`` default to each shape's; ``walls`` = (points, normals).
    """
    grain_shape = np.asarray(grain_shape, dtype=INDEX)
    phi_sizes = [s.phi.size for s in shapes]
    phi_start = np.concatenate([[0], np.cumsum(phi_sizes)]).astype(INDEX)
    node_counts = np.array([s.node_count for s in shapes], dtype=INDEX)
    node_start = np.concatenate([[0], np.cumsum(node_counts)]).astype(INDEX)
    mass = np.array([shapes[s].mass for s in grain_shape], REAL) if grain_mass is None else np.asarray(grain_mass, REAL)
    inertia = (np.array([shapes[s].principal_moments for s in grain_shape], REAL).reshape(-1, 3)
               if grain_inertia is None else np.asarray(grain_inertia, REAL).reshape(-1, 3))
    per_grain_nodes = node_counts[grain_shape]
    model = DemModel(
        shapes=list(shapes),
        grain_shape=grain_shape,
        grain_mass=mass,
        grain_inertia=inertia,
        grain_radius=np.array([shapes[s].bounding_radius for s in grain_shape], REAL),
        grain_fixed=np.zeros(len(grain_shape), bool) if fixed is None else np.asarray(fixed, bool),
        grain_node_start=np.concatenate([[0], np.cumsum(per_grain_nodes)]).astype(INDEX),
        params=params,
        phi_flat=np.concatenate([s.phi.ravel() for s in shapes]).astype(REAL),
        phi_start=phi_start,
        phi_dims=np.array([s.phi.shape for s in shapes], dtype=INDEX).reshape(-1, 3),
        phi_origin=np.array([s.phi_origin for s in shapes], REAL).reshape(-1, 3),
        phi_inv_h=np.array([1.0 / s.phi_spacing for s in shapes], REAL),
        node_start=node_start,
        nodes=np.concatenate([s.nodes for s in shapes]).astype(REAL),
        node_area=np.concatenate([s.node_area for s in shapes]).astype(REAL),
    )
    if walls is not None:
        pts, nrm = walls
        nrm = np.asarray(nrm, REAL).reshape(-1, 3)
        model.wall_point = np.asarray(pts, REAL).reshape(-1, 3)
        model.wall_normal = nrm / np.linalg.norm(nrm, axis=1)[:, None]
    return model


def box_walls(size, origin=(0.0, 0.0, 0.0), open_top: bool = False):
    """The six planes of a tank box from ``origin`` to ``origin + size``, normals inward."""
    o = np.asarray(origin, float)
    hi = o + np.asarray(size, float)
    pts, nrm = [], []
    for a in range(3):
        for side, p in ((1.0, o), (-1.0, hi)):
            if open_top and a == 2 and side < 0:
                continue
            n = np.zeros(3)
            n[a] = side
            pts.append(p.copy())
            nrm.append(n)
    return np.array(pts), np.array(nrm)
