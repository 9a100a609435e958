"""The fluid solver: parameters, the step (symplectic or Verlet), the run loop.

:class:`FluidParameters` is the plain configuration (a dataclass: the TOML schema maps onto
it). The constants derived from it are a :class:`~sphidem.sph.model.FluidModel`, the particle
arrays a :class:`~sphidem.sph.state.FluidState`, and a backend (:mod:`sphidem.backends`) owns
where the arrays live and the compiled loops (one interaction: cell lists, mDBC densities, fluid
pass, boundary pass; the updates). :class:`FluidSystem` is the solver, written once against the
backend's operations: :meth:`FluidSystem.step` (symplectic or Verlet, see :mod:`sphidem.sph.integrator`)
and :meth:`FluidSystem.run`, a small loop with per-step callbacks, with the NaN and time-step
guards.
"""

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..precision import PRECISIONS, REAL
from . import boundary as bnd
from .model import FluidModel
from .state import FluidState

BOUNDARY_CHOICES = ("dbc", "mdbc")
INTEGRATORS = ("symplectic", "verlet")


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
    planes (``FluidModel.tank_size``) back on them, see :mod:`sphidem.sph.impermeability`;
    precision: "float64" or "mixed", float32 pair arithmetic in the fluid and boundary passes
    (:data:`sphidem.precision.PRECISIONS`; mDBC's 4×4 solve stays float64); mdbc_corrector: the
    mDBC densities interpolated again for the corrector's forces, at n + ½ [MdbcCorrector]; off,
    the corrector uses the predictor's (at n), DualSPHysics' default, which halves mDBC's cost;
    integrator: "symplectic" (two interactions a step) or "verlet" (one) [StepAlgorithm];
    verlet_steps: the Verlet scheme's Euler step every this many steps [VerletSteps] (see
    :mod:`sphidem.sph.integrator`).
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
    mdbc_corrector: bool = True
    integrator: str = "symplectic"
    verlet_steps: int = 40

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
        if self.integrator not in INTEGRATORS:
            raise InputError(source, f"must be one of {INTEGRATORS}, got {self.integrator!r}", field="integrator")
        if not (isinstance(self.verlet_steps, int) and self.verlet_steps >= 1):
            raise InputError(source, f"must be a whole number ≥ 1, got {self.verlet_steps!r}", field="verlet_steps")
        if self.precision not in PRECISIONS:
            raise InputError(source, f"must be one of {PRECISIONS}, got {self.precision!r}", field="precision")


