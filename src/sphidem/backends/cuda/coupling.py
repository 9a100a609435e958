"""The coupled SPH–iDEM step with the fluid and the grains on a GPU: :class:`CudaCoupledSystem`.

The fluid (:class:`~sphidem.backends.cuda.fluid.CudaFluidSystem`) and everything that touches
its particles run on the device: the grains' boundary particles placed by the rigid transform of
their poses, the fluid load per grain (a reduction in fixed chunks, summed on the host in chunk
order), and the impermeability of grains and walls with its tally and the impulse each grain
takes. The DEM sub-steps run on the device too when the solver is a
:class:`~sphidem.backends.cuda.dem.CudaDemSolver` (as :class:`sphidem.run.simulation.Run` makes it
for ``run.backend = "cuda"``): its contact springs stay there, and per SPH step the poses (a few
numbers per grain) cross a few times and the loads come back, a few kB.
"""

import numpy as np
from numba import cuda

from ...coupling.coupled_step import CoupledSystem
from ...dem.rigid_motion import rotation_matrices, update_omega
from ...errors import InputError
from ...precision import INDEX, REAL
from ...sph import impermeability as imp
from . import kernels as K
from .cells import CHUNKS, THREADS, blocks
from .fluid import _max

class CudaCoupledSystem(CoupledSystem):
    """:class:`~sphidem.coupling.coupled_step.CoupledSystem` on a CudaFluidSystem."""

    def __init__(self, fluid, dem_solver, dem_state, n_layers, ghost_in_solid="mirror", **kw):
        if ghost_in_solid == "particle" and fluid.params.boundary == "mdbc":
            raise InputError("run", "'cuda' has no sph.ghost_in_solid = \"particle\" yet; use \"mirror\" or "
                             "run.backend = \"cpu\"", field="backend")
        model = dem_solver.model
        self._d_shapes = {k: cuda.to_device(np.ascontiguousarray(v)) for k, v in
                          (("shape_of", model.grain_shape.astype(INDEX)), ("radius", model.grain_radius.astype(REAL)),
                           ("phi_flat", model.phi_flat), ("phi_start", model.phi_start),
                           ("phi_dims", model.phi_dims), ("phi_origin", model.phi_origin),
                           ("phi_inv_h", model.phi_inv_h))}
        super().__init__(fluid, dem_solver, dem_state, n_layers, ghost_in_solid=ghost_in_solid, **kw)

    # ------------------------------------------------------------------ grains → fluid
    def _pose(self):
        s = self.state
        return [cuda.to_device(np.ascontiguousarray(a, REAL)) for a in (s.x, rotation_matrices(s.q), s.v, s.omega)]

    def place_particles(self) -> None:
        """The grains' boundary particles at their current poses, on the device."""
        f = self.fluid
        if not hasattr(self, "_d_body"):
            self._d_body = [cuda.to_device(np.ascontiguousarray(a)) for a in
                            (self.sys_index, self.grain_of, self.body_x, self.body_n, self.body_g)]
        gx, rot, gv, gw = self._pose()
        n = self.n_grain_particles
        K.place[blocks(n), THREADS](*self._d_body, gx, rot, gv, gw, f._d_bx, f._d_bv, f._d_bnormal, f._d_bghost)
        f.boundary_moved()

    # ------------------------------------------------------------------ fluid → grains
    def impermeable_solids(self) -> bool:
        """:meth:`CoupledSystem.impermeable_solids` on the device."""
        f, s, model = self.fluid, self.state, self.dem.model
        n = f.n_fluid
        if n == 0 or model.n_grains == 0:
            return f.impermeable_walls()
        d, sh = f._d, self._d_shapes
        bufs = getattr(self, "_imp_dev", None)
        if bufs is None or bufs[0].shape[0] != n:
            bufs = self._imp_dev = (cuda.device_array((n, 3), REAL), cuda.device_array((n, 3), INDEX),
                                    cuda.device_array((n, 3, 3), REAL), cuda.device_array(n, REAL),
                                    cuda.device_array((n, 3), REAL))
        depth, who, dv, wall_depth, wall_dv = bufs
        bins = imp.GrainBins(s.x, model.grain_radius)
        gx, rot, gv, gw = self._pose()
        up = [cuda.to_device(np.ascontiguousarray(a)) for a in (bins.lo, bins.dims, bins.start, bins.order)]
        size = np.asarray(self.tank_size if self.tank_size is not None else np.zeros(3), REAL)
        K.solid_surfaces[blocks(n), THREADS](d["fluid_x"], d["fluid_v"], gx, gv, gw, rot, sh["shape_of"], sh["radius"],
                                             sh["phi_flat"], sh["phi_start"], sh["phi_dims"], sh["phi_origin"],
                                             sh["phi_inv_h"], up[0], float(bins.cell), up[1], up[2], up[3],
                                             self.tank_size is not None, cuda.to_device(size), bool(self.open_top),
                                             imp.MARGIN * f.params.dp, f.params.dp, depth, who, dv, wall_depth,
                                             wall_dv)
        f._mark_stale()
        walls = f._tally_walls(wall_depth, wall_dv)
        g = model.n_grains
        buf = cuda.to_device(np.zeros((CHUNKS, g, 6), REAL))
        stats = cuda.to_device(np.zeros((CHUNKS, 7), REAL))
        K.grain_corrections[blocks(CHUNKS), THREADS](d["fluid_x"], d["fluid_rho"], float(f.fluid_mass), gx, depth,
                                                      who, dv, buf, stats)
        st = np.zeros(7, REAL)
        for row in stats.copy_to_host():
            st += row
        if st[6] == 0.0:  # no particle met a grain
            return walls
        c = f.penetration
        c["grain_corrections"] += float(st[0])
        c["grain_volume"] += float(st[1])
        c["grain_impulse"] += float(st[2])
        for a, k in enumerate("xyz"):
            c[f"grain_impulse_{k}"] += float(st[3 + a])
        c["max_depth"] = max(c["max_depth"], float(_max(depth.reshape(3 * n), init=0.0)))
        tot = np.zeros((g, 6), REAL)
        for part in buf.copy_to_host():
            tot += part
        free = ~model.grain_fixed
        s.v[free] += tot[free, :3] / model.grain_mass[free, None]
        s.L[free] += tot[free, 3:]
        update_omega(s.q, s.L, model.grain_inertia, s.omega)
        return True
