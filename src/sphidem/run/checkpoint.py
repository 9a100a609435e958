"""Checkpoints: the whole time-varying state in one ``.npz``, written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..dem.solver import DemState

NAME = "checkpoint.npz"


def save(run_dir: Path, state: DemState, extra: dict) -> Path:
    """Write ``checkpoint.npz`` via a temporary file and an atomic rename."""
    path = Path(run_dir) / NAME
    tmp = path.with_name(NAME + ".tmp")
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
        state = DemState(**{k: data[f"dem_{k}"].copy() for k in DemState.ARRAYS},
                         t=float(data["dem_t"]), step=int(data["dem_step"]))
        extra = {k[4:]: data[k].copy() for k in data.files if k.startswith("run_")}
    return state, extra
