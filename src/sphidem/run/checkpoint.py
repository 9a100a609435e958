"""Checkpoints: the whole time-varying state in one ``.npz``, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..dem.solver import DemState

NAME = "checkpoint.npz"


def save(run_dir: Path, state: DemState, extra: dict, name: str = NAME) -> Path:
    """Write ``checkpoint.npz`` (or ``name``) via a temporary file and an atomic rename."""
    path = Path(run_dir) / name
    tmp = path.with_name(name + ".tmp")
    arrays = {}
    if state is not None:
        arrays = {f"dem_{k}": getattr(state, k) for k in DemState.ARRAYS}
        arrays["dem_t"] = np.array(state.t)
        arrays["dem_step"] = np.array(state.step)
    for k, v in extra.items():
        arrays[f"run_{k}"] = np.asarray(v)
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path


def load(run_dir: Path):
    """(DemState, extra dict) from ``run_dir/checkpoint.npz``."""
    with np.load(Path(run_dir) / NAME) as data:
        state = None
        if "dem_t" in data.files:
            state = DemState(**{k: data[f"dem_{k}"].copy() for k in DemState.ARRAYS},
                             t=float(data["dem_t"]), step=int(data["dem_step"]))
        extra = {k[4:]: data[k].copy() for k in data.files if k.startswith("run_")}
    return state, extra


def saved_time(run_dir: Path) -> float:
    """Simulated time of the checkpoint in ``run_dir`` (the fluid's clock when there is one)."""
    with np.load(Path(run_dir) / NAME) as data:
        key = "run_f_t" if "run_f_t" in data.files else "dem_t"
        return float(data[key])


BOUND_FIELDS = ("x", "v", "normal", "ghost", "body")


def fluid_arrays(fluid) -> dict:
    """Everything of a FluidSystem's state that changes in time (arrays in their current order)."""
    st = fluid.state
    out = {f"f_{k}": getattr(st, k) for k in st.ARRAYS}
    out.update({f"fb_{k}": getattr(st.bound, k) for k in BOUND_FIELDS})
    out["f_t"] = st.t
    out["f_n_steps"] = st.n_steps
    out["f_n_excluded"] = st.n_excluded
    out.update({f"f_excluded_{k}": v for k, v in st.excluded_by.items()})
    out["f_droplets"] = st.droplets
    out.update({f"f_penetration_{k}": v for k, v in st.penetration.items()})
    out["f_dt_first"] = st.dt_first if st.dt_first is not None else -1.0
    return out


def restore_fluid(fluid, extra: dict) -> None:
    """Give a freshly built FluidSystem's backend the checkpointed state."""
    from ..sph.boundary import BoundaryParticles
    from ..sph.state import EXCLUSION_REASONS, FluidState

    # checkpoints written before the Verlet integration have no n − 1 arrays: copies of n
    arrays = {k: np.ascontiguousarray(extra[f"f_{k}"]) for k in FluidState.ARRAYS if f"f_{k}" in extra}
    bound = BoundaryParticles(*(np.ascontiguousarray(extra[f"fb_{k}"]) for k in BOUND_FIELDS))
    st = FluidState(**arrays, bound=bound, bound_wet=np.ones(len(bound)), t=float(extra["f_t"]),
                    n_steps=int(extra["f_n_steps"]), n_excluded=int(extra.get("f_n_excluded", 0)))
    # checkpoints written before the reasons were kept count every exclusion as "wall"
    st.excluded_by = {k: int(extra.get(f"f_excluded_{k}", 0)) for k in EXCLUSION_REASONS}
    st.excluded_by["wall"] += st.n_excluded - sum(st.excluded_by.values())
    st.droplets = int(extra.get("f_droplets", 0))
    st.penetration = {k: float(extra.get(f"f_penetration_{k}", 0.0)) for k in st.penetration}
    dt_first = float(extra["f_dt_first"])
    st.dt_first = None if dt_first < 0 else dt_first
    fluid.backend.load(st)
