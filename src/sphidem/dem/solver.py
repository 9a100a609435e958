"""The DEM step: broad phase → node positions → pair and wall contacts → loads → motion.

``DemState`` holds every array that changes in time (poses, velocities, contact histories);
``DemSolver.step`` maps it to the next time. External loads (the fluid's, in the coupling)
are added per grain and held constant over the step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..precision import REAL
from ..threads import threads_for
from . import broad_phase, contacts, damping
from .restitution import zeta_table
from .model import DemModel
from .rigid_motion import angular_momentum, integrate, rotation_matrices, update_omega
from .timestep import stable_dt


@dataclass
class DemState:
    """Time-varying DEM data (SI, world frame)."""

    x: np.ndarray
    """(G, 3) m: centres of mass"""
    v: np.ndarray
    """(G, 3) m/s"""
    q: np.ndarray
    """(G, 4) unit quaternions w, x, y, z (body → world)"""
    L: np.ndarray
    """(G, 3) kg·m²/s: angular momentum"""
    omega: np.ndarray
    """(G, 3) rad/s: angular velocity (derived from q and L)"""
    t: float = 0.0
    step: int = 0
    pairs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    """(P, 2) candidate pairs of the last step"""
    hist_start: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    """(P + 1,) first history slot of each pair"""
    hist_ft: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), REAL))
    """(H, 3) N: tangential springs per (pair, node)"""
    wall_ft: np.ndarray = None
    """(N, W, 3) N: tangential springs per (node, wall)"""

    ARRAYS = ("x", "v", "q", "L", "omega", "pairs", "hist_start", "hist_ft", "wall_ft")

    def copy(self) -> "DemState":
        return DemState(**{k: getattr(self, k).copy() for k in self.ARRAYS}, t=self.t, step=self.step)

    def restore(self, other: "DemState") -> None:
        """Become a copy of ``other`` (a state saved with :meth:`copy`)."""
        for k in self.ARRAYS:
            setattr(self, k, getattr(other, k).copy())
        self.t, self.step = other.t, other.step


def initial_state(model: DemModel, x, q=None, v=None, omega=None) -> DemState:
    """A state at rest (or with given velocities) at positions x, orientations q."""
    g = model.n_grains
    x = np.array(x, REAL).reshape(g, 3)
    q = np.tile([1.0, 0, 0, 0], (g, 1)).astype(REAL) if q is None else np.array(q, REAL).reshape(g, 4)
    q /= np.linalg.norm(q, axis=1)[:, None]
    v = np.zeros((g, 3), REAL) if v is None else np.array(v, REAL).reshape(g, 3)
    omega = np.zeros((g, 3), REAL) if omega is None else np.array(omega, REAL).reshape(g, 3)
    L = angular_momentum(q, omega, model.grain_inertia).astype(REAL)
    return DemState(x=x, v=v, q=q, L=L, omega=omega.copy(),
                    wall_ft=np.zeros((model.n_nodes, len(model.wall_point), 3), REAL))


@dataclass
class StepReport:
    """What the last step saw (for guards, logs and tests)."""

    max_overlap: float = 0.0
    """m: the largest node overlap, grain–grain or grain–wall"""
    contact_nodes: int = 0
    pairs: int = 0


PARALLEL_MIN_GRAINS = 32
"""Below this many grains the kernels run on one thread (waking threads would dominate)."""


class DemSolver:
    """Steps a :class:`DemState` of a :class:`DemModel`.

    ``parallel``: True/False runs the kernels on numba's threads or on one; None picks threads
    from :data:`PARALLEL_MIN_GRAINS` grains up. One thread runs the same compiled prange
    kernels, not serial twins: two separately compiled loops may round differently (LLVM
    contracts and vectorises each on its own, and a callee loaded from numba's cache is not
    inlined like a fresh one), while one kernel gives the same bits on any number of threads.
    For six grains the prange kernels on one thread took 15 % longer than serial loops
    (17 µs per step), a few per mille of a coupled step.
    """

    def __init__(self, model: DemModel, parallel: bool | None = None):
        self.model = model
        if parallel is None:
            parallel = model.n_grains >= PARALLEL_MIN_GRAINS
        self.parallel = bool(parallel)
        self._node_positions = contacts.node_positions
        self._pair_forces = contacts.pair_forces
        self._wall_forces = contacts.wall_forces
        self._gather = contacts.gather
        self._integrate = integrate
        p = model.params
        self.dt = float(p.dt) if p.dt is not None else stable_dt(model)
        self.zeta_table = zeta_table(p.restitution)
        self.gravity = np.asarray(p.gravity, REAL)
        self.mu_wall = p.friction if p.wall_friction is None else p.wall_friction
        g, n = model.n_grains, model.n_nodes
        self.node_world = np.zeros((n, 3), REAL)
        self.force = np.zeros((g, 3), REAL)
        self.torque = np.zeros((g, 3), REAL)
        self.wall_force = np.zeros((g, 3), REAL)
        self.wall_torque = np.zeros((g, 3), REAL)
        self.wall_overlap = np.zeros(g, REAL)
        self._zeros = np.zeros((g, 3), REAL)
        self.report = StepReport()
        self._scratch = None

    def step(self, state: DemState, dt: float | None = None, external_force=None, external_torque=None) -> DemState:
        """Advance ``state`` in place by one step of ``dt`` (default: the solver's) and return it."""
        return threads_for(self.parallel, self._step, state, dt, external_force, external_torque)

    def _step(self, state, dt, external_force, external_torque):
        m = self.model
        p = m.params
        dt = self.dt if dt is None else float(dt)
        rot = rotation_matrices(state.q)
        self._node_positions(state.x, rot, m.grain_shape, m.grain_node_start, m.node_start, m.nodes,
                                self.node_world)
        # broad phase and history carried over
        pairs = broad_phase.candidate_pairs(state.x, m.grain_radius)
        if np.array_equal(pairs, state.pairs):
            # the same candidates (most steps): the springs are updated in place
            pairs, hist_start, hist_ft = state.pairs, state.hist_start, state.hist_ft
        else:
            hist_start, hist_ft = contacts.history_for(pairs, state, m.grain_node_start, m.n_grains)
        n_slots = hist_ft.shape[0]
        n_pairs = pairs.shape[0]
        tmp_delta, tmp_n, pf, pti, ptj, pover, pnodes = self._buffers(n_slots, n_pairs)
        self._pair_forces(pairs, hist_start, state.x, state.v, state.omega, rot, m.grain_mass, m.grain_radius,
                             m.grain_shape, m.grain_node_start, m.node_start, m.node_area, self.node_world,
                             m.phi_flat, m.phi_start, m.phi_dims, m.phi_origin, m.phi_inv_h,
                             tmp_delta, tmp_n, hist_ft, p.kn, p.kt, p.per_area, self.zeta_table, p.friction, dt,
                             pf, pti, ptj, pover, pnodes)
        self._wall_forces(state.x, state.v, state.omega, m.grain_mass, m.grain_shape, m.grain_node_start,
                             m.node_start, m.node_area, self.node_world, m.wall_point, m.wall_normal, state.wall_ft,
                             p.kn, p.kt, p.per_area, self.zeta_table, self.mu_wall, dt, m.grain_fixed,
                             self.wall_force, self.wall_torque, self.wall_overlap)
        by_i, by_j_start, by_j = contacts.pair_index(pairs, m.n_grains)
        self._gather(pairs, by_i, by_j_start, by_j, pf, pti, ptj, self.wall_force, self.wall_torque,
                        self.force, self.torque)
        self.pair_overlap = pover
        self._loads(state, external_force, external_torque)
        self._integrate(state.x, state.v, state.q, state.L, state.omega, self.force, self.torque, m.grain_mass,
                  m.grain_inertia, m.grain_fixed, dt)
        state.pairs, state.hist_start, state.hist_ft = pairs, hist_start, hist_ft
        state.t += dt
        state.step += 1
        self.report = StepReport(
            max_overlap=float(max(pover.max(initial=0.0), self.wall_overlap.max(initial=0.0))),
            contact_nodes=int(pnodes.sum()), pairs=int(n_pairs))
        return state

    def _buffers(self, n_slots, n_pairs):
        """The step's scratch arrays, kept between steps (grown when the pair list needs more):
        the overlaps and normals per slot, and per pair the force on j, the torques on i and j,
        the largest overlap and the nodes in contact."""
        b = self._scratch
        if b is None or b[0].shape[0] < n_slots or b[2].shape[0] < n_pairs:
            ns, npairs = n_slots + n_slots // 4, n_pairs + n_pairs // 4
            b = self._scratch = (np.empty(ns, REAL), np.empty((ns, 3), REAL), np.empty((npairs, 3), REAL),
                                 np.empty((npairs, 3), REAL), np.empty((npairs, 3), REAL), np.empty(npairs, REAL),
                                 np.empty(npairs, np.int64))
        return b[0][:n_slots], b[1][:n_slots], *(a[:n_pairs] for a in b[2:])

    def overlaps(self, state: DemState):
        """Contacts of ``state`` without moving it: (pairs (P, 2), max overlap per pair (P,),
        max wall overlap per grain (G,)), all in m."""
        probe = state.copy()
        self.step(probe, dt=0.0)
        return probe.pairs, self.pair_overlap.copy(), self.wall_overlap.copy()

    def _loads(self, state: DemState, external_force, external_torque) -> None:
        """Gravity, the external loads and the numerical damping added to the contacts' (:mod:`.damping`)."""
        m = self.model
        ext_f = self._zeros if external_force is None else np.ascontiguousarray(external_force, REAL)
        ext_t = self._zeros if external_torque is None else np.ascontiguousarray(external_torque, REAL)
        damping.grain_loads(m.grain_mass, self.gravity, ext_f, ext_t, state.v, state.omega, state.L,
                            *self.damping_now(), self.force, self.torque)

    def damping_now(self):
        """(mode, coefficient) of the numerical damping now (the settling changes it during a run)."""
        p = self.model.params
        c = float(p.damping_coefficient)
        if p.damping not in damping.DAMPING_CODES:
            raise InputError("DemParameters", f"must be one of {tuple(damping.DAMPING_CODES)}, got {p.damping!r}",
                             field="damping")
        return (damping.DAMPING_CODES[p.damping] if c != 0.0 else 0), c

    def advance(self, state: DemState, dt: float, n_sub: int, external_force=None, external_torque=None) -> DemState:
        """``n_sub`` steps of ``dt`` with the external loads held (the coupling's sub-steps)."""
        for _ in range(n_sub):
            self.step(state, dt, external_force, external_torque)
        return state

    def kinetic_energy(self, state: DemState) -> float:
        """J: Σ ½ m v² + ½ ω·L."""
        m = self.model
        return float(0.5 * np.sum(m.grain_mass * np.sum(state.v**2, axis=1))
                     + 0.5 * np.sum(state.omega * state.L))

    def refresh_omega(self, state: DemState) -> None:
        update_omega(state.q, state.L, self.model.grain_inertia, state.omega)






__all__ = ["DemSolver", "DemState", "StepReport", "initial_state"]
