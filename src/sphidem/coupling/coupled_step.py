"""The two-way SPH–iDEM step (DESIGN §6; paper §2.3, eqs 15-21, Fig. 4).

Per SPH step of length dt (symplectic, like DualSPHysics floating bodies):

1. predictor forces at n (grains at pose n) → fluid load F_n, T_n on each grain
   (Σ m_p a_p over its boundary particles, torque about its centre; eqs 15-17);
2. the grains advance dt/2 from state n by DEM sub-steps (grain–grain and grain–wall
   contacts, gravity, the fluid load held) → pose n+½; their boundary particles follow;
3. corrector forces at n+½ → fluid load F_{n+½}, T_{n+½};
4. the grains advance dt from state n (restored) with F_{n+½} → state n+1;
5. fluid particles found inside a grain at n+1 go back onto its surface and lose their inward
   velocity, the grain taking the momentum they lose (:mod:`sphidem.sph.impermeability`).

With ``sph.integrator = "verlet"`` (one interaction a step, as DualSPHysics' floating bodies
under Verlet): forces at n → fluid load F_n, T_n; the grains advance dt from n with it; the fluid
takes its Verlet update; then step 5.

Buoyancy is not added: it comes out of the pressure on the boundary particles. Boundary
particles of two grains do not interact (the SPH passes gather over fluid neighbours only);
grains touch only through the DEM.
"""

from __future__ import annotations

import math

import numpy as np

from ..dem.rigid_motion import rotation_matrices, update_omega
from ..errors import InputError
from ..precision import INDEX, REAL
from ..sph import impermeability as imp
from ..sph.boundary import BoundaryParticles
from .covered_ghosts import covered_ghosts
from .grain_particles import sample_shell


