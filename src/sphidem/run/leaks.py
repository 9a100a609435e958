"""Where the water is that should not be: fluid inside grains, behind tank walls, and excluded.

A diagnostic (``output.leaks = true``) written to ``leaks.csv`` at every table time:

- ``inside_grain``: fluid particles whose centre lies inside a grain, φ_g(R_gᵀ(x − x_g)) > 0 in
  the grain's own level set (the exact inside test of the iDEM shape), and ``max_depth_grain``,
  the largest φ among them (m);
- ``behind_wall``: fluid particles whose centre lies beyond a tank wall's surface (x < 0 or
  x > L on an axis; with an open top, not above the walls' top), ``max_depth_wall`` the
  deepest (m);
- ``excluded_top`` / ``excluded_wall`` / ``excluded_density``: particles removed so far by the
  run's guard (:func:`sphidem.run.guards.check_fluid`): above the walls' top (left through the
  open top), more than dp/2 behind a wall or out of the domain elsewhere, or out of the density
  range; ``droplets_reset``: particles found alone under the density limit and returned to ρ0
  instead (``run.lone_droplets = "rho0"``), not excluded.

- ``corrected_*``: the impermeability corrections made so far (:mod:`sphidem.sph.impermeability`):
  particle-steps put back out of the tank walls and the grains, the volume m/ρ of those
  particles (m³), the impulse Σ m|Δv| (N·s), the deepest (m); and the particles moved along a
  slab lens to its rim (``corrected_lens_moves``, the distance in all and the longest, m).

Mass is carried by fixed particles, so ``fluid + excluded_*`` is the initial count.
"""

import numpy as np

from ..dem.rigid_motion import rotation_matrices
from ..sph.impermeability import COUNTERS

COLUMNS = ("t", "step", "fluid", "inside_grain", "max_depth_grain", "behind_wall", "max_depth_wall",
           "excluded_top", "excluded_wall", "excluded_density", "droplets_reset") + tuple(f"corrected_{k}" for k in COUNTERS)


def inside_grains(x, model, state):
    """(mask (N,) of points inside some grain, φ (N,) of the deepest grain, 0 outside all) for
    points ``x`` (N, 3) m and the grains of ``model`` at ``state``."""
    x = np.asarray(x, float)
    inside = np.zeros(len(x), bool)
    depth = np.zeros(len(x))
    if model is None or model.n_grains == 0 or len(x) == 0:
        return inside, depth
    rot = rotation_matrices(state.q)
    for g in range(model.n_grains):
        shape = model.shapes[model.grain_shape[g]]
        near = np.nonzero(np.einsum("ij,ij->i", x - state.x[g], x - state.x[g])
                          < shape.bounding_radius ** 2)[0]
        if near.size == 0:
            continue
        phi, _ = shape.phi_grad((x[near] - state.x[g]) @ rot[g])
        hit = phi > 0.0
        inside[near[hit]] = True
        depth[near] = np.maximum(depth[near], np.where(hit, phi, 0.0))
    return inside, depth


def behind_walls(x, size, open_top):
    """(mask (N,), depth (N,) m) of points beyond a wall surface of the box [0, size] (the top
    plane only if it is closed; with an open top, points above it are behind no wall)."""
    x = np.asarray(x, float)
    size = np.asarray(size, float)
    over = np.maximum(-x, x - size)
    if open_top:
        over[:, 2] = -x[:, 2]
        # above the walls' top a point has left through the open top, as the run's guard counts it
        over[x[:, 2] > size[2], :2] = 0.0
    depth = np.maximum(over.max(axis=1), 0.0) if len(x) else np.zeros(0)
    return depth > 0.0, depth


def leak_row(t, step, fluid, model, state, size, open_top):
    """One row of ``leaks.csv`` (see :data:`COLUMNS`)."""
    x = fluid.state.fluid_x
    ins, dg = inside_grains(x, model, state)
    beh, dw = behind_walls(x, size, open_top)
    ex = fluid.state.excluded_by
    return [t, step, fluid.n_fluid, int(ins.sum()), float(dg.max(initial=0.0)), int(beh.sum()),
            float(dw.max(initial=0.0)), ex["top"], ex["wall"], ex["density"], fluid.state.droplets] + [fluid.state.penetration[k] for k in COUNTERS]
