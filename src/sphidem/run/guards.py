"""Stability guards: stop a run that has gone wrong, naming the step, time, quantity and grains."""

from __future__ import annotations

import numpy as np

OVERLAP_LIMIT = 0.5
"""largest node overlap accepted during a run, as a fraction of the smallest equivalent radius"""


class UnstableRun(Exception):
    """The run cannot go on; the message says why, where and who."""


def _ids(mask) -> str:
    idx = np.nonzero(mask)[0]
    shown = ", ".join(str(i) for i in idx[:10])
    return shown + (f" and {idx.size - 10} more" if idx.size > 10 else "")


def check_state(state, solver, case) -> None:
    """Raise :class:`UnstableRun` on NaN/inf, grains escaping the tank, runaway overlaps."""
    where = f"step {state.step}, t = {state.t:.6g} s"
    bad = ~(np.isfinite(state.x).all(axis=1) & np.isfinite(state.v).all(axis=1) & np.isfinite(state.L).all(axis=1))
    if bad.any():
        raise UnstableRun(f"{where}: non-finite position or velocity of grains {_ids(bad)}")
    size = np.asarray(case.domain.size)
    model = solver.model
    r = model.grain_radius
    top = np.inf if case.domain.open_top else size[2] + r
    outside = (np.any(state.x < -r[:, None], axis=1) | np.any(state.x[:, :2] > size[:2] + r[:, None], axis=1)
               | (state.x[:, 2] > top))
    if outside.any():
        raise UnstableRun(f"{where}: grains {_ids(outside)} left the tank [0, {size.tolist()}] m")
    rmin = min(s.equivalent_radius for s in model.shapes)
    if solver.report.max_overlap > OVERLAP_LIMIT * rmin:
        raise UnstableRun(f"{where}: a node overlap of {solver.report.max_overlap:.3g} m exceeds "
                          f"{OVERLAP_LIMIT:g} of the smallest equivalent radius ({rmin:.3g} m): the time step "
                          "is too large or the stiffness too low for these speeds")


def through_walls(x, size, open_top: bool, dp: float) -> np.ndarray:
    """Mask of the points that passed through a tank wall: more than dp/2 behind a wall's
    surface (the walls are the planes 0 and ``size`` of each axis), i.e. beyond the first
    layer of wall particles, where a fluid particle has no physical place."""
    tol = 0.5 * dp
    size = np.asarray(size, float)
    out = np.any(x < -tol, axis=1) | np.any(x[:, :2] > size[:2] + tol, axis=1)
    if not open_top:
        out |= x[:, 2] > size[2] + tol
    return out


def check_fluid(fluid, case) -> np.ndarray:
    """Exclude fluid particles that left the domain, passed through a tank wall
    (:func:`through_walls`) or whose density left ``run.rho_out``·ρ0 (DualSPHysics' RhopOut:
    700-1300 kg/m³ for water), as DualSPHysics does with its domain and density limits; stop
    the run when more than ``run.max_fluid_out_fraction`` of the fluid has been excluded.
    Returns the ids excluded now."""
    x = fluid.fluid_x
    out = np.any(x < fluid.domain_lo, axis=1) | np.any(x > fluid.domain_hi, axis=1)
    out |= through_walls(x, case.domain.size, case.domain.open_top, fluid.params.dp)
    rho0 = fluid.params.rho0
    lo, hi = case.run.rho_out
    dense = (fluid.fluid_rho < lo * rho0) | (fluid.fluid_rho > hi * rho0)
    if not (out.any() or dense.any()):
        return np.zeros(0, np.int64)
    where = f"step {fluid.n_steps}, t = {fluid.t:.6g} s"
    n_out, n_dense = int(out.sum()), int((dense & ~out).sum())
    rho = fluid.fluid_rho[dense]
    detail = []
    if n_out:
        detail.append(f"{n_out} left the domain or passed through a wall (ids {fluid.fluid_id[out][:10].tolist()})")
    if n_dense:
        detail.append(f"{n_dense} had a density out of [{lo:g}, {hi:g}]·ρ0 (ids {fluid.fluid_id[dense & ~out][:10].tolist()}, "
                      f"ρ from {rho.min():.4g} to {rho.max():.4g} kg/m³)")
    ids = fluid.exclude_fluid(out | dense)
    total = fluid.n_fluid + fluid.n_excluded
    if fluid.n_excluded > case.run.max_fluid_out_fraction * total:
        raise UnstableRun(f"{where}: fluid particles excluded: " + "; ".join(detail)
                          + f"; {fluid.n_excluded} excluded in all ({fluid.n_excluded / total:.2%}, "
                          f"limit {case.run.max_fluid_out_fraction:.2%})")
    fluid.last_exclusion = f"{where}: excluded " + "; ".join(detail)
    return ids
