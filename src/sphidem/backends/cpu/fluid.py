"""The fluid on the CPU: :class:`CpuFluid`, the backend whose arrays are the state's NumPy arrays.

A fluid backend owns where a :class:`~sphidem.sph.state.FluidState`'s arrays live and the
compiled loops over them; :class:`~sphidem.sph.system.FluidSystem` (the solver) and
:class:`~sphidem.coupling.CoupledSystem` are written once against its operations:

- the state: ``state`` (host view), ``load``, ``n_fluid``, ``n_bound``, ``resort``, ``exclude``,
  ``add_boundary``, ``boundary_moved``, ``boundary_changed``;
- the step: ``at_n`` (copies of r, v, ρ, ρ_b), ``current``, ``forces``, ``time_step``,
  ``predictor_update``, ``corrector_update`` (symplectic), ``verlet_update`` (Verlet),
  ``tank_planes``, ``all_finite``;
- the run's guards and the coupling: ``outliers``, ``pressure``, ``body_loads``, ``place_grains``,
  ``solid_surfaces``.

Arrays passed between these operations (the state at n, the forces) are the backend's own: NumPy
here, device arrays on CUDA. On the CPU every loop is a numba ``prange`` kernel; ``parallel``
False runs the same compiled kernels on one thread (the same results: sums in fixed orders).
"""

from __future__ import annotations

import numpy as np

from ...coupling.grain_particles import place
from ...precision import INDEX, REAL
from ...run.guards import all_finite, fluid_outliers
from ...sph import boundary as bnd
from ...sph import impermeability as imp
from ...sph import integrator
from ...sph import interaction as inter
from ...sph.chunks import ChunkBuffers, wall_rates
from ...sph.columns import pack_columns
from ...sph.neighbours import build_cell_list
from ...threads import threads_for
from ..fluid_base import FluidBackend


