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
