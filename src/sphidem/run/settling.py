"""Settling a ``[pack]`` before the water is released (paper §4: "allow the particles to settle").

The grains fall under gravity with viscous damping F −= c·m·v, T −= c·L until their kinetic
energy is below ``settle_tolerance`` times the potential energy released (at most
``settle_time``), first inside a mould (four side walls around the pack's footprint, as grains
are placed in a frame in the laboratory), then again with the mould lifted; then velocities are zeroed and the clock reset, contact histories kept (the pack is in static
friction equilibrium). The result is saved as ``settled.npz`` in the run directory; a later run
of the same pack may reuse it (``pack.settled_file``), a resumed run always does.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from pathlib import Path

import numpy as np

from ..dem.rigid_motion import rotation_matrices
from ..dem.solver import DemState
from ..errors import InputError

NAME = "settled.npz"
LATER_FIELDS = {"settle_free": True, "ct_file": None, "ct_kind": "auto", "ct_raw_shape": None, "ct_raw_dtype": None}
"""[pack] fields newer than some saved settled states, with their defaults"""
CHECK_EVERY = 500
"""DEM steps between checks of the kinetic energy"""
log = logging.getLogger(__name__)


def pack_key(case) -> str:
    """Fingerprint of everything the settled state depends on (not dp, not the fluid)."""
    # fields added later are left out at their defaults, so that states saved before they existed still match
    later = {k for k, default in LATER_FIELDS.items() if getattr(case.pack, k) == default}
    pack = case.pack.model_dump(exclude={"settled_file", *later})
    if case.pack.ct_file:  # the grains come from the file's content, not its name
        pack["ct_file"] = hashlib.sha256(Path(case.pack.ct_file).read_bytes()).hexdigest()
    data = {"pack": pack, "dem": case.dem.model_dump(), "domain": case.domain.model_dump()}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def mould_walls(model, state, gap: float):
    """The four side planes of the mould: ``gap`` outside the grains' extent in x and y, normals inward."""
    rot = rotation_matrices(state.q)
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for g in range(model.n_grains):
        nodes = model.shapes[model.grain_shape[g]].nodes @ rot[g].T + state.x[g]
        lo = np.minimum(lo, nodes[:, :2].min(axis=0))
        hi = np.maximum(hi, nodes[:, :2].max(axis=0))
    pts, nrm = [], []
    for a in range(2):
        for side, edge in ((1.0, lo[a] - gap), (-1.0, hi[a] + gap)):
            p = np.zeros(3)
            p[a] = edge
            n = np.zeros(3)
            n[a] = side
            pts.append(p)
            nrm.append(n)
    return np.array(pts), np.array(nrm)


def _damped_fall(solver, state, spec, steps, progress):
    """Up to ``steps`` damped DEM steps; stops when KE / PE released < tolerance. (steps, ratio)"""
    g = np.asarray(solver.model.params.gravity)
    m = solver.model.grain_mass
    pe0 = float(-np.sum(m * (state.x @ g)))
    ratio, k = np.inf, 0
    for k in range(1, steps + 1):
        solver.step(state)
        if k % CHECK_EVERY == 0 or k == steps:
            if not np.all(np.isfinite(state.x)):
                raise InputError("pack", f"settling went unstable at step {k} (non-finite positions): "
                                 "lower dem.dt_safety", field="pack.settle_time")
            released = pe0 - float(-np.sum(m * (state.x @ g)))
            ratio = solver.kinetic_energy(state) / max(abs(released), 1e-9 * abs(pe0), 1e-300)
            if progress is not None:
                progress(k, steps)
            if ratio < spec.settle_tolerance and k >= CHECK_EVERY:
                break
    return k, ratio


class _Progress:
    """Logs the settling's progress at most every ``every`` seconds of wall time (it can take
    tens of minutes for CT grains of many nodes, before the run's own log exists)."""

    def __init__(self, phase: str, every: float = 30.0):
        self.phase, self.every = phase, every
        self.start = self.last = time.perf_counter()

    def __call__(self, k, steps):
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            log.info("settling the pack %s: DEM step %d of at most %d, %.0f s", self.phase, k, steps, now - self.start)


def settle(solver, state: DemState, case, progress=None) -> dict:
    """Settle the pack in place: first inside the mould, then (``pack.settle_free``) free; a report.
    ``progress(k, steps)`` is called every few hundred steps (default: a log line every 30 s)."""
    spec = case.pack
    model = solver.model
    p = model.params
    saved = (p.damping, p.damping_coefficient, model.wall_point, model.wall_normal, state.wall_ft)
    p.damping, p.damping_coefficient = "viscous", spec.settle_damping
    steps = int(np.ceil(spec.settle_time / solver.dt))
    start = time.perf_counter()
    total = 0
    try:
        if spec.mould:
            pts, nrm = mould_walls(model, state, 0.02 * spec.equivalent_radius)
            n_walls = model.wall_point.shape[0]
            model.wall_point = np.concatenate([model.wall_point, pts]).astype(model.wall_point.dtype)
            model.wall_normal = np.concatenate([model.wall_normal, nrm]).astype(model.wall_normal.dtype)
            state.wall_ft = np.zeros((state.wall_ft.shape[0], model.wall_point.shape[0], 3), state.wall_ft.dtype)
            state.wall_ft[:, :n_walls] = saved[4]
            total, ratio = _damped_fall(solver, state, spec, steps, progress or _Progress("in its mould"))
            kept = state.wall_ft[:, :n_walls].copy()
            model.wall_point, model.wall_normal = saved[2], saved[3]
            state.wall_ft = kept
        if spec.settle_free or not spec.mould:
            k, ratio = _damped_fall(solver, state, spec, steps, progress or _Progress("free"))  # the mould lifted
            total += k
    finally:
        p.damping, p.damping_coefficient = saved[0], saved[1]
        model.wall_point, model.wall_normal = saved[2], saved[3]
        if state.wall_ft.shape[1] != model.wall_point.shape[0]:
            state.wall_ft = np.ascontiguousarray(state.wall_ft[:, :model.wall_point.shape[0]])
    state.v[:] = 0.0
    state.L[:] = 0.0
    solver.refresh_omega(state)
    state.t, state.step = 0.0, 0
    if ratio >= spec.settle_tolerance:
        log.warning("pack not at rest after settling: KE / PE released = %.2g (tolerance %g)",
                    ratio, spec.settle_tolerance)
    return {"steps": total, "settled": bool(ratio < spec.settle_tolerance), "kinetic_over_released": ratio,
            "max_overlap": solver.report.max_overlap, "wall_s": time.perf_counter() - start}


def save(path: Path, state: DemState, key: str) -> Path:
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    arrays = {k: getattr(state, k) for k in DemState.ARRAYS}
    with open(tmp, "wb") as fh:
        np.savez(fh, key=np.array(key), **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path


def load(path: Path, key: str, n_grains: int, source, field="pack.settled_file") -> DemState:
    """A saved settled state; InputError if it is missing or belongs to another pack."""
    path = Path(path)
    if not path.is_file():
        raise InputError(source, f"no settled state at {path}", field=field)
    try:
        with np.load(path) as data:
            stored = str(data["key"])
            state = DemState(**{k: data[k].copy() for k in DemState.ARRAYS}, t=0.0, step=0)
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(path, f"not a settled pack state ({exc})", field=field) from None
    if stored != key or state.x.shape[0] != n_grains:
        raise InputError(path, "was settled for another pack (its [pack], [dem] or [domain] differ): "
                         "remove pack.settled_file to settle again", field=field)
    return state


__all__ = ["NAME", "load", "pack_key", "save", "settle"]
