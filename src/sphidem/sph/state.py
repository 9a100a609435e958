"""The fluid's time-varying data: :class:`FluidState`, particle arrays in structure-of-arrays form.

Plain data: the backend that steps it (:mod:`sphidem.backends`) decides where the arrays live
(the CPU's are these NumPy arrays; the CUDA backend keeps them on the device and gives host code
copies). The fluid arrays are re-sorted by cell from time to time; ``fluid_id`` and
``bound_id`` keep each particle's original index.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..backends.cpu.laws import hydrostatic_density
from ..precision import INDEX, REAL
from . import impermeability as imp
from .boundary import BoundaryParticles
from .neighbours import build_cell_list, neighbour_pairs

FLUID_ARRAYS = ("fluid_x", "fluid_v", "fluid_rho", "fluid_acc", "fluid_id", "fluid_v_prev", "fluid_rho_prev")
"""The per-fluid-particle arrays, re-ordered together."""

BOUND_ARRAYS = ("bound_rho", "bound_acc", "bound_wet", "bound_id", "bound_rho_prev")
"""The per-boundary-particle arrays beside ``bound`` (its x, v, normal, ghost, body)."""

EXCLUSION_REASONS = ("top", "wall", "density")


@dataclass
class FluidState:
    """N fluid and M boundary particles (SI).

    fluid_x (N,3) m, fluid_v (N,3) m/s, fluid_rho (N,) kg/m³, fluid_acc (N,3) m/s² (the last
    corrector's), fluid_id (N,) original index; bound: the
    :class:`~sphidem.sph.boundary.BoundaryParticles` (x, v, normal, ghost, body), bound_rho (M,)
    kg/m³, bound_acc (M,3) m/s² (the fluid acceleration each body particle received, for the
    coupling, and each fixed wall particle with ``wall_loads``), bound_wet (M,) mDBC wet flags of the last force evaluation, bound_id (M,) original
    index; t s, n_steps; wall_time s spent stepping; n_excluded and excluded_by (reason → count,
    set by the run's guard); droplets: particles the guard found alone under the density limit and
    returned to ρ0 (``run.lone_droplets``); penetration: the impermeability corrections so far
    (:data:`sphidem.sph.impermeability.COUNTERS`); dt_first: the first time step (s), the scale of
    the collapse test; fluid_v_prev (N,3), fluid_rho_prev (N,), bound_rho_prev (M,): v, ρ and
    ρ_b one step back, the n − 1 of ``sph.integrator = "verlet"`` (copies of v, ρ, ρ_b when not
    given; carried along, unused, by the symplectic step).
    """

    fluid_x: np.ndarray
    fluid_v: np.ndarray
    fluid_rho: np.ndarray
    fluid_acc: np.ndarray
    fluid_id: np.ndarray
    bound: BoundaryParticles
    bound_rho: np.ndarray
    bound_acc: np.ndarray
    bound_wet: np.ndarray
    bound_id: np.ndarray
    t: float = 0.0
    n_steps: int = 0
    wall_time: float = 0.0
    n_excluded: int = 0
    excluded_by: dict = field(default_factory=lambda: dict.fromkeys(EXCLUSION_REASONS, 0))
    droplets: int = 0
    penetration: dict = field(default_factory=imp.new_counters)
    dt_first: float | None = None
    fluid_v_prev: np.ndarray | None = None
    fluid_rho_prev: np.ndarray | None = None
    bound_rho_prev: np.ndarray | None = None

    ARRAYS = FLUID_ARRAYS + ("bound_rho", "bound_acc", "bound_id", "bound_rho_prev")
    """What a checkpoint keeps of the arrays (with ``bound``'s fields; the wet flags are made
    anew by each force evaluation)."""

    def __post_init__(self):
        if self.fluid_v_prev is None:
            self.fluid_v_prev = self.fluid_v.copy()
        if self.fluid_rho_prev is None:
            self.fluid_rho_prev = self.fluid_rho.copy()
        if self.bound_rho_prev is None:
            self.bound_rho_prev = self.bound_rho.copy()

    @classmethod
    def initial(cls, model, fluid_x, bound, fluid_v=None, fluid_rho=None, bound_rho=None) -> "FluidState":
        """At rest unless ``fluid_v`` is given; hydrostatic densities below the still-water
        level unless given (fluid everywhere; boundary particles with fluid within 2h, the
        others ρ0). The boundary arrays come sorted by cell."""
        p = model.params
        x = np.ascontiguousarray(fluid_x, dtype=REAL).reshape(-1, 3)
        n = x.shape[0]
        v = np.zeros((n, 3), REAL) if fluid_v is None else np.ascontiguousarray(fluid_v, dtype=REAL)
        if fluid_rho is None:
            depth = np.maximum(model.surface_z - x[:, 2], 0.0)
            fluid_rho = [hydrostatic_density(d, p.rho0, model.b_tait, model.g) for d in depth]
        m = len(bound)
        state = cls(fluid_x=x, fluid_v=v, fluid_rho=np.ascontiguousarray(fluid_rho, dtype=REAL),
                    fluid_acc=np.zeros((n, 3), REAL), fluid_id=np.arange(n, dtype=INDEX), bound=bound,
                    bound_rho=np.full(m, p.rho0, REAL), bound_acc=np.zeros((m, 3), REAL),
                    bound_wet=np.ones(m, REAL), bound_id=np.arange(m, dtype=INDEX))
        if bound_rho is None:
            state.bound_rho = initial_bound_rho(model, x, bound.x)
        else:
            state.bound_rho = np.ascontiguousarray(bound_rho, REAL)
        state.bound_rho_prev = state.bound_rho.copy()
        state.sort_boundary(model.grid)
        return state

    @property
    def n_fluid(self) -> int:
        return self.fluid_x.shape[0]

    @property
    def n_bound(self) -> int:
        return len(self.bound)

    def sort_boundary(self, grid) -> None:
        """Sort the boundary arrays by cell (memory locality); ``bound_id`` follows."""
        _, order = build_cell_list(self.bound.x, grid)
        b = self.bound
        self.bound = BoundaryParticles(*(np.ascontiguousarray(getattr(b, f)[order])
                                         for f in ("x", "v", "normal", "ghost", "body")))
        self.bound_rho = np.ascontiguousarray(self.bound_rho[order])
        self.bound_rho_prev = np.ascontiguousarray(self.bound_rho_prev[order])
        self.bound_acc = np.ascontiguousarray(self.bound_acc[order])
        self.bound_wet = np.ascontiguousarray(self.bound_wet[order])
        self.bound_id = np.ascontiguousarray(self.bound_id[order])

    def append_boundary(self, particles, rho) -> None:
        """Append boundary particles with densities ``rho`` (their ids follow the others')."""
        start = len(self.bound)
        k = len(particles)
        self.bound = BoundaryParticles.concatenate([self.bound, particles])
        self.bound_rho = np.concatenate([self.bound_rho, np.asarray(rho, REAL)])
        self.bound_rho_prev = np.concatenate([self.bound_rho_prev, np.asarray(rho, REAL)])
        self.bound_acc = np.concatenate([self.bound_acc, np.zeros((k, 3), REAL)])
        self.bound_wet = np.concatenate([self.bound_wet, np.ones(k, REAL)])
        self.bound_id = np.concatenate([self.bound_id, start + np.arange(k, dtype=INDEX)])

    def reorder_fluid(self, order) -> None:
        """The fluid arrays in ``order`` (an index array)."""
        for name in FLUID_ARRAYS:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))

    def remove_fluid(self, keep) -> np.ndarray:
        """Keep the fluid particles where ``keep`` (N,) is True; returns the others' ids."""
        ids = self.fluid_id[~keep]
        self.reorder_fluid(np.nonzero(keep)[0])
        self.n_excluded += int(ids.size)
        return ids

    def kinetic_energy(self, mass) -> float:
        """½ Σ m |v|² (J) of fluid particles of ``mass`` kg."""
        v = self.fluid_v
        return 0.5 * mass * float(np.einsum("ij,ij->", v, v))

    def max_velocity(self) -> float:
        """Largest fluid speed (m/s)."""
        v = self.fluid_v
        return float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v)))) if v.shape[0] else 0.0


def initial_bound_rho(model, fluid_x, bound_x) -> np.ndarray:
    """Hydrostatic density for boundary particles with fluid within 2h, else ρ0."""
    p = model.params
    rho = np.full(bound_x.shape[0], p.rho0, dtype=REAL)
    if bound_x.shape[0] == 0 or fluid_x.shape[0] == 0:
        return rho
    pairs = neighbour_pairs(bound_x, fluid_x, 2.0 * model.h, model.grid)
    wet = np.unique(pairs[:, 0])
    depth = np.maximum(model.surface_z - bound_x[wet, 2], 0.0)
    rho[wet] = [hydrostatic_density(d, p.rho0, model.b_tait, model.g) for d in depth]
    return rho
