"""Fluid-only cases (hydrostatic tank, Lobovsky dam break, Martin & Moyce surge) and the run.

Each builder takes the particle spacing dp and returns a :class:`FluidCase`: the system plus
its probes. :func:`run_fluid_case` runs a case by name and writes VTK snapshots, probe and
diagnostics CSVs and ``summary.json`` into ``out_dir``.
"""

import json
import math
import os
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..backends import require
from ..errors import InputError
from ..precision import REAL
from .boundary import tank_walls, wall_layers
from .probes import DiagnosticsWriter, ProbeWriter
from .system import Every, FluidParameters, FluidSystem
from .vtk_output import VtkWriter


def fill_block(lo, hi, dp):
    """Fluid particles on the cubic lattice (i + ½)dp inside the box [lo, hi] (N,3) m.

    lo and hi should be multiples of dp so that the block shares the walls' lattice.
    """
    lo = np.asarray(lo, REAL)
    hi = np.asarray(hi, REAL)
    axes = []
    for a in range(3):
        i0 = int(math.floor(lo[a] / dp + 1e-9))
        i1 = int(math.floor(hi[a] / dp + 1e-9))
        axes.append((np.arange(i0, i1) + 0.5) * dp)
    g = np.meshgrid(*axes, indexing="ij")
    return np.ascontiguousarray(np.stack([c.ravel() for c in g], axis=1))


@dataclass
class FluidCase:
    """A built case: the system, its tank size, and its probes (names, points, gauges)."""

    name: str
    system: FluidSystem
    tank_size: np.ndarray
    probe_names: list = field(default_factory=list)
    probe_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    gauge_names: list = field(default_factory=list)
    gauge_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    info: dict = field(default_factory=dict)


def _params(dp, overrides):
    p = FluidParameters(dp=dp)
    for k, v in overrides.items():
        if not hasattr(p, k):
            raise InputError("fluid case", f"unknown parameter {k!r}", field=k)
    return replace(p, **overrides)


def tank_system(params, tank_size, blocks, headroom=None, backend="cpu"):
    """A :class:`FluidSystem` of fluid ``blocks`` [(lo, hi), ...] in the open box [0, tank_size],
    stepped by ``backend`` ("cpu" or "cuda", :mod:`sphidem.backends`)."""
    dp = params.dp
    h = params.hdp * dp
    size = np.asarray(tank_size, REAL)
    fluid = np.concatenate([fill_block(lo, hi, dp) for lo, hi in blocks])
    walls = tank_walls(size, dp, wall_layers(h, dp))
    pad = wall_layers(h, dp) * dp + 2.0 * h
    lo = -np.full(3, pad)
    hi = size + pad
    hi[2] = size[2] + (headroom if headroom is not None else 0.0)
    return FluidSystem.build(params, fluid, walls, lo, hi, backend=require(backend))


def hydrostatic_case(dp, size=(0.1, 0.1, 0.12), depth=0.1, **overrides):
    """Still water of ``depth`` m in a tank ``size`` m; probes on the centre line every 10 %.

    Reference: p(z) = ρ0 g (H − z).
    """
    p = _params(dp, overrides)
    size = np.asarray(size, REAL)
    sys = tank_system(p, size, [((0, 0, 0), (size[0], size[1], depth))])
    zs = np.linspace(0.1, 0.9, 9) * depth
    pts = np.array([[0.5 * size[0], 0.5 * size[1], z] for z in zs])
    return FluidCase("hydrostatic", sys, size, [f"z{z * 1000:.1f}mm" for z in zs], pts,
                     info={"depth": depth})


LOBOVSKY_TANK = (1.61, 0.15, 0.6)
LOBOVSKY_COLUMN = (0.6, 0.3)
LOBOVSKY_SENSOR_Z = (0.003, 0.015, 0.03, 0.08)
LOBOVSKY_GAUGE_X = (0.3, 0.865, 1.114, 1.3625)


