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


def check_fluid(fluid, case) -> None:
    """Fluid particles leaving the domain (beyond the count/fraction limit), density out of range."""
    where = f"step {fluid.n_steps}, t = {fluid.t:.6g} s"
    x = fluid.fluid_x
    out = np.any(x < fluid.domain_lo, axis=1) | np.any(x > fluid.domain_hi, axis=1)
    n_out = int(out.sum())
    if n_out > max(0, case.run.max_fluid_out_fraction * fluid.n_fluid):
        raise UnstableRun(f"{where}: {n_out} fluid particles ({n_out / fluid.n_fluid:.2%}) left the domain "
                          f"(limit {case.run.max_fluid_out_fraction:.2%}); ids {fluid.fluid_id[out][:10].tolist()}")
    rho0 = fluid.params.rho0
    bad = (fluid.fluid_rho < 0.5 * rho0) | (fluid.fluid_rho > 1.5 * rho0)
    if bad.any():
        raise UnstableRun(f"{where}: fluid density out of [0.5, 1.5]·ρ0 for {int(bad.sum())} particles "
                          f"(ids {fluid.fluid_id[bad][:10].tolist()}, ρ from {fluid.fluid_rho.min():.4g} "
                          f"to {fluid.fluid_rho.max():.4g} kg/m³)")
