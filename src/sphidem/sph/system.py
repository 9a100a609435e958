"""The fluid model and state: parameters, particle arrays, one force evaluation, the run loop.

:class:`FluidParameters` is the plain configuration (a dataclass: the TOML schema maps onto
it). :class:`FluidSystem` holds the derived constants (h, c0, B, masses) and the state arrays
in structure-of-arrays form, evaluates the forces (one interaction: cell lists, mDBC densities,
fluid pass, boundary pass) and advances with :meth:`FluidSystem.step` (symplectic, see
:mod:`sphidem.sph.integrator`). :meth:`FluidSystem.run` is a small loop with per-step
callbacks and a NaN guard.
"""

import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from ..errors import InputError
from ..precision import INDEX, JIT_STRICT, PRECISIONS, REAL
from ..run.guards import fluid_outliers
from ..threads import threads_for
from . import boundary as bnd
from . import interaction as inter
from ..backends.cpu.laws import hydrostatic_density, wendland_alpha_d
from ..physics.eos import sound_speed, tait_b
from . import integrator
from .neighbours import CellGrid, build_cell_list
from .columns import pack_columns
from . import impermeability as imp
from .chunks import ChunkBuffers, wall_rates

BOUNDARY_CHOICES = ("dbc", "mdbc")


class FluidInstabilityError(RuntimeError):
    """The fluid state became non-finite or the time step collapsed."""

    def __init__(self, message, step=None, time=None, particle_ids=()):
        self.step = step
        self.time = time
        self.particle_ids = list(particle_ids)
        super().__init__(message)