class CoupledSystem:
    """A :class:`~sphidem.sph.FluidSystem` and a DEM (solver + state) stepped together."""

    def __init__(self, fluid, dem_solver, dem_state, n_layers: int, ghost_in_solid: str = "mirror",
                 tank_size=None, open_top: bool = True, lattice_pose=None, lattice: str = "body"):
        """``ghost_in_solid``: "mirror" or "particle", where an mDBC particle whose ghost node lies
        inside another solid interpolates (:mod:`sphidem.coupling.covered_ghosts`);
        ``tank_size``/``open_top``: the tank, for the grains' ghosts behind its walls;
        ``lattice_pose``: (x (G, 3), q (G, 4)), the initial poses at which each grain's boundary
        particles are sampled on the tank's lattice (None: the body-frame lattice per shape;
        :mod:`sphidem.coupling.grain_particles`); ``lattice``: the body-frame lattice's kind,
        ``sph.grain_lattice`` ("body"; "surface": each layer moved onto its level φ = (k + ½)dp;
        "fitted": fitted to each shape's extents; :func:`~sphidem.coupling.grain_particles.sample_shell`)."""
        if ghost_in_solid == "particle" and fluid.params.boundary == "mdbc" and not fluid.backend.ghost_particles:
            raise InputError("run", f"{fluid.backend.name!r} has no sph.ghost_in_solid = \"particle\" yet; use "
                             "\"mirror\" or run.backend = \"cpu\"", field="backend")
        self.fluid = fluid
        self.dem = dem_solver
        self.state = dem_state
        model = dem_solver.model
        dp = fluid.params.dp
        if lattice_pose is None:
            shells = [sample_shell(s, dp, n_layers, conform=lattice == "surface", fitted=lattice == "fitted")
                      for s in model.shapes]
        else:
            x0, rot0 = lattice_pose[0], rotation_matrices(np.asarray(lattice_pose[1], REAL))
        body_x, body_n, body_g, grain = [], [], [], []
        for g in range(model.n_grains):
            if lattice_pose is None:
                sh = shells[model.grain_shape[g]]
            else:
                sh = sample_shell(model.shapes[model.grain_shape[g]], dp, n_layers, x0[g], rot0[g])
            body_x.append(sh.x)
            body_n.append(sh.normal)
            body_g.append(sh.ghost)
            grain.append(np.full(len(sh.x), g, INDEX))
        self.body_x = np.ascontiguousarray(np.concatenate(body_x), REAL)
        self.body_n = np.ascontiguousarray(np.concatenate(body_n), REAL)
        self.body_g = np.ascontiguousarray(np.concatenate(body_g), REAL)
        grain = np.concatenate(grain)
        n = len(grain)
        n_walls = fluid.n_bound
        particles = BoundaryParticles(x=np.zeros((n, 3), REAL), v=np.zeros((n, 3), REAL),
                                      normal=np.zeros((n, 3), REAL), ghost=np.zeros((n, 3), REAL), body=grain)
        fluid.add_boundary_particles(particles)
        # where the k-th grain particle sits in the (cell-sorted) boundary arrays
        sys_index = np.empty(n, INDEX)
        ids = fluid.state.bound_id
        mask = ids >= n_walls
        sys_index[ids[mask] - n_walls] = np.nonzero(mask)[0]
        self.sys_index = sys_index
        self.grain_of = grain
        self.n_grain_particles = n
        self.load_force = np.zeros((model.n_grains, 3), REAL)
        self.load_torque = np.zeros((model.n_grains, 3), REAL)
        self.ghost_in_solid = ghost_in_solid if fluid.params.boundary == "mdbc" else "mirror"
        self.tank_size, self.open_top = tank_size, open_top
        bound = fluid.state.bound
        walls = np.nonzero(bound.body < 0)[0]
        self.wall_index = walls
        self.wall_ghost = bound.ghost[walls].copy()
        self.covered = np.zeros(len(bound), bool)
        self.layout = (self.sys_index, self.grain_of, self.body_x, self.body_n, self.body_g)
        self.place_particles()

    # ------------------------------------------------------------------ grains → fluid
    def place_particles(self) -> None:
        """Boundary particles at the grains' current poses, with the rigid velocity."""
        s = self.state
        rot = rotation_matrices(s.q)
        self.fluid.backend.place_grains(self.layout, s.x, rot, s.v, s.omega)
        if self.ghost_in_solid == "particle":  # backends with ghost_particles: their host arrays are the live ones
            b = self.fluid.state.bound
            b.ghost[self.wall_index] = self.wall_ghost
            model = self.dem.model
            self.covered = covered_ghosts(b.ghost, b.body, s.x, rot, model.shapes, model.grain_shape,
                                          model.grain_radius, self.tank_size, self.open_top)
            b.ghost[self.covered] = b.x[self.covered]

    # ------------------------------------------------------------------ fluid → grains
    def fluid_loads(self):
        """Fluid force (G, 3) N and torque about each centre (G, 3) N·m from the last forces."""
        return self.fluid.body_loads(self.state.x)

    def advance_grains(self, dt: float) -> None:
        """DEM sub-steps covering dt with the current fluid load held."""
        if dt <= 0.0:
            return
        n_sub = max(1, int(math.ceil(dt / self.dem.dt - 1e-9)))
        self.dem.advance(self.state, dt / n_sub, n_sub, self.load_force, self.load_torque)

    def step(self) -> float:
        """One coupled step (the module's steps 1-5, or its Verlet step); returns dt (s)."""
        f = self.fluid
        f.begin_step()
        self.place_particles()  # the grains at n (as left by the last step, or set since)
        if f.verlet:
            forces, dt = f.verlet_forces()
            self.load_force, self.load_torque = self.fluid_loads()
            self.advance_grains(dt)
            f.verlet_update(forces, dt)
        else:
            dt = f.predictor()
            self._symplectic(dt)
        f.end_step(dt)
        if f.params.impermeable:
            self.impermeable_solids()  # 5
        self.place_particles()
        return dt

    def _symplectic(self, dt) -> None:
        """Steps 1-4 after the predictor's forces (dt from them)."""
        f = self.fluid
        self.load_force, self.load_torque = self.fluid_loads()  # 1: forces at n
        at_n = self.state.copy()
        self.advance_grains(0.5 * dt)  # 2: grains to n + ½
        self.place_particles()
        f.corrector(dt)
        self.load_force, self.load_torque = self.fluid_loads()  # 3: forces at n + ½
        self.state.restore(at_n)
        self.advance_grains(dt)  # 4: grains from n to n + 1

    def impermeable_solids(self) -> bool:
        """Fluid particles inside a grain (φ > 0) or behind a tank wall back onto the surface, their
        inward velocity relative to it removed (:func:`sphidem.sph.impermeability.solid_surfaces`);
        the momentum they lose to a grain, m Δv, goes to the grain as an impulse (and its moment
        about the centre), so that the pair conserves momentum. Returns whether any particle
        was moved."""
        f, s, model = self.fluid, self.state, self.dem.model
        if f.n_fluid == 0 or model.n_grains == 0:
            return f.impermeable_walls()
        bins = imp.GrainBins(s.x, model.grain_radius)
        walls, loads = f.backend.solid_surfaces(model, s.x, s.v, s.omega, rotation_matrices(s.q), bins)
        if loads is None:
            return walls
        free = ~model.grain_fixed
        s.v[free] += loads[free, :3] / model.grain_mass[free, None]
        s.L[free] += loads[free, 3:]
        update_omega(s.q, s.L, model.grain_inertia, s.omega)
        return True