def dam_break_case(dp, backend="cpu", **overrides):
    """Lobovsky et al. (2014) dam break, H = 0.3 m: tank 1.61 × 0.15 × 0.6 m, column 0.6 × 0.3 m.

    Pressure sensors 1-4 on the downstream wall (x = 1.61 m) at z = 3, 15, 30, 80 mm, on the
    tank's centre plane; the probe point sits half a spacing inside the fluid (x = 1.61 − dp/2),
    where the first fluid particles are. Water-level gauges H1-H4 at x = 0.3, 0.865, 1.114,
    1.3625 m, y = 0.075 m.
    """
    p = _params(dp, overrides)
    size = np.asarray(LOBOVSKY_TANK, REAL)
    col = LOBOVSKY_COLUMN
    sys = tank_system(p, size, [((0, 0, 0), (col[0], size[1], col[1]))], backend=backend)
    yc = 0.5 * size[1]
    pts = np.array([[size[0] - 0.5 * dp, yc, z] for z in LOBOVSKY_SENSOR_Z])
    gauges = np.array([[x, yc] for x in LOBOVSKY_GAUGE_X])
    return FluidCase("dam-break", sys, size, [f"sensor{i + 1}" for i in range(4)], pts,
                     [f"H{i + 1}" for i in range(4)], gauges, info={"H": col[1]})


def surge_case(dp, a=0.05715, width=None, length_factor=4.0, **overrides):
    """Martin & Moyce (1952) dam break: column a wide and 2a high; quasi-2D slab ``width`` thick.

    ``width`` defaults to 4 dp (a thin tank with side walls, not periodic). The tank is
    ``length_factor``·a long and 2.5a high.
    """
    p = _params(dp, overrides)
    width = 4 * dp if width is None else width
    size = np.array([length_factor * a, width, 2.5 * a], REAL)
    sys = tank_system(p, size, [((0, 0, 0), (a, width, 2 * a))])
    return FluidCase("surge", sys, size, info={"a": a})


CASES = {"hydrostatic": hydrostatic_case, "dam-break": dam_break_case, "surge": surge_case}


def build_case(name, dp, **overrides):
    """Build the named case (``hydrostatic``, ``dam-break``, ``surge``) at spacing dp (m)."""
    if name not in CASES:
        raise InputError("fluid case", f"unknown case {name!r}; known: {sorted(CASES)}",
                         field="name")
    if not (isinstance(dp, (int, float)) and dp > 0):
        raise InputError("fluid case", f"dp must be a positive number, got {dp!r}", field="dp")
    return CASES[name](dp, **overrides)


def surge_front(system):
    """Leading edge of the fluid along x (m): the largest particle x plus half a spacing."""
    return float(system.state.fluid_x[:, 0].max()) + 0.5 * system.params.dp


def run_fluid_case(name, dp, t_end, out_dir, vtk_dt=None, probe_dt=None, callbacks=(),
                   case_kwargs=None, **overrides):
    """Run a fluid case and write its outputs into ``out_dir``.

    Writes ``fluid.pvd`` + ``fluid_*.vtp`` every ``vtk_dt`` s (none if None), ``probes.csv``
    and ``diagnostics.csv`` every ``probe_dt`` s (default t_end/200) and ``summary.json``.
    Extra ``callbacks(system)`` run after every step. Returns the :class:`FluidCase`.
    """
    case = build_case(name, dp, **(case_kwargs or {}), **overrides)
    sys = case.system
    os.makedirs(out_dir, exist_ok=True)
    probe_dt = t_end / 200.0 if probe_dt is None else probe_dt
    cbs = [Every(probe_dt, DiagnosticsWriter(os.path.join(out_dir, "diagnostics.csv")))]
    if len(case.probe_names) or len(case.gauge_names):
        cbs.append(Every(probe_dt, ProbeWriter(os.path.join(out_dir, "probes.csv"),
                                               case.probe_points, case.probe_names,
                                               case.gauge_xy, case.gauge_names,
                                               z_top=float(case.tank_size[2]))))
    if vtk_dt:
        cbs.append(Every(vtk_dt, VtkWriter(out_dir)))
    cbs += list(callbacks)
    t0 = time.perf_counter()
    sys.run(t_end, cbs)
    wall = time.perf_counter() - t0
    summary = {
        "case": name, "dp": dp, "t_end": sys.state.t, "steps": sys.state.n_steps,
        "n_fluid": sys.n_fluid, "n_boundary": sys.n_bound,
        "wall_time_s": wall, "step_wall_time_s": sys.state.wall_time,
        "particle_steps_per_s": sys.n_fluid * sys.state.n_steps / sys.state.wall_time if sys.state.wall_time else None,
        "h": sys.model.h, "c0": sys.model.c0, "params": {k: (list(v) if isinstance(v, tuple) else v)
                                            for k, v in asdict(sys.params).items()},
    }
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    return case