class FluidSystem:
    """The fluid solver: a :class:`~sphidem.sph.model.FluidModel` (constants), a backend that owns the
    :class:`~sphidem.sph.state.FluidState` and the compiled loops (:mod:`sphidem.backends`), and
    the step written once against the backend's operations.

    A symplectic step is :meth:`begin_step`, :meth:`predictor`, :meth:`corrector` and
    :meth:`end_step`, a Verlet step :meth:`begin_step`, :meth:`verlet_forces`,
    :meth:`verlet_update` and :meth:`end_step` (:meth:`step` calls them in turn); a coupling
    calls them itself, moving the bodies' boundary
    particles in between (through the backend) and saying so with :meth:`boundary_moved`.
    :meth:`run` is a small loop with per-step callbacks. Host code reads the arrays from
    :attr:`state` (on CUDA a copy, refreshed once per change); it may assign a whole fluid or
    boundary density array (on CUDA it goes to the device), and changes the particles
    themselves through the backend (``exclude``, ``add_boundary``, ``load`` a whole state).
    """

    def __init__(self, model: FluidModel, state: FluidState, backend="cpu"):
        """``backend``: a name of :data:`sphidem.backends.BACKENDS` or a backend class."""
        from ..backends import fluid_backend

        self.model = model
        cls = fluid_backend(backend) if isinstance(backend, str) else backend
        self.backend = cls(model, state)
        self.last_exclusion = ""
        self.last_droplets = ""
        self._at_n = None

    @classmethod
    def build(cls, params: FluidParameters, fluid_x, bound, domain_lo, domain_hi, fluid_v=None, fluid_rho=None,
              bound_rho=None, tank_size=None, open_top=True, backend="cpu") -> "FluidSystem":
        """The system of fluid particles at ``fluid_x`` (N,3) m and boundary particles ``bound``
        in the cell grid over [domain_lo, domain_hi] (see :class:`~sphidem.sph.model.FluidModel`
        and :meth:`~sphidem.sph.state.FluidState.initial` for the rest)."""
        model = FluidModel.of(params, fluid_x, domain_lo, domain_hi, tank_size, open_top)
        return cls(model, FluidState.initial(model, fluid_x, bound, fluid_v, fluid_rho, bound_rho), backend)

    @property
    def params(self) -> FluidParameters:
        return self.model.params

    @property
    def state(self) -> FluidState:
        return self.backend.state

    @property
    def n_fluid(self) -> int:
        return self.backend.n_fluid

    @property
    def n_bound(self) -> int:
        return self.backend.n_bound

    # ---------------------------------------------------------------- changes from outside the step
    def add_boundary_particles(self, particles, rho=None):
        """Append boundary particles (e.g. a grain's shell); ρ0 unless ``rho`` is given."""
        rho = np.full(len(particles), self.params.rho0, REAL) if rho is None else rho
        self.backend.add_boundary(particles, rho)

    def exclude_fluid(self, mask) -> np.ndarray:
        """Remove the fluid particles of ``mask`` (DualSPHysics' excluded particles: out of the
        domain or of the density range); returns their ids."""
        return self.backend.exclude(mask)

    def boundary_moved(self):
        """The bodies' boundary particles were moved: their cell list is rebuilt at the next
        force evaluation."""
        self.backend.boundary_moved()

    # ---------------------------------------------------------------- the step
    @property
    def verlet(self) -> bool:
        """The step is the Verlet scheme's (``sph.integrator = "verlet"``)."""
        return self.params.integrator == "verlet"

    def step(self):
        """One step of ``sph.integrator``; returns dt (s)."""
        self.begin_step()
        if self.backend.has_bodies:
            self.boundary_moved()  # bodies may have been moved between steps
        if self.verlet:
            forces, dt = self.verlet_forces()
            self.verlet_update(forces, dt)
        else:
            dt = self.predictor()
            self.corrector(dt)
        self.end_step(dt)
        return dt

    # the step in its parts (sphidem.sph.integrator: equations and updates)
    def begin_step(self):
        """Re-sort the fluid when due and, for the symplectic step, keep the state at n (r^n, v^n,
        ρ^n, ρ_b^n)."""
        if self.state.n_steps % int(self.params.resort_every) == 0:
            self.backend.resort()
        self._t_step = time.perf_counter()
        self._at_n = None if self.verlet else self.backend.at_n()

    def predictor(self):
        """Forces at n, the time step from them, and the state to n + ½; returns dt (s)."""
        b = self.backend
        at_n = self._at_n
        # the walls' densities: the live array, which mDBC overwrites from the ghosts (DBC: ρ_b^n)
        acc, drho, bdrho, visc = b.forces(*at_n[:3], b.current()[3])
        dt = b.time_step(acc, at_n[1], visc)
        self.check_time_step(dt)
        b.predictor_update(at_n, acc, drho, bdrho, 0.5 * dt)
        return dt

    def corrector(self, dt):
        """Forces at n + ½ and the state to n + 1."""
        b = self.backend
        acc, drho, bdrho, visc = b.forces(*b.current(), ghosts=self.params.mdbc_corrector)
        b.corrector_update(self._at_n, acc, drho, bdrho, dt)

    def verlet_forces(self):
        """Verlet: the forces at n and the time step from them; returns ((acc, dρ/dt, dρ_b/dt), dt)."""
        b = self.backend
        state_n = b.current()
        acc, drho, bdrho, visc = b.forces(*state_n)
        dt = b.time_step(acc, state_n[1], visc)
        self.check_time_step(dt)
        return (acc, drho, bdrho), dt

    def verlet_update(self, forces, dt):
        """Verlet: the state to n + 1 from the forces at n; the Euler form on the first step and
        every ``verlet_steps``-th (counted by ``n_steps``, so a resumed run takes the same steps)."""
        euler = self.state.n_steps % int(self.params.verlet_steps) == 0
        self.backend.verlet_update(*forces, dt, euler)

    def end_step(self, dt):
        """The tank's planes, the clock, and the NaN guard."""
        self._at_n = None
        self.impermeable_walls()
        s = self.state
        s.wall_time += time.perf_counter() - self._t_step
        s.t += dt
        s.n_steps += 1
        self.check_finite()

    def impermeable_walls(self):
        """Fluid particles behind the tank's planes back onto them, their inward velocity removed
        (:mod:`sphidem.sph.impermeability`); counted in the state's ``penetration``. Returns
        whether any particle was moved."""
        if self.model.tank_size is None or not self.params.impermeable or self.n_fluid == 0:
            return False
        return self.backend.tank_planes()

    def run(self, t_end, callbacks=(), max_steps=None):
        """Step until ``t ≥ t_end`` (s), calling each ``callback(system)`` at t=0 and after every
        step (writers keep their own schedules, see :class:`Every`)."""
        for cb in callbacks:
            cb(self)
        while self.state.t < t_end - 1e-12 and (max_steps is None or self.state.n_steps < max_steps):
            self.step()
            for cb in callbacks:
                cb(self)
        return self

    # ---------------------------------------------------------------- guards
    def check_time_step(self, dt):
        s = self.state
        if s.dt_first is None:
            s.dt_first = dt
        dt_min = self.params.dt_min if self.params.dt_min is not None else 1e-4 * s.dt_first
        if not (dt >= dt_min):
            raise FluidInstabilityError(
                f"time step collapsed: dt = {dt:.3e} s < {dt_min:.3e} s at step {s.n_steps}, "
                f"t = {s.t:.6g} s", step=s.n_steps, time=s.t)

    def check_finite(self):
        """Raise :class:`FluidInstabilityError` naming the particles whose state is not finite."""
        if self.backend.all_finite():
            return
        s = self.state
        bad = ~(np.isfinite(s.fluid_x).all(axis=1) & np.isfinite(s.fluid_v).all(axis=1)
                & np.isfinite(s.fluid_rho))
        bbad = ~np.isfinite(s.bound_rho)
        if bad.any() or bbad.any():
            ids = s.fluid_id[bad]
            bids = s.bound_id[bbad]
            raise FluidInstabilityError(
                f"non-finite fluid state at step {s.n_steps}, t = {s.t:.6g} s: "
                f"{ids.size} fluid particles (ids {ids[:10].tolist()}), {bids.size} boundary "
                f"particles (ids {bids[:10].tolist()})", step=s.n_steps, time=s.t,
                particle_ids=ids.tolist())

    def outliers(self, size, open_top, tol, rho_lo, rho_hi):
        """The fluid particles to exclude (:func:`sphidem.run.guards.outlier_body`): masks (out,
        dense) of those that left the domain or are more than ``tol`` behind the tank
        [0, ``size``]'s walls, and of those whose density left [rho_lo, rho_hi]; (None, None) if
        there are none."""
        return self.backend.outliers(np.asarray(size, REAL), bool(open_top), tol, rho_lo, rho_hi)

    # ---------------------------------------------------------------- diagnostics
    def fluid_pressure(self, rho=None):
        """Tait pressure (Pa) of the fluid particles, or of densities ``rho``."""
        return self.backend.pressure(self.state.fluid_rho if rho is None else np.asarray(rho, REAL))

    def kinetic_energy(self):
        """Fluid kinetic energy ½ Σ m |v|² (J)."""
        return self.state.kinetic_energy(self.model.fluid_mass)

    def total_mass(self):
        """Total fluid mass Σ m (kg): constant by construction (fixed particle masses)."""
        return self.model.fluid_mass * self.n_fluid

    def max_velocity(self):
        """Largest fluid speed (m/s)."""
        return self.state.max_velocity()

    def body_loads(self, centres):
        """Fluid force and torque on bodies 0..B−1 about ``centres`` (B,3): (F, T)."""
        return self.backend.body_loads(centres)


class Every:
    """Call ``fn(system)`` when the simulated time passes each multiple of ``interval`` (s)."""

    def __init__(self, interval, fn):
        self.interval = float(interval)
        self.fn = fn
        self.next_t = 0.0

    def __call__(self, system):
        t = system.state.t
        if t >= self.next_t - 1e-12:
            self.fn(system)
            while self.next_t <= t + 1e-12:
                self.next_t += self.interval
