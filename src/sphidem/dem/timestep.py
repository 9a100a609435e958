"""Stable DEM time step: Δt = safety·√(m_min/k_eff) (DESIGN §4).

k_eff counts the nodes that can touch at once: for each shape, the nodes within a slab of
depth 5 % of its equivalent radius below its extreme point along ±x, ±y, ±z of the body
frame (a box lying flat: its whole face; a sphere: a small cap), summed stiffness of the
largest such set. With the default safety 0.1 a contact oscillation lasts ~60 steps.
"""

from __future__ import annotations

import numpy as np

from .model import DemModel


def touching_stiffness(shape, kn: float, per_area: bool, depth_fraction: float = 0.05) -> float:
    """Largest summed node stiffness of a slab of nodes near one of the six extremes."""
    depth = depth_fraction * shape.equivalent_radius
    k = shape.node_area * kn if per_area else np.full(shape.node_count, kn)
    best = 0.0
    for a in range(3):
        for sign in (1.0, -1.0):
            c = sign * shape.nodes[:, a]
            best = max(best, float(k[c > c.max() - depth].sum()))
    return best


def stable_dt(model: DemModel) -> float:
    """The estimate Δt = dt_safety·√(m_min / k_eff) over all grains."""
    p = model.params
    dts = []
    for s_index, shape in enumerate(model.shapes):
        grains = np.nonzero(model.grain_shape == s_index)[0]
        if grains.size == 0:
            continue
        k_eff = touching_stiffness(shape, max(p.kn, p.kt), p.per_area)
        m = float(model.grain_mass[grains].min())
        dts.append(p.dt_safety * np.sqrt(m / k_eff))
    return float(min(dts))