class CpuFluid(FluidBackend):
    """The CPU fluid backend (``run.backend = "cpu"``): see the module text for its operations."""

    name = "cpu"
    ghost_particles = True

    def __init__(self, model, state):
        self.model = model
        self.state = state
        self.parallel = bool(model.params.parallel)
        mixed = model.params.precision == "mixed"
        self._fluid_pass = inter.fluid_pass_mixed if mixed else inter.fluid_pass_parallel
        self._bpass = bnd.boundary_pass_mixed if mixed else bnd.boundary_pass_parallel
        self._pressure = inter.pressure_parallel
        self._mdbc = bnd.mdbc_state_parallel
        self._chunks = ChunkBuffers()
        self._fcol = self._bcol = None
        self._plane_buf = self._solid_buf = None
        self.boundary_changed()

    def _run(self, fn, *args):
        return threads_for(self.parallel, fn, *args)

    # ------------------------------------------------------------------ the state
    def load(self, state) -> None:
        """Take ``state`` (a :class:`~sphidem.sph.state.FluidState` of this model, e.g. from a
        checkpoint) as the state."""
        self.state = state
        self.boundary_changed()

    def boundary_changed(self) -> None:
        super().boundary_changed()
        self._bound_list = None

    def boundary_moved(self) -> None:
        """The bodies' boundary particles (x, v, ghost, normal) were moved in place: their cell
        list is rebuilt at the next force evaluation."""
        self._bound_list = None

    def resort(self) -> None:
        """Re-order the fluid arrays by cell (counting sort) for memory locality."""
        _, order = build_cell_list(self.state.fluid_x, self.model.grid)
        self.state.reorder_fluid(order)

    # ------------------------------------------------------------------ the step
    def current(self):
        """The live (r, v, ρ, ρ_b)."""
        s = self.state
        return s.fluid_x, s.fluid_v, s.fluid_rho, s.bound_rho

    def at_n(self):
        """Copies of (r, v, ρ, ρ_b), the state the corrector starts from again."""
        return tuple(a.copy() for a in self.current())

    def forces(self, fx, fv, frho, brho, ghosts=True):
        """One interaction: returns (acc (N,3), dρ/dt (N,), boundary dρ/dt (M,), visc (N,)).

        With mDBC and ``ghosts``, ``brho`` is overwritten by the ghost-node densities first, and
        the state's ``bound_wet`` (M,) by the wet flags (0: ghost node above the free surface, no
        pressure force; all 1 with DBC); without ``ghosts`` both are used as they are (the
        predictor's, ``sph.mdbc_corrector = false``). Also sets ``bound_acc`` (fluid acceleration
        received by each body particle, and each fixed wall particle with ``wall_loads``; 0
        otherwise)."""
        return self._run(self._forces, fx, fv, frho, brho, ghosts)

    def _forces(self, fx, fv, frho, brho, ghosts):
        md, s = self.model, self.state
        p, g = md.params, md.grid
        n = fx.shape[0]
        m = len(s.bound)
        f_start, f_order = build_cell_list(fx, g)
        if self._bound_list is None:
            self._bound_list = build_cell_list(s.bound.x, g)
        b_start, b_order = self._bound_list
        gx, gy, gz = (float(c) for c in md.gravity)
        fp = np.empty(n, REAL)
        self._pressure(frho, p.rho0, md.b_tait, p.p_min, fp)
        self._fcol = frow = pack_columns(fx, fv, frho, fp, f_order, self._fcol)
        # without ghosts: the predictor's wet flags with its densities (sph.mdbc_corrector = false)
        reuse = p.boundary == "mdbc" and not ghosts
        wet = s.bound_wet if reuse else np.ones(m, REAL)
        if p.boundary == "mdbc" and not reuse:
            self._mdbc(s.bound.x, s.bound.ghost, frow, md.fluid_mass, g.origin, g.inv_cell, g.dims,
                                    f_start, md.h, md.a_d, p.rho0, p.mdbc_det_limit, gx, gy, gz, md.c0, True, brho, wet)
        s.bound_wet = wet
        bp = np.empty(m, REAL)
        self._pressure(brho, p.rho0, md.b_tait, p.p_min, bp)
        self._bcol = brow = pack_columns(s.bound.x, s.bound.v, brho, bp, b_order, self._bcol)
        acc = np.empty((n, 3), REAL)
        drho = np.empty(n, REAL)
        visc = np.empty(n, REAL)
        p_wet = md.p_wet
        dbc = md.dbc
        layout, bsum = self._chunks.layout(frow, g, b_start, dbc and m > 0)
        self._fluid_pass(layout, bsum, frow, f_order, md.fluid_mass, brow, np.ascontiguousarray(wet[b_order]),
                         p_wet, md.bound_mass, g.origin, g.inv_cell, g.dims, f_start, b_start, md.h, md.a_d,
                         md.eta2, p.alpha, md.c0, p.nu, p.delta, p.rho0, md.b_tait, gx, gy, gz, acc, drho, visc)
        bdrho = np.zeros(m, REAL)
        if dbc and m > 0:
            wall_rates(layout, bsum, b_order, brho, bdrho)
        if self.acc_targets.size:
            self._bpass(self.acc_targets, s.bound.x, s.bound.v, brho, bp, wet, p_wet, frow, md.fluid_mass,
                        g.origin, g.inv_cell, g.dims, f_start, md.h, md.a_d, md.eta2, p.alpha, md.c0, p.nu,
                        s.bound_acc)
        return acc, drho, bdrho, visc

    def time_step(self, acc, v, visc) -> float:
        """The variable CFL time step (s) from the forces (:func:`sphidem.sph.integrator.time_step`)."""
        md = self.model
        return integrator.time_step(md.h, md.params.cfl, md.c0, acc, v, visc)

    def predictor_update(self, at_n, acc, drho, bdrho, half) -> None:
        """The state to n + ½ (``half`` = ½dt) from the state at n and the forces at n."""
        s, md = self.state, self.model
        x0, v0, rho_n, brho_n = at_n
        self._run(integrator.predictor_update, x0, v0, rho_n, acc, drho, half, s.fluid_x, s.fluid_v, s.fluid_rho,
                  md.dbc, brho_n, bdrho, md.params.rho0, s.bound_rho)

    def corrector_update(self, at_n, acc, drho, bdrho, dt) -> None:
        """The state to n + 1 from the state at n and the forces at n + ½ (kept as ``fluid_acc``)."""
        s, md = self.state, self.model
        x0, v0, rho_n, brho_n = at_n
        self._run(integrator.corrector_update, x0, v0, rho_n, acc, drho, dt, s.fluid_x, s.fluid_v, s.fluid_rho,
                  md.dbc, brho_n, bdrho, md.params.rho0, s.bound_rho)
        s.fluid_acc = acc

    def verlet_update(self, acc, drho, bdrho, dt, euler) -> None:
        """The state to n + 1 from the state at n, its n − 1 and the forces at n (kept as
        ``fluid_acc``); the Euler form when ``euler``."""
        s, md = self.state, self.model
        self._run(integrator.verlet_update, s.fluid_v_prev, s.fluid_rho_prev, acc, drho, dt, bool(euler), s.fluid_x,
                  s.fluid_v, s.fluid_rho, md.dbc, s.bound_rho_prev, bdrho, md.params.rho0, s.bound_rho)
        s.fluid_acc = acc

    def _velocity_before(self):
        """With the Verlet step, a copy of v before a correction (see :meth:`_keep_velocity_change`)."""
        return self.state.fluid_v.copy() if self.model.params.integrator == "verlet" else None

    def _keep_velocity_change(self, v_before) -> None:
        """The velocity changes made since ``v_before`` given to v^{n−1} too (Verlet)."""
        if v_before is not None:
            s = self.state
            self._run(integrator.velocity_change, v_before, s.fluid_v, s.fluid_v_prev)

    def tank_planes(self) -> bool:
        """Fluid particles behind the tank's planes back onto them, their inward velocity removed
        (:func:`sphidem.sph.impermeability.tank_planes`), tallied in the state's ``penetration``;
        returns whether any particle was moved."""
        s, md = self.state, self.model
        n = self.n_fluid
        if self._plane_buf is None or self._plane_buf[0].shape[0] != n:
            self._plane_buf = (np.empty(n, REAL), np.empty((n, 3), REAL))
        depth, dv = self._plane_buf
        v_before = self._velocity_before()
        self._run(imp.tank_planes, s.fluid_x, s.fluid_v, md.tank_box, bool(md.open_top),
                  imp.MARGIN * md.params.dp, depth, dv)
        self._keep_velocity_change(v_before)
        return imp.tally(s.penetration, "wall", depth, dv, md.fluid_mass, s.fluid_rho)

    def all_finite(self) -> bool:
        """Every fluid position, velocity and density and every boundary density is finite."""
        s = self.state
        return bool(all_finite(s.fluid_x, s.fluid_v, s.fluid_rho, s.bound_rho))

    # ------------------------------------------------------------------ guards and coupling
    def outliers(self, size, open_top, tol, rho_lo, rho_hi):
        """Masks (out, dense) of the fluid particles to exclude (:func:`sphidem.run.guards.outlier_body`),
        or (None, None) if there are none."""
        s, md = self.state, self.model
        n = self.n_fluid
        out, dense = np.empty(n, np.bool_), np.empty(n, np.bool_)
        if not fluid_outliers(s.fluid_x, s.fluid_rho, md.domain_lo, md.domain_hi, size, open_top, tol, rho_lo,
                              rho_hi, out, dense):
            return None, None
        return out, dense

    def body_loads(self, centres):
        """Fluid force and torque on bodies 0..B−1 about ``centres`` (B,3): (F, T)."""
        s = self.state
        return bnd.body_force_torque(s.bound.x, s.bound_acc, self.model.bound_mass, s.bound.body, centres)

    def place_grains(self, layout, gx, rot, gv, gw) -> None:
        """The grains' boundary particles at poses (x (G,3), R (G,3,3), v, ω): ``layout`` =
        (system index, grain, body-frame x, normal, ghost) per grain particle
        (:func:`sphidem.coupling.grain_particles.place`)."""
        b = self.state.bound
        place(*layout, gx, rot, gv, gw, b.x, b.v, b.normal, b.ghost)
        self.boundary_moved()

    def solid_surfaces(self, dem_model, gx, gv, gw, rot, bins):
        """Fluid particles inside a grain (φ > 0) or behind a tank wall back onto the surface
        (:func:`sphidem.sph.impermeability.solid_surfaces`), tallied in ``penetration``. Returns
        (any moved against a wall, the impulse and its moment about each grain's centre (G, 6),
        or None when no particle met a grain)."""
        s, md = self.state, self.model
        n = self.n_fluid
        buf = self._solid_buf
        if buf is None or buf[0].shape[0] != n:
            buf = self._solid_buf = (np.empty((n, 3), REAL), np.empty((n, 3), INDEX), np.empty((n, 3, 3), REAL),
                                   np.empty(n, REAL), np.empty((n, 3), REAL), np.empty(n, REAL))
        depth, who, dv, wall_depth, wall_dv, slide = buf
        m = dem_model
        dp = md.params.dp
        v_before = self._velocity_before()
        self._run(imp.solid_surfaces, s.fluid_x, s.fluid_v, gx, gv, gw, rot, m.grain_shape, m.grain_radius,
                  m.phi_flat, m.phi_start, m.phi_dims, m.phi_origin, m.phi_inv_h, bins.lo, bins.cell, bins.dims,
                  bins.start, bins.order, md.tank_size is not None, md.tank_box, bool(md.open_top), imp.MARGIN * dp,
                  dp, depth, who, dv, wall_depth, wall_dv, slide)
        self._keep_velocity_change(v_before)
        walls = imp.tally(s.penetration, "wall", wall_depth, wall_dv, md.fluid_mass, s.fluid_rho)
        imp.tally_slides(s.penetration, slide)
        hit = who >= 0
        if not hit.any():
            return walls, None
        imp.tally(s.penetration, "grain", np.where(hit, depth, 0.0), dv, md.fluid_mass, s.fluid_rho)
        i, k = np.nonzero(hit)
        g = who[i, k]
        j = -md.fluid_mass * dv[i, k]  # the impulse on the grain
        loads = np.zeros((m.n_grains, 6), REAL)
        np.add.at(loads[:, :3], g, j)
        np.add.at(loads[:, 3:], g, np.cross(s.fluid_x[i] - gx[g], j))
        return walls, loads