@dataclass
class FluidParameters:
    """Parameters of the weakly compressible SPH fluid (DualSPHysics v5 names in brackets).

    dp: particle spacing (m) [dp]; hdp: h/dp [coefh·√3]; rho0: reference density (kg/m³);
    coefsound: c0/√(g H_swl) [coefsound]; alpha: artificial viscosity α [visco];
    delta: density diffusion δ [densitydt_value]; nu: laminar kinematic viscosity (m²/s), 0 off;
    boundary: "dbc" or "mdbc"; cfl: CFL number [cflnumber]; gravity: (3,) m/s²;
    h_swl: still-water height for c0 (m), None = the fluid's height; resort_every: steps
    between re-sorting the fluid arrays by cell; parallel: the prange kernels on numba's
    threads or on one (the same results); mdbc_det_limit: |det| below which mDBC falls back to Shepard; mdbc_dry: the dry
    test of mDBC wall particles, "pressure" | "hydrostatic" | "none" (see
    :mod:`sphidem.sph.boundary`); p_min: floor of the Tait pressure (Pa), −∞ = none
    (see :mod:`sphidem.physics.eos`); dt_min: abort when
    dt falls below this (s), None = 1e-4 × the first time step; wall_loads: also compute the
    fluid acceleration a_b of the fixed wall particles (the load on the tank; off, it is 0 and
    the boundary pass skips that work); impermeable: put fluid particles found behind the tank's
    planes (``FluidSystem.tank_size``) back on them, see :mod:`sphidem.sph.impermeability`;
    precision: "float64" or "mixed", float32 pair arithmetic in the fluid and boundary passes
    (:data:`sphidem.precision.PRECISIONS`; mDBC's 4×4 solve stays float64).
    """

    dp: float
    hdp: float = 2.0
    rho0: float = 1000.0
    coefsound: float = 20.0
    alpha: float = 0.01
    delta: float = 0.1
    nu: float = 0.0
    boundary: str = "dbc"
    cfl: float = 0.2
    gravity: tuple = (0.0, 0.0, -9.81)
    h_swl: float | None = None
    resort_every: int = 10
    parallel: bool = True
    mdbc_det_limit: float = 1e-3
    mdbc_dry: str = "pressure"
    p_min: float = -math.inf
    dt_min: float | None = None
    wall_loads: bool = False
    impermeable: bool = True
    precision: str = "float64"

    def validate(self, source="FluidParameters"):
        """Raise :class:`~sphidem.errors.InputError` on a value the solver cannot use."""
        for name in ("dp", "hdp", "rho0", "coefsound", "cfl"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(source, f"must be a positive number, got {v!r}", field=name)
        for name in ("alpha", "delta", "nu"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(source, f"must be a number ≥ 0, got {v!r}", field=name)
        if self.boundary not in BOUNDARY_CHOICES:
            raise InputError(source, f"must be one of {BOUNDARY_CHOICES}, got {self.boundary!r}",
                             field="boundary")
        if self.mdbc_dry not in bnd.DRY_TESTS:
            raise InputError(source, f"must be one of {tuple(bnd.DRY_TESTS)}, got {self.mdbc_dry!r}",
                             field="mdbc_dry")
        if len(tuple(self.gravity)) != 3:
            raise InputError(source, "must be three numbers (m/s²)", field="gravity")
        if self.cfl > 1.0:
            raise InputError(source, f"must be ≤ 1, got {self.cfl}", field="cfl")
        if int(self.resort_every) < 1:
            raise InputError(source, "must be ≥ 1", field="resort_every")
        if self.precision not in PRECISIONS:
            raise InputError(source, f"must be one of {PRECISIONS}, got {self.precision!r}", field="precision")


@dataclass
class FluidSystem:
    """Fluid and boundary particles, their constants, and the time-stepping.

    State (N fluid, M boundary particles): fluid_x (N,3) m, fluid_v (N,3) m/s, fluid_rho (N,)
    kg/m³, fluid_id (N,) int original index (arrays are re-sorted by cell), bound_* as
    :class:`~sphidem.sph.boundary.BoundaryParticles` plus bound_rho (M,) kg/m³ and bound_acc
    (M,3) m/s² (fluid acceleration received, for the coupling); t s, n_steps.
    ``domain_lo``/``domain_hi`` (3,) m bound the cell grid (particles outside are clamped in).
    A step is :meth:`begin_step`, :meth:`predictor`, :meth:`corrector` and :meth:`end_step`
    (:meth:`step` calls them in turn); a coupling calls them itself, moving the bodies' boundary
    particles in between and saying so with :meth:`boundary_moved`. ``tank_size`` (3,) m and
    ``open_top``: the tank [0, size] whose planes are impermeable (None: no tank planes).
    ``penetration``: the corrections made so far (:data:`sphidem.sph.impermeability.COUNTERS`).
    """

    params: FluidParameters
    fluid_x: np.ndarray
    bound: bnd.BoundaryParticles
    domain_lo: np.ndarray
    domain_hi: np.ndarray
    fluid_v: np.ndarray | None = None
    fluid_rho: np.ndarray | None = None
    bound_rho: np.ndarray | None = None
    t: float = 0.0
    n_steps: int = 0
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)
    tank_size: np.ndarray | None = None
    open_top: bool = True

    def __post_init__(self):
        p = self.params
        p.validate()
        self.fluid_x = np.ascontiguousarray(self.fluid_x, dtype=REAL).reshape(-1, 3)
        n = self.fluid_x.shape[0]
        g = np.asarray(p.gravity, dtype=REAL)
        self.gravity = g
        self.g = float(np.linalg.norm(g))
        self.h = p.hdp * p.dp
        self.a_d = wendland_alpha_d(self.h)
        self.eta2 = 0.01 * self.h * self.h
        self.fluid_mass = p.rho0 * p.dp ** 3
        self.bound_mass = p.rho0 * p.dp ** 3
        z_floor = 0.0  # the tank floor is the plane z = 0
        if p.h_swl is None:
            top = float(self.fluid_x[:, 2].max()) + 0.5 * p.dp if n else 1.0
            self.h_swl = top - z_floor
        else:
            self.h_swl = float(p.h_swl)
        self.surface_z = z_floor + self.h_swl
        self.c0 = sound_speed(p.coefsound, self.g, self.h_swl)
        self.b_tait = tait_b(self.c0, p.rho0)
        if self.fluid_v is None:
            self.fluid_v = np.zeros((n, 3), REAL)
        if self.fluid_rho is None:
            depth = np.maximum(self.surface_z - self.fluid_x[:, 2], 0.0)
            self.fluid_rho = np.array([hydrostatic_density(d, p.rho0, self.b_tait, self.g)
                                       for d in depth], dtype=REAL)
        self.fluid_v = np.ascontiguousarray(self.fluid_v, dtype=REAL)
        self.fluid_rho = np.ascontiguousarray(self.fluid_rho, dtype=REAL)
        self.fluid_id = np.arange(n, dtype=INDEX)
        self.fluid_acc = np.zeros((n, 3), REAL)
        self.n_excluded = 0
        self.excluded_by = {"top": 0, "wall": 0, "density": 0}  # set by the run's guard
        self.penetration = imp.new_counters()
        if self.tank_size is not None:
            self.tank_size = np.asarray(self.tank_size, REAL).reshape(3)
        self.grid = CellGrid.covering(self.domain_lo, self.domain_hi, 2.0 * self.h)
        if self.bound_rho is None:
            self.bound_rho = self._initial_bound_rho()
        self.bound_acc = np.zeros((len(self.bound), 3), REAL)
        self.bound_wet = np.ones(len(self.bound), REAL)  # set by each force evaluation
        self._bound_list = None
        self._sort_boundary()
        self._dt_first = None
        self._chunks = ChunkBuffers()
        self.set_parallel(p.parallel)

    def set_parallel(self, parallel: bool):
        """Run the prange kernels on numba's threads (``True``) or on one thread (identical
        results). There are no separately compiled serial loops: LLVM may vectorise a pair loop
        differently inside a prange loop and inside a range loop (the pairs summed in another
        grouping), so such twins agreed only to round-off, while one compiled loop gives bitwise
        the same state on any number of threads (sums in fixed orders)."""
        self.params.parallel = bool(parallel)
        mixed = self.params.precision == "mixed"
        self._fluid_pass = inter.fluid_pass_mixed if mixed else inter.fluid_pass_parallel
        self._pressure = inter.pressure_parallel
        self._mdbc = bnd.mdbc_state_parallel
        self._bpass = bnd.boundary_pass_mixed if mixed else bnd.boundary_pass_parallel

    # ---------------------------------------------------------------- set-up helpers
    def _initial_bound_rho(self):
        """Hydrostatic density for boundary particles with fluid within 2h, else ρ0."""
        p = self.params
        m = len(self.bound)
        rho = np.full(m, p.rho0, dtype=REAL)
        if m == 0 or self.fluid_x.shape[0] == 0:
            return rho
        from .neighbours import neighbour_pairs
        pairs = neighbour_pairs(self.bound.x, self.fluid_x, 2.0 * self.h, self.grid)
        wet = np.unique(pairs[:, 0])
        depth = np.maximum(self.surface_z - self.bound.x[wet, 2], 0.0)
        rho[wet] = [hydrostatic_density(d, p.rho0, self.b_tait, self.g) for d in depth]
        return rho

    def _sort_boundary(self):
        """Sort boundary arrays by cell (memory locality); keeps ``bound_id``."""
        if not hasattr(self, "bound_id"):
            self.bound_id = np.arange(len(self.bound), dtype=INDEX)
        _, order = build_cell_list(self.bound.x, self.grid)
        b = self.bound
        self.bound = bnd.BoundaryParticles(*(np.ascontiguousarray(getattr(b, f)[order])
                                             for f in ("x", "v", "normal", "ghost", "body")))
        self.bound_rho = np.ascontiguousarray(self.bound_rho[order])
        self.bound_acc = np.ascontiguousarray(self.bound_acc[order])
        self.bound_id = self.bound_id[order]
        self._bound_list = None
        # the boundary pass: the bodies' particles need their acceleration (the fluid load),
        # the fixed walls only with wall_loads (their DBC density rate comes from the fluid pass)
        acc = (self.bound.body >= 0) | self.params.wall_loads
        self._acc_targets = np.nonzero(acc)[0].astype(INDEX)
        self._has_bodies = bool(np.any(self.bound.body >= 0))

    def add_boundary_particles(self, particles, rho=None):
        """Append boundary particles (e.g. a grain's shell); ρ0 unless ``rho`` is given."""
        rho = np.full(len(particles), self.params.rho0, REAL) if rho is None else rho
        start = len(self.bound)
        self.bound = bnd.BoundaryParticles.concatenate([self.bound, particles])
        self.bound_rho = np.concatenate([self.bound_rho, rho]).astype(REAL)
        self.bound_acc = np.concatenate([self.bound_acc, np.zeros((len(particles), 3), REAL)])
        self.bound_id = np.concatenate([self.bound_id,
                                        start + np.arange(len(particles), dtype=INDEX)])
        self._sort_boundary()

    def resort_fluid(self):
        """Re-order the fluid arrays by cell (counting sort) for memory locality."""
        _, order = build_cell_list(self.fluid_x, self.grid)
        self.fluid_x = np.ascontiguousarray(self.fluid_x[order])
        self.fluid_v = np.ascontiguousarray(self.fluid_v[order])
        self.fluid_rho = np.ascontiguousarray(self.fluid_rho[order])
        self.fluid_acc = np.ascontiguousarray(self.fluid_acc[order])
        self.fluid_id = self.fluid_id[order]

    def exclude_fluid(self, mask) -> np.ndarray:
        """Remove the fluid particles of ``mask`` (DualSPHysics' excluded particles: out of the
        domain or of the density range); returns their ids."""
        keep = ~np.asarray(mask, bool)
        ids = self.fluid_id[~keep]
        for name in ("fluid_x", "fluid_v", "fluid_rho", "fluid_acc", "fluid_id"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[keep]))
        self.n_excluded += int(ids.size)
        self._bound_list = None
        return ids

    # ---------------------------------------------------------------- physics
    @property
    def n_fluid(self):
        return self.fluid_x.shape[0]

    @property
    def n_bound(self):
        return len(self.bound)

    def boundary_moved(self):
        """The bodies' boundary particles (x, v, ghost, normal) were moved in place: their cell
        list is rebuilt at the next force evaluation."""
        self._bound_list = None

    def fluid_pressure(self, rho=None):
        """Tait pressure of the fluid particles (Pa)."""
        rho = self.fluid_rho if rho is None else rho
        out = np.empty_like(rho)
        self._pressure(rho, self.params.rho0, self.b_tait, self.params.p_min, out)
        return out

    def forces(self, fx, fv, frho, brho):
        """See :meth:`_forces`; on one thread when ``params.parallel`` is False."""
        return threads_for(self.params.parallel, self._forces, fx, fv, frho, brho)

    def _forces(self, fx, fv, frho, brho):
        """One interaction: returns (acc (N,3), dρ/dt (N,), boundary dρ/dt (M,), visc (N,)).

        With mDBC, ``brho`` is overwritten by the ghost-node densities first, and
        ``bound_wet`` (M,) by the wet flags (0: ghost node above the free surface, no pressure
        force; all 1 with DBC). Also sets ``bound_acc`` (fluid acceleration received by each
        body particle, and each fixed wall particle if ``params.wall_loads``; 0 otherwise).
        """
        p = self.params
        g = self.grid
        n = fx.shape[0]
        m = self.n_bound
        f_start, f_order = build_cell_list(fx, g)
        if self._bound_list is None:
            self._bound_list = build_cell_list(self.bound.x, g)
        b_start, b_order = self._bound_list
        gx, gy, gz = (float(c) for c in self.gravity)
        fp = np.empty(n, REAL)
        self._pressure(frho, p.rho0, self.b_tait, p.p_min, fp)
        self._fcol = frow = pack_columns(fx, fv, frho, fp, f_order, getattr(self, "_fcol", None))
        wet = np.ones(m, REAL)
        if p.boundary == "mdbc":
            self._mdbc(self.bound.x, self.bound.ghost, frow, self.fluid_mass, g.origin,
                       g.inv_cell, g.dims, f_start, self.h, self.a_d, p.rho0,
                       p.mdbc_det_limit, gx, gy, gz, self.c0, brho, wet)
        self.bound_wet = wet
        bp = np.empty(m, REAL)
        self._pressure(brho, p.rho0, self.b_tait, p.p_min, bp)
        self._bcol = brow = pack_columns(self.bound.x, self.bound.v, brho, bp, b_order,
                                         getattr(self, "_bcol", None))
        acc = np.empty((n, 3), REAL)
        drho = np.empty(n, REAL)
        visc = np.empty(n, REAL)
        p_wet = self._p_wet()
        dbc = p.boundary == "dbc"
        layout, bsum = self._chunks.layout(frow, g, b_start, dbc and m > 0)
        self._fluid_pass(layout, bsum, frow, f_order, self.fluid_mass, brow,
                         np.ascontiguousarray(wet[b_order]), p_wet,
                         self.bound_mass, g.origin, g.inv_cell, g.dims, f_start, b_start,
                         self.h, self.a_d, self.eta2, p.alpha, self.c0, p.nu,
                         p.delta, p.rho0, self.b_tait, gx, gy, gz, acc, drho, visc)
        bdrho = np.zeros(m, REAL)
        if dbc and m > 0:
            wall_rates(layout, bsum, b_order, brho, bdrho)
        if self._acc_targets.size:
            self._bpass(self._acc_targets, self.bound.x, self.bound.v, brho, bp, wet, p_wet, frow,
                        self.fluid_mass, g.origin, g.inv_cell, g.dims, f_start, self.h, self.a_d,
                        self.eta2, p.alpha, self.c0, p.nu, self.bound_acc)
        return acc, drho, bdrho, visc

    def _p_wet(self):
        """The fluid pressure above which a dry mDBC wall particle acts on the fluid particle
        anyway: the hydrostatic pressure one kernel support (2h) deep (see
        :mod:`sphidem.sph.boundary`); +∞ keeps the ghost test alone, −∞ makes every wall
        particle act (no dry test)."""
        p = self.params
        return {"pressure": p.rho0 * self.g * 2.0 * self.h, "hydrostatic": math.inf,
                "none": -math.inf}[p.mdbc_dry]

    def outliers(self, size, open_top, tol, rho_lo, rho_hi):
        """The fluid particles to exclude (:func:`sphidem.run.guards.outlier_body`): masks (out,
        dense) of those that left the domain or are more than ``tol`` behind the tank
        [0, ``size``]'s walls, and of those whose density left [rho_lo, rho_hi]; (None, None) if
        there are none."""
        n = self.n_fluid
        out, dense = np.empty(n, np.bool_), np.empty(n, np.bool_)
        if not fluid_outliers(self.fluid_x, self.fluid_rho, np.asarray(self.domain_lo, REAL),
                              np.asarray(self.domain_hi, REAL), size, open_top, tol, rho_lo, rho_hi, out, dense):
            return None, None
        return out, dense

    def check_time_step(self, dt):
        if self._dt_first is None:
            self._dt_first = dt
        dt_min = self.params.dt_min if self.params.dt_min is not None else 1e-4 * self._dt_first
        if not (dt >= dt_min):
            raise FluidInstabilityError(
                f"time step collapsed: dt = {dt:.3e} s < {dt_min:.3e} s at step {self.n_steps}, "
                f"t = {self.t:.6g} s", step=self.n_steps, time=self.t)

    def check_finite(self):
        """Raise :class:`FluidInstabilityError` naming the particles whose state is not finite."""
        if _all_finite(self.fluid_x, self.fluid_v, self.fluid_rho, self.bound_rho):
            return
        bad = ~(np.isfinite(self.fluid_x).all(axis=1) & np.isfinite(self.fluid_v).all(axis=1)
                & np.isfinite(self.fluid_rho))
        bbad = ~np.isfinite(self.bound_rho)
        if bad.any() or bbad.any():
            ids = self.fluid_id[bad]
            bids = self.bound_id[bbad]
            raise FluidInstabilityError(
                f"non-finite fluid state at step {self.n_steps}, t = {self.t:.6g} s: "
                f"{ids.size} fluid particles (ids {ids[:10].tolist()}), {bids.size} boundary "
                f"particles (ids {bids[:10].tolist()})", step=self.n_steps, time=self.t,
                particle_ids=ids.tolist())

    def step(self):
        """One symplectic step; returns dt (s)."""
        self.begin_step()
        if self._has_bodies:
            self.boundary_moved()  # bodies may have been moved between steps
        dt = self.predictor()
        self.corrector(dt)
        self.end_step(dt)
        return dt

    # the symplectic step in its four parts (sphidem.sph.integrator: equations and updates)
    def begin_step(self):
        """Re-sort the fluid when due and keep the state at n (r^n, v^n, ρ^n, ρ_b^n)."""
        if self.n_steps % int(self.params.resort_every) == 0:
            self.resort_fluid()
        self._t_step = time.perf_counter()
        self._at_n = self._state_at_n()

    def _state_at_n(self):
        """Copies of (r, v, ρ, ρ_b), the state the corrector starts from again."""
        return self.fluid_x.copy(), self.fluid_v.copy(), self.fluid_rho.copy(), self.bound_rho.copy()

    def predictor(self):
        """Forces at n, the time step from them, and the state to n + ½; returns dt (s)."""
        s, p = self, self.params
        x0, v0, rho_n, brho_n = self._at_n
        acc, drho, bdrho, visc = s.forces(x0, v0, rho_n, s.bound_rho)
        dt = integrator.time_step(s.h, p.cfl, s.c0, acc, v0, visc)
        s.check_time_step(dt)
        threads_for(p.parallel, integrator.predictor_update, x0, v0, rho_n, acc, drho, 0.5 * dt, s.fluid_x,
                    s.fluid_v, s.fluid_rho, p.boundary != "mdbc", brho_n, bdrho, p.rho0, s.bound_rho)
        return dt

    def corrector(self, dt):
        """Forces at n + ½ and the state to n + 1."""
        s, p = self, self.params
        x0, v0, rho_n, brho_n = self._at_n
        acc, drho, bdrho, visc = s.forces(s.fluid_x, s.fluid_v, s.fluid_rho, s.bound_rho)
        threads_for(p.parallel, integrator.corrector_update, x0, v0, rho_n, acc, drho, dt, s.fluid_x, s.fluid_v,
                    s.fluid_rho, p.boundary != "mdbc", brho_n, bdrho, p.rho0, s.bound_rho)
        s.fluid_acc = acc

    def end_step(self, dt):
        """The tank's planes, the clock, and the NaN guard."""
        self._at_n = None
        self.impermeable_walls()
        self.wall_time += time.perf_counter() - self._t_step
        self.t += dt
        self.n_steps += 1
        self.check_finite()

    def impermeable_walls(self):
        """Fluid particles behind the tank's planes back onto them, their inward velocity removed
        (:mod:`sphidem.sph.impermeability`); counted in ``penetration``. Returns whether any
        particle was moved."""
        if self.tank_size is None or not self.params.impermeable or self.n_fluid == 0:
            return False
        n = self.n_fluid
        buf = getattr(self, "_imp_buf", None)
        if buf is None or buf[0].shape[0] != n:
            buf = self._imp_buf = (np.empty(n, REAL), np.empty((n, 3), REAL))
        depth, dv = buf
        threads_for(self.params.parallel, imp.tank_planes, self.fluid_x, self.fluid_v, self.tank_size,
                    bool(self.open_top), imp.MARGIN * self.params.dp, depth, dv)
        return imp.tally(self.penetration, "wall", depth, dv, self.fluid_mass, self.fluid_rho)

    def run(self, t_end, callbacks=(), max_steps=None):
        """Step until ``t ≥ t_end`` (s), calling each ``callback(system)`` at t=0 and after every
        step (writers keep their own schedules, see :class:`Every`)."""
        for cb in callbacks:
            cb(self)
        while self.t < t_end - 1e-12 and (max_steps is None or self.n_steps < max_steps):
            self.step()
            for cb in callbacks:
                cb(self)
        return self

    # ---------------------------------------------------------------- diagnostics
    def kinetic_energy(self):
        """Fluid kinetic energy ½ Σ m |v|² (J)."""
        return 0.5 * self.fluid_mass * float(np.einsum("ij,ij->", self.fluid_v, self.fluid_v))

    def total_mass(self):
        """Total fluid mass Σ m (kg): constant by construction (fixed particle masses)."""
        return self.fluid_mass * self.n_fluid

    def max_velocity(self):
        """Largest fluid speed (m/s)."""
        if self.n_fluid == 0:
            return 0.0
        return float(np.sqrt(np.max(np.einsum("ij,ij->i", self.fluid_v, self.fluid_v))))

    def body_loads(self, centres):
        """Fluid force and torque on bodies 0..B−1 about ``centres`` (B,3): (F, T)."""
        return bnd.body_force_torque(self.bound.x, self.bound_acc, self.bound_mass,
                                     self.bound.body, centres)


@numba.njit(**JIT_STRICT)
def _all_finite(x, v, rho, brho):
    """True if every fluid position, velocity and density and every boundary density is finite
    (one pass, no temporary arrays: the check runs after every step)."""
    for i in range(x.shape[0]):
        if not (math.isfinite(x[i, 0] + x[i, 1] + x[i, 2] + v[i, 0] + v[i, 1] + v[i, 2] + rho[i])):
            return False
    for i in range(brho.shape[0]):
        if not math.isfinite(brho[i]):
            return False
    return True


class Every:
    """Call ``fn(system)`` when the simulated time passes each multiple of ``interval`` (s)."""

    def __init__(self, interval, fn):
        self.interval = float(interval)
        self.fn = fn
        self.next_t = 0.0

    def __call__(self, system):
        if system.t >= self.next_t - 1e-12:
            self.fn(system)
            while self.next_t <= system.t + 1e-12:
                self.next_t += self.interval
