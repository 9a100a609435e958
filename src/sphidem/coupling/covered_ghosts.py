"""mDBC ghost nodes that fall inside another solid, and where such particles interpolate.

An mDBC boundary particle b takes its density from the fluid at its ghost node r_g, the mirror
of r_b across its own surface (English et al. 2022). Where two solids touch, the ghost of one
lies inside the other: a floor particle under a grain resting on the floor mirrors into the
grain, a grain particle at the bottom face mirrors into the floor, and so do the particles at
grain–grain contacts. There is no fluid at such a ghost, so the particle gets ρ0 or counts as
dry (:mod:`sphidem.sph.boundary`) and offers no pressure to the fluid squeezed into the gap,
which is then pushed through the solid (measured in the dam-break-grains runs,
``docs/coupling.md``).

With ``sph.ghost_in_solid = "particle"`` a covered particle interpolates at its own position
instead, r_g := r_b (the DBC-like choice: the density of the fluid around the particle, still
clamped at ρ ≥ ρ0 and tested for wetness). "mirror" (the default) keeps English et al.'s ghost.

A ghost r_g is covered when φ_k(R_kᵀ(r_g − x_k)) > 0 for a grain k other than the particle's
own (level set positive inside), or, for a grain's particle, when r_g lies behind a tank wall
(outside [0, size] on an axis; not above an open top).
"""

from __future__ import annotations

import numpy as np


def covered_ghosts(ghost, body, grain_x, rot, shapes, grain_shape, radius, tank_size=None,
                   open_top=True) -> np.ndarray:
    """Mask (M,) of the boundary particles whose ghost node lies inside another solid.

    ghost (M, 3) m world ghost nodes; body (M,) owner grain (−1: tank wall); grain_x (G, 3)
    centres; rot (G, 3, 3) body → world; shapes/grain_shape the grains' level sets; radius (G,)
    bounding radii; tank_size (3,) m or None (then the tank walls cover nothing).
    """
    covered = np.zeros(ghost.shape[0], bool)
    if grain_x.shape[0]:
        lo = (grain_x - radius[:, None]).min(axis=0)
        hi = (grain_x + radius[:, None]).max(axis=0)
        near = np.nonzero(np.all((ghost >= lo) & (ghost <= hi), axis=1))[0]
        gnear, bnear = ghost[near], body[near]
        for k in range(grain_x.shape[0]):
            d = gnear - grain_x[k]
            sel = (np.einsum("ij,ij->i", d, d) < radius[k] ** 2) & (bnear != k)
            if not sel.any():
                continue
            phi, _ = shapes[grain_shape[k]].phi_grad(np.ascontiguousarray(d[sel] @ rot[k]))
            covered[near[sel][phi > 0.0]] = True
    if tank_size is not None:
        own = body >= 0
        size = np.asarray(tank_size, float)
        out = np.any(ghost < 0.0, axis=1) | np.any(ghost[:, :2] > size[:2], axis=1)
        if not open_top:
            out |= ghost[:, 2] > size[2]
        covered |= own & out
    return covered


__all__ = ["covered_ghosts"]
