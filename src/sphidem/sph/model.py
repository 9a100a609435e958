"""The fluid's static data: :class:`FluidModel`, the constants derived from the parameters.

Nothing here changes in time: h, the kernel's α_D, the particle masses, c0 and B of the Tait
equation, gravity, the cell grid and the tank. The arrays that do change are a
:class:`~sphidem.sph.state.FluidState`; a backend (:mod:`sphidem.backends`) owns them and the
compiled loops, and :class:`~sphidem.sph.system.FluidSystem` steps them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..backends.cpu.laws import wendland_alpha_d
from ..physics.eos import sound_speed, tait_b
from ..precision import REAL
from .neighbours import CellGrid

if TYPE_CHECKING:  # system.py imports this module
    from .system import FluidParameters


@dataclass(frozen=True, eq=False)
class FluidModel:
    """Constants of one fluid system (SI).

    params: the :class:`~sphidem.sph.system.FluidParameters`; h = hdp·dp; a_d: Wendland α_D
    = 21/(16πh³); eta2 = 0.01h² (the viscosity's regulariser); fluid_mass = bound_mass = ρ0 dp³;
    h_swl: still-water height, surface_z its level above the floor z = 0; c0 = coefsound √(g
    h_swl), b_tait = c0²ρ0/7; gravity (3,) m/s², g = |gravity|; grid: the cell grid (cells 2h)
    over [domain_lo, domain_hi] (particles outside are clamped in); tank_size (3,) m and
    open_top: the tank [0, size] whose planes are impermeable (None: no tank planes).
    """

    params: "FluidParameters"
    h: float
    a_d: float
    eta2: float
    fluid_mass: float
    bound_mass: float
    h_swl: float
    surface_z: float
    c0: float
    b_tait: float
    gravity: np.ndarray
    g: float
    grid: CellGrid
    domain_lo: np.ndarray
    domain_hi: np.ndarray
    tank_size: np.ndarray | None = None
    open_top: bool = True

    @classmethod
    def of(cls, params, fluid_x, domain_lo, domain_hi, tank_size=None, open_top=True) -> "FluidModel":
        """The model of ``params`` (validated) for the fluid at ``fluid_x`` (N, 3) m: the
        still-water height is ``params.h_swl``, or the fluid's top + dp/2 when None."""
        p = params
        p.validate()
        x = np.asarray(fluid_x, REAL).reshape(-1, 3)
        gravity = np.asarray(p.gravity, dtype=REAL)
        g = float(np.linalg.norm(gravity))
        h = p.hdp * p.dp
        z_floor = 0.0  # the tank floor is the plane z = 0
        if p.h_swl is None:
            h_swl = (float(x[:, 2].max()) + 0.5 * p.dp if x.shape[0] else 1.0) - z_floor
        else:
            h_swl = float(p.h_swl)
        c0 = sound_speed(p.coefsound, g, h_swl)
        lo = np.asarray(domain_lo, REAL).reshape(3)
        hi = np.asarray(domain_hi, REAL).reshape(3)
        return cls(params=p, h=h, a_d=wendland_alpha_d(h), eta2=0.01 * h * h, fluid_mass=p.rho0 * p.dp ** 3,
                   bound_mass=p.rho0 * p.dp ** 3, h_swl=h_swl, surface_z=z_floor + h_swl, c0=c0,
                   b_tait=tait_b(c0, p.rho0), gravity=gravity, g=g, grid=CellGrid.covering(lo, hi, 2.0 * h),
                   domain_lo=lo, domain_hi=hi,
                   tank_size=None if tank_size is None else np.asarray(tank_size, REAL).reshape(3),
                   open_top=bool(open_top))

    @property
    def p_wet(self) -> float:
        """The fluid pressure above which a dry mDBC wall particle acts on the fluid particle
        anyway: the hydrostatic pressure one kernel support (2h) deep (see
        :mod:`sphidem.sph.boundary`); +∞ keeps the ghost test alone, −∞ makes every wall
        particle act (no dry test)."""
        p = self.params
        return {"pressure": p.rho0 * self.g * 2.0 * self.h, "hydrostatic": math.inf,
                "none": -math.inf}[p.mdbc_dry]

    @property
    def tank_box(self) -> np.ndarray:
        """(3,) m: ``tank_size``, or zeros when there are no tank planes (the kernels take an array)."""
        return self.tank_size if self.tank_size is not None else np.zeros(3, REAL)

    @property
    def dbc(self) -> bool:
        """The walls' densities evolve by continuity (DBC) rather than from their ghost nodes (mDBC)."""
        return self.params.boundary == "dbc"
