"""The fluid on a GPU: :class:`CudaFluid`, the backend whose arrays live on the device.

It has the operations of :class:`~sphidem.backends.cpu.fluid.CpuFluid` (the module text there
lists them), with kernels of :mod:`.kernels` for each: cell lists, mDBC, the fluid and boundary
passes, the DBC walls' rate, the time step's maxima, the symplectic and Verlet updates, the tank's planes
and the grains' impermeability, the NaN guard, the grains' boundary particles and the fluid load
per grain. Per step only a few scalars come back (the time step's three maxima, the guard's
count, the corrections' count). The state is a :class:`~.state.DeviceFluidState` (host copies
when read); exclusions and a restored checkpoint (:meth:`CudaFluid.load`) go through the host.
"""

from __future__ import annotations

import numpy as np
from numba import cuda

from ...precision import INDEX, REAL
from ...sph import impermeability as imp
from ...sph.integrator import time_step_from_maxima
from ..fluid_base import FluidBackend
from . import kernels as K
from .cells import CHUNKS, THREADS, blocks, build_cell_list
from .state import DeviceFluidState

_max = cuda.reduce(lambda a, b: max(a, b))
_sum = cuda.reduce(lambda a, b: a + b)


class CudaFluid(FluidBackend):
    """The CUDA fluid backend (``run.backend = "cuda"``): the operations of
    :class:`~sphidem.backends.cpu.fluid.CpuFluid` on device arrays, the same results up to
    round-off (the pair sums run in one order per particle instead of the CPU's vector lanes)."""

    name = "cuda"
    ghost_particles = False  # no sph.ghost_in_solid = "particle" yet: stops at set-up with the field named

    def __init__(self, model, state):
        self.model = model
        self.parallel = True  # the CPU's thread choice; nothing to choose here
        self._bufs = {}
        self._uploads = {}
        self.state = DeviceFluidState.of(state)
        md = model
        self._d_origin = cuda.to_device(np.ascontiguousarray(md.grid.origin, REAL))
        self._d_dims = cuda.to_device(np.ascontiguousarray(md.grid.dims4, INDEX))
        self._d_lo = cuda.to_device(np.ascontiguousarray(md.domain_lo, REAL))
        self._d_hi = cuda.to_device(np.ascontiguousarray(md.domain_hi, REAL))
        self._d_size = cuda.to_device(np.ascontiguousarray(md.tank_box, REAL))
        self.boundary_changed()

    # ------------------------------------------------------------------ device bookkeeping
    @property
    def _d(self) -> dict:
        return self.state.dev

    def _buf(self, name, shape, dtype=REAL):
        """A scratch device array kept between steps (reallocated when the shape changes)."""
        a = self._bufs.get(name)
        if a is None or a.shape != tuple(np.atleast_1d(shape)) or a.dtype != np.dtype(dtype):
            a = self._bufs[name] = cuda.device_array(shape, dtype)
        return a

    def _upload(self, key, arrays, owner=None):
        """Device copies of the host arrays ``arrays()`` that do not change, made once per ``key``
        and ``owner`` (an object whose data they are: held here, so its id is not reused)."""
        hit = self._uploads.get((key, id(owner)))
        if hit is None:
            hit = self._uploads[(key, id(owner))] = (owner, [cuda.to_device(np.ascontiguousarray(a))
                                                            for a in arrays()])
        return hit[1]

    # ------------------------------------------------------------------ the state
    def load(self, state) -> None:
        """Take ``state`` (host arrays, e.g. from a checkpoint) as the state, on the device."""
        self.state = DeviceFluidState.of(state)
        self.boundary_changed()

    def boundary_changed(self) -> None:
        super().boundary_changed()
        self._d_targets = cuda.to_device(np.ascontiguousarray(self.acc_targets, INDEX))
        self._d_bound_list = None

    def boundary_moved(self) -> None:
        """The bodies' boundary particles were moved on the device: the host copy is stale and
        the cell list is rebuilt at the next force evaluation."""
        self.state.bound_moved()
        self._d_bound_list = None

    def resort(self) -> None:
        """Re-order the fluid arrays by cell on the device."""
        d = self._d
        n = self.n_fluid
        if n == 0:
            return
        _, order = build_cell_list(d["fluid_x"], self.model.grid, self._d_origin, self._d_dims)
        rows = ("fluid_x", "fluid_v", "fluid_acc", "fluid_v_prev")
        for name in rows:
            out = cuda.device_array((n, 3), REAL)
            K.gather_rows[blocks(n), THREADS](d[name], order, out)
            d[name] = out
        columns = (("fluid_rho", REAL), ("fluid_id", INDEX), ("fluid_rho_prev", REAL))
        for name, dtype in columns:
            out = cuda.device_array(n, dtype)
            K.gather[blocks(n), THREADS](d[name], order, out)
            d[name] = out
        self.state.mark_stale(*rows, *(name for name, _ in columns))

    # ------------------------------------------------------------------ the step
    def current(self):
        """The live device (r, v, ρ, ρ_b)."""
        d = self._d
        return d["fluid_x"], d["fluid_v"], d["fluid_rho"], d["bound_rho"]

    def at_n(self):
        """Device copies of (r, v, ρ, ρ_b) into buffers kept between steps."""
        n, m = self.n_fluid, self.n_bound
        at_n = (self._buf("x0", (n, 3)), self._buf("v0", (n, 3)), self._buf("rho_n", n), self._buf("brho_n", m))
        for buf, live in zip(at_n, self.current()):
            if buf.size:
                buf.copy_to_device(live)
        return at_n

    def forces(self, fx, fv, frho, brho, ghosts=True):
        """One interaction on device arrays: returns device (acc, dρ/dt, boundary dρ/dt, visc);
        with mDBC and ``ghosts`` ``brho`` is overwritten by the ghost-node densities (as on the
        CPU); without, ``brho`` and the wet flags are used as they are."""
        md, d = self.model, self._d
        p, g = md.params, md.grid
        n = fx.shape[0]
        m = self.n_bound
        bn, bm = blocks(n), blocks(m)
        f_start, f_order = build_cell_list(fx, g, self._d_origin, self._d_dims)
        if self._d_bound_list is None:
            self._d_bound_list = build_cell_list(d["bx"], g, self._d_origin, self._d_dims)
        b_start, b_order = self._d_bound_list
        gx, gy, gz = (float(c) for c in md.gravity)
        origin, dims = self._d_origin, self._d_dims
        fp = self._buf("fp", n)
        K.pressure[bn, THREADS](frho, p.rho0, md.b_tait, p.p_min, fp)
        fcol = self._buf("fcol", (8, n))
        K.pack[bn, THREADS](fx, fv, frho, fp, f_order, fcol)
        wet = d["bound_wet"]
        if p.boundary == "mdbc" and ghosts:
            K.mdbc_state[bm, THREADS](d["bx"], d["bghost"], fcol, md.fluid_mass, origin, g.inv_cell, dims, f_start,
                                      md.h, md.a_d, p.rho0, p.mdbc_det_limit, gx, gy, gz, md.c0, True, brho, wet)
        bp = self._buf("bp", m)
        K.pressure[bm, THREADS](brho, p.rho0, md.b_tait, p.p_min, bp)
        bcol = self._buf("bcol", (8, m))
        K.pack[bm, THREADS](d["bx"], d["bv"], brho, bp, b_order, bcol)
        wet_sorted = self._buf("wet_sorted", m)
        K.gather[bm, THREADS](wet, b_order, wet_sorted)
        acc = self._buf("acc", (n, 3))
        drho = self._buf("drho", n)
        visc = self._buf("visc", n)
        p_wet = md.p_wet
        mixed = p.precision == "mixed"
        fluid_pass, dbc_rates, boundary_pass = ((K.fluid_pass_mixed, K.dbc_rates_mixed, K.boundary_pass_mixed)
                                                if mixed else (K.fluid_pass, K.dbc_rates, K.boundary_pass))
        fluid_pass[bn, THREADS](fcol, f_order, md.fluid_mass, bcol, wet_sorted, p_wet, md.bound_mass, origin,
                                g.inv_cell, dims, f_start, b_start, md.h, md.a_d, md.eta2, p.alpha, md.c0, p.nu,
                                p.delta, p.rho0, md.b_tait, gx, gy, gz, acc, drho, visc, self._buf("no_walls", 0))
        bdrho = self._buf("bdrho", m)
        if md.dbc and m > 0:
            dbc_rates[bm, THREADS](d["bx"], d["bv"], brho, fcol, md.fluid_mass, origin, g.inv_cell, dims, f_start,
                                   md.h, md.a_d, bdrho)
        nt = self._d_targets.shape[0]
        if nt:
            boundary_pass[blocks(nt), THREADS](self._d_targets, d["bx"], d["bv"], brho, bp, wet, p_wet, fcol,
                                               md.fluid_mass, origin, g.inv_cell, dims, f_start, md.h, md.a_d,
                                               md.eta2, p.alpha, md.c0, p.nu, d["bound_acc"])
        self.state.mark_stale("bound_acc", "bound_wet", *(() if md.dbc else ("bound_rho",)))
        return acc, drho, bdrho, visc

    def time_step(self, acc, v, visc) -> float:
        """The time step (s) from the device maxima of |a|², |v|² and the viscous rate."""
        md = self.model
        n = acc.shape[0]
        if n == 0:
            return md.params.cfl * md.h / md.c0
        a2 = self._buf("a2", n)
        v2 = self._buf("v2", n)
        K.squares[blocks(n), THREADS](acc, v, a2, v2)
        return time_step_from_maxima(md.h, md.params.cfl, md.c0, _max(a2, init=0.0), _max(v2, init=0.0),
                                     _max(visc, init=0.0))

    def predictor_update(self, at_n, acc, drho, bdrho, half) -> None:
        """The state to n + ½ on the device (``half`` = ½dt)."""
        d, md = self._d, self.model
        x0, v0, rho_n, brho_n = at_n
        K.predictor[blocks(self.n_fluid), THREADS](x0, v0, rho_n, acc, drho, half, d["fluid_x"], d["fluid_v"],
                                                   d["fluid_rho"])
        if md.dbc and self.n_bound:
            K.wall_predictor[blocks(self.n_bound), THREADS](brho_n, bdrho, half, md.params.rho0, d["bound_rho"])
        self.state.mark_stale()

    def corrector_update(self, at_n, acc, drho, bdrho, dt) -> None:
        """The state to n + 1 on the device; ``acc`` kept as ``fluid_acc``."""
        d, md = self._d, self.model
        x0, v0, rho_n, brho_n = at_n
        K.corrector[blocks(self.n_fluid), THREADS](x0, v0, rho_n, acc, drho, dt, d["fluid_x"], d["fluid_v"],
                                                   d["fluid_rho"])
        if md.dbc and self.n_bound:
            K.wall_corrector[blocks(self.n_bound), THREADS](brho_n, bdrho, dt, md.params.rho0, d["bound_rho"])
        d["fluid_acc"].copy_to_device(acc)
        self.state.mark_stale()

    def verlet_update(self, acc, drho, bdrho, dt, euler) -> None:
        """The Verlet step to n + 1 on the device; ``acc`` kept as ``fluid_acc``."""
        d, md = self._d, self.model
        K.verlet[blocks(self.n_fluid), THREADS](d["fluid_v_prev"], d["fluid_rho_prev"], acc, drho, dt, bool(euler),
                                                d["fluid_x"], d["fluid_v"], d["fluid_rho"])
        if md.dbc and self.n_bound:
            K.wall_verlet[blocks(self.n_bound), THREADS](d["bound_rho_prev"], bdrho, dt, bool(euler), md.params.rho0,
                                                         d["bound_rho"])
        d["fluid_acc"].copy_to_device(acc)
        self.state.mark_stale()

    def _velocity_before(self):
        """With the Verlet step, a device copy of v before a correction."""
        if self.model.params.integrator != "verlet" or self.n_fluid == 0:
            return None
        buf = self._buf("v_before", (self.n_fluid, 3))
        buf.copy_to_device(self._d["fluid_v"])
        return buf

    def _keep_velocity_change(self, v_before) -> None:
        """The velocity changes made since ``v_before`` given to v^{n−1} too (Verlet)."""
        if v_before is not None:
            d = self._d
            K.velocity_change[blocks(self.n_fluid), THREADS](v_before, d["fluid_v"], d["fluid_v_prev"])
            self.state.mark_stale("fluid_v_prev")

    def tank_planes(self) -> bool:
        """The tank's planes on the device (:func:`sphidem.sph.impermeability.tank_planes`), with the
        corrections added to ``penetration`` as on the CPU."""
        d, md = self._d, self.model
        n = self.n_fluid
        depth, dv = self._buf("imp_depth", n), self._buf("imp_dv", (n, 3))
        v_before = self._velocity_before()
        K.tank_planes[blocks(n), THREADS](d["fluid_x"], d["fluid_v"], self._d_size, bool(md.open_top),
                                          imp.MARGIN * md.params.dp, depth, dv)
        self._keep_velocity_change(v_before)
        self.state.mark_stale("fluid_x", "fluid_v")
        return self._tally_walls(depth, dv)

    def _tally_walls(self, depth, dv):
        """Add the corrections against the walls (device ``depth`` (N,), ``dv`` (N, 3)) to
        ``penetration`` (:func:`sphidem.sph.impermeability.tally`); returns whether there were any."""
        n = depth.shape[0]
        out = [self._buf(f"imp_{k}", n) for k in ("hit", "volume", "impulse")]
        K.corrections[blocks(n), THREADS](depth, dv, self.model.fluid_mass, self._d["fluid_rho"], *out)
        hits = _sum(out[0], init=0.0)
        if hits == 0.0:
            return False
        c = self.state.penetration
        c["wall_corrections"] += float(hits)
        c["wall_volume"] += float(_sum(out[1], init=0.0))
        c["wall_impulse"] += float(_sum(out[2], init=0.0))
        c["max_depth"] = max(c["max_depth"], float(_max(depth, init=0.0)))
        return True

    def _tally_slides(self, slide):
        """Add the moves along slab lenses (device ``slide`` (N,) m) to ``penetration``."""
        distance = _sum(slide, init=0.0)
        if distance == 0.0:
            return
        n = slide.shape[0]
        moved = self._buf("imp_moved", n)
        K.positive[blocks(n), THREADS](slide, moved)
        c = self.state.penetration
        c["lens_moves"] += float(_sum(moved, init=0.0))
        c["lens_distance"] += float(distance)
        c["lens_longest"] = max(c["lens_longest"], float(_max(slide, init=0.0)))

    def all_finite(self) -> bool:
        """The NaN guard on the device; the host copies are refreshed when it fails (to name the
        particles)."""
        d = self._d
        n, m = self.n_fluid, self.n_bound
        bad = 0.0
        if n:
            flag = self._buf("flag", n)
            K.not_finite[blocks(n), THREADS](d["fluid_x"], d["fluid_v"], d["fluid_rho"], flag)
            bad += _sum(flag, init=0.0)
        if m:
            bflag = self._buf("bflag", m)
            K.not_finite_1d[blocks(m), THREADS](d["bound_rho"], bflag)
            bad += _sum(bflag, init=0.0)
        if bad:
            self.state.mark_stale()
        return not bad

    # ------------------------------------------------------------------ guards and coupling
    def outliers(self, size, open_top, tol, rho_lo, rho_hi):
        """The exclusion test on the device; the masks come back only when a particle is flagged."""
        n = self.n_fluid
        if n == 0:
            return None, None
        d = self._d
        out, dense, flag = self._buf("out", n, np.bool_), self._buf("dense", n, np.bool_), self._buf("flag", n)
        key = ("size",) + tuple(float(v) for v in size)
        (d_size,) = self._upload(key, lambda: (np.asarray(key[1:], REAL),))
        K.outliers[blocks(n), THREADS](d["fluid_x"], d["fluid_rho"], self._d_lo, self._d_hi, d_size, bool(open_top),
                                       tol, rho_lo, rho_hi, out, dense, flag)
        if _sum(flag, init=0.0) == 0.0:
            return None, None
        return out.copy_to_host(), dense.copy_to_host()

    def body_loads(self, centres):
        """Fluid force and torque on bodies 0..B−1 about ``centres`` (B,3): (F, T), from the
        boundary particles' accelerations on the device, in fixed chunks summed in chunk order."""
        d = self._d
        centres = np.ascontiguousarray(centres, REAL).reshape(-1, 3)
        buf = cuda.to_device(np.zeros((CHUNKS, centres.shape[0], 6), REAL))
        K.force_torque[blocks(CHUNKS), THREADS](self._d_targets, d["bx"], d["bound_acc"], float(self.model.bound_mass),
                                                 d["bbody"], cuda.to_device(centres), buf)
        tot = np.zeros((centres.shape[0], 6), REAL)
        for part in buf.copy_to_host():
            tot += part
        return tot[:, :3].copy(), tot[:, 3:].copy()

    @staticmethod
    def _poses(*arrays):
        return [cuda.to_device(np.ascontiguousarray(a, REAL)) for a in arrays]

    def place_grains(self, layout, gx, rot, gv, gw) -> None:
        """The grains' boundary particles at their poses, on the device (the poses go up)."""
        d = self._d
        body = self._upload("layout", lambda: layout, layout)
        n = layout[0].shape[0]
        K.place[blocks(n), THREADS](*body, *self._poses(gx, rot, gv, gw), d["bx"], d["bv"], d["bnormal"], d["bghost"])
        self.boundary_moved()

    def solid_surfaces(self, dem_model, gx, gv, gw, rot, bins):
        """:meth:`CpuFluid.solid_surfaces <sphidem.backends.cpu.fluid.CpuFluid.solid_surfaces>` on
        the device: the tally and the impulses per grain are reductions in fixed chunks."""
        d, md, m = self._d, self.model, dem_model
        n = self.n_fluid
        bufs = (self._buf("s_depth", (n, 3)), self._buf("s_who", (n, 3), INDEX), self._buf("s_dv", (n, 3, 3)),
                self._buf("s_wall_depth", n), self._buf("s_wall_dv", (n, 3)), self._buf("s_slide", n))
        depth, who, dv, wall_depth, wall_dv, slide = bufs
        sh = self._upload("shapes", lambda: (m.grain_shape.astype(INDEX), m.grain_radius.astype(REAL), m.phi_flat,
                                             m.phi_start, m.phi_dims, m.phi_origin, m.phi_inv_h), m)
        d_gx, d_rot, d_gv, d_gw = self._poses(gx, rot, gv, gw)
        up = [cuda.to_device(np.ascontiguousarray(a)) for a in (bins.lo, bins.dims, bins.start, bins.order)]
        dp = md.params.dp
        v_before = self._velocity_before()
        K.solid_surfaces[blocks(n), THREADS](d["fluid_x"], d["fluid_v"], d_gx, d_gv, d_gw, d_rot, *sh, up[0],
                                             float(bins.cell), up[1], up[2], up[3], md.tank_size is not None,
                                             self._d_size, bool(md.open_top), imp.MARGIN * dp, dp, depth, who, dv,
                                             wall_depth, wall_dv, slide)
        self._keep_velocity_change(v_before)
        self.state.mark_stale("fluid_x", "fluid_v")
        walls = self._tally_walls(wall_depth, wall_dv)
        self._tally_slides(slide)
        g = m.n_grains
        buf = cuda.to_device(np.zeros((CHUNKS, g, 6), REAL))
        stats = cuda.to_device(np.zeros((CHUNKS, 7), REAL))
        K.grain_corrections[blocks(CHUNKS), THREADS](d["fluid_x"], d["fluid_rho"], float(md.fluid_mass), d_gx, depth,
                                                      who, dv, buf, stats)
        st = np.zeros(7, REAL)
        for row in stats.copy_to_host():
            st += row
        if st[6] == 0.0:  # no particle met a grain
            return walls, None
        c = self.state.penetration
        c["grain_corrections"] += float(st[0])
        c["grain_volume"] += float(st[1])
        c["grain_impulse"] += float(st[2])
        for a, k in enumerate("xyz"):
            c[f"grain_impulse_{k}"] += float(st[3 + a])
        c["max_depth"] = max(c["max_depth"], float(_max(depth.reshape(3 * n), init=0.0)))
        loads = np.zeros((g, 6), REAL)
        for part in buf.copy_to_host():
            loads += part
        return walls, loads
