"""The fluid on a GPU: :class:`CudaFluidSystem`, a FluidSystem whose state lives on the device.

The step (cell lists, mDBC, the fluid and boundary passes, the DBC walls' rate, the time step,
the symplectic updates, the tank's impermeable planes, the NaN guard) runs in the kernels of
:mod:`.kernels`; per step only a few scalars come back (the time step's three maxima, the guard's
count, the corrections' count). The state arrays (``fluid_x``, ``fluid_v``, ``fluid_rho``,
``fluid_acc``, ``fluid_id``, ``bound_rho``, ``bound_acc``) are copied to the host when host code
reads them (outputs, probes, guards, checkpoints), once per step at most, and to the device when
host code sets them (exclusions, a resume). Host code must not change them in place.

Bodies (grains) move their boundary particles on the device (:mod:`.coupling`); the host's
``bound`` is then copied back when read.
"""

import numpy as np
from numba import cuda

from ...precision import INDEX, REAL
from ...sph import impermeability as imp
from ...sph.integrator import time_step_from_maxima
from ...sph.system import FluidSystem
from . import kernels as K
from .cells import CHUNKS, THREADS, blocks, build_cell_list

STATE = ("fluid_x", "fluid_v", "fluid_rho", "fluid_acc", "fluid_id", "bound_rho", "bound_acc")
"""The FluidSystem arrays held on the device."""

_max = cuda.reduce(lambda a, b: max(a, b))
_sum = cuda.reduce(lambda a, b: a + b)


class _OnDevice:
    """A state array of :class:`CudaFluidSystem`: on the device once the system is built; a host
    read copies it back (once per change), a host assignment copies it to the device."""

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        d = obj.__dict__
        host = d.setdefault("_host", {})
        dev = d.get("_dev")
        if dev is not None and self.name in d["_stale"]:
            host[self.name] = dev[self.name].copy_to_host()
            d["_stale"].discard(self.name)
        return host.get(self.name)

    def __set__(self, obj, value):
        d = obj.__dict__
        d.setdefault("_host", {})[self.name] = value
        d.setdefault("_stale", set()).discard(self.name)
        if d.get("_dev") is not None and value is not None:
            d["_dev"][self.name] = cuda.to_device(np.ascontiguousarray(value))


class CudaFluidSystem(FluidSystem):
    """:class:`~sphidem.sph.system.FluidSystem` stepped on a CUDA device (``run.backend = "cuda"``).

    The same parameters, the same results up to round-off (the pair sums run in one order per
    particle instead of the CPU's vector lanes); see the module text for what stays on the host.
    """

    fluid_x = _OnDevice()
    fluid_v = _OnDevice()
    fluid_rho = _OnDevice()
    fluid_acc = _OnDevice()
    fluid_id = _OnDevice()
    bound_rho = _OnDevice()
    bound_acc = _OnDevice()

    @property
    def bound(self):
        d = self.__dict__
        if d.get("_bound_stale"):
            b = d["_bound"]
            for name, dev in (("x", self._d_bx), ("v", self._d_bv), ("normal", self._d_bnormal),
                              ("ghost", self._d_bghost)):
                setattr(b, name, dev.copy_to_host())
            d["_bound_stale"] = False
        return d["_bound"]

    @bound.setter
    def bound(self, value):
        self.__dict__["_bound"] = value
        self.__dict__["_bound_stale"] = False
        if self.__dict__.get("_dev") is not None:
            self._upload_boundary()

    def __post_init__(self):
        super().__post_init__()
        self._bufs = {}
        dev = {}
        for name in STATE:
            dev[name] = cuda.to_device(np.ascontiguousarray(self.__dict__["_host"][name]))
        self.__dict__["_dev"] = dev
        self.__dict__["_stale"] = set()
        g = self.grid
        self._d_origin = cuda.to_device(np.ascontiguousarray(g.origin, REAL))
        self._d_dims = cuda.to_device(np.ascontiguousarray(g.dims4, INDEX))
        self._d_lo = cuda.to_device(np.ascontiguousarray(self.domain_lo, REAL))
        self._d_hi = cuda.to_device(np.ascontiguousarray(self.domain_hi, REAL))
        self._d_size = cuda.to_device(np.ascontiguousarray(self.tank_size if self.tank_size is not None
                                                           else np.zeros(3), REAL))
        self._upload_boundary()

    # ------------------------------------------------------------------ device bookkeeping
    def _upload_boundary(self):
        b = self.bound
        self._d_bx = cuda.to_device(np.ascontiguousarray(b.x, REAL))
        self._d_bv = cuda.to_device(np.ascontiguousarray(b.v, REAL))
        self._d_bghost = cuda.to_device(np.ascontiguousarray(b.ghost, REAL))
        self._d_bnormal = cuda.to_device(np.ascontiguousarray(b.normal, REAL))
        self._d_bbody = cuda.to_device(np.ascontiguousarray(b.body, INDEX))
        self._has_bodies = bool(np.any(b.body >= 0))
        self._d_wet = cuda.to_device(np.ones(len(b), REAL))  # DBC: all wet; mDBC overwrites
        self._d_bound_list = None
        targets = getattr(self, "_acc_targets", np.zeros(0, INDEX))
        self._d_targets = cuda.to_device(np.ascontiguousarray(targets, INDEX))

    def _sort_boundary(self):
        super()._sort_boundary()
        if self.__dict__.get("_dev") is not None:
            self._upload_boundary()

    def boundary_moved(self):
        """The bodies' boundary particles were moved on the device: the host copy is stale and
        the cell list is rebuilt at the next force evaluation."""
        self.__dict__["_bound_stale"] = True
        self._d_bound_list = None

    def body_loads(self, centres):
        """Fluid force and torque on bodies 0..B−1 about ``centres`` (B,3): (F, T), from the
        boundary particles' accelerations on the device."""
        centres = np.ascontiguousarray(centres, REAL).reshape(-1, 3)
        buf = cuda.to_device(np.zeros((CHUNKS, centres.shape[0], 6), REAL))
        K.force_torque[blocks(CHUNKS), THREADS](self._d_targets, self._d_bx, self._d["bound_acc"],
                                                 float(self.bound_mass), self._d_bbody, cuda.to_device(centres), buf)
        tot = np.zeros((centres.shape[0], 6), REAL)
        for part in buf.copy_to_host():
            tot += part
        return tot[:, :3].copy(), tot[:, 3:].copy()

    def _buf(self, name, shape, dtype=REAL):
        """A scratch device array kept between steps (reallocated when the shape changes)."""
        a = self._bufs.get(name)
        if a is None or a.shape != tuple(np.atleast_1d(shape)):
            a = self._bufs[name] = cuda.device_array(shape, dtype)
        return a

    def _mark_stale(self):
        self.__dict__["_stale"].update(STATE)

    @property
    def _d(self):
        return self.__dict__["_dev"]

    @property
    def n_fluid(self):
        dev = self.__dict__.get("_dev")
        return dev["fluid_x"].shape[0] if dev is not None else super().n_fluid

    @property
    def n_bound(self):
        # from the device's array: reading ``bound`` would copy it back after the grains moved
        return self._d_bx.shape[0] if "_d_bx" in self.__dict__ else len(self.__dict__["_bound"])

    # ------------------------------------------------------------------ the step
    def resort_fluid(self):
        """Re-order the fluid arrays by cell on the device."""
        d = self._d
        n = self.n_fluid
        if n == 0:
            return
        _, order = build_cell_list(d["fluid_x"], self.grid, self._d_origin, self._d_dims)
        for name in ("fluid_x", "fluid_v", "fluid_acc"):
            out = cuda.device_array((n, 3), REAL)
            K.gather_rows[blocks(n), THREADS](d[name], order, out)
            d[name] = out
        for name, dtype in (("fluid_rho", REAL), ("fluid_id", INDEX)):
            out = cuda.device_array(n, dtype)
            K.gather[blocks(n), THREADS](d[name], order, out)
            d[name] = out
        self._mark_stale()

    def forces(self, fx, fv, frho, brho):
        """One interaction on device arrays: returns device (acc, dρ/dt, boundary dρ/dt, visc);
        with mDBC ``brho`` is overwritten by the ghost-node densities (as on the CPU)."""
        p = self.params
        g = self.grid
        n = fx.shape[0]
        m = self.n_bound
        bn, bm = blocks(n), blocks(m)
        f_start, f_order = build_cell_list(fx, g, self._d_origin, self._d_dims)
        if self._d_bound_list is None:
            self._d_bound_list = build_cell_list(self._d_bx, g, self._d_origin, self._d_dims)
        b_start, b_order = self._d_bound_list
        gx, gy, gz = (float(c) for c in self.gravity)
        origin, dims = self._d_origin, self._d_dims
        fp = self._buf("fp", n)
        K.pressure[bn, THREADS](frho, p.rho0, self.b_tait, p.p_min, fp)
        fcol = self._buf("fcol", (8, n))
        K.pack[bn, THREADS](fx, fv, frho, fp, f_order, fcol)
        wet = self._d_wet
        if p.boundary == "mdbc":
            K.mdbc_state[bm, THREADS](self._d_bx, self._d_bghost, fcol, self.fluid_mass, origin, g.inv_cell,
                                      dims, f_start, self.h, self.a_d, p.rho0, p.mdbc_det_limit, gx, gy, gz,
                                      self.c0, brho, wet)
        bp = self._buf("bp", m)
        K.pressure[bm, THREADS](brho, p.rho0, self.b_tait, p.p_min, bp)
        bcol = self._buf("bcol", (8, m))
        K.pack[bm, THREADS](self._d_bx, self._d_bv, brho, bp, b_order, bcol)
        wet_sorted = self._buf("wet_sorted", m)
        K.gather[bm, THREADS](wet, b_order, wet_sorted)
        acc = self._buf("acc", (n, 3))
        drho = self._buf("drho", n)
        visc = self._buf("visc", n)
        p_wet = self._p_wet()
        mixed = p.precision == "mixed"
        fluid_pass, dbc_rates, boundary_pass = ((K.fluid_pass_mixed, K.dbc_rates_mixed, K.boundary_pass_mixed)
                                                if mixed else (K.fluid_pass, K.dbc_rates, K.boundary_pass))
        fluid_pass[bn, THREADS](fcol, f_order, self.fluid_mass, bcol, wet_sorted, p_wet, self.bound_mass,
                                origin, g.inv_cell, dims, f_start, b_start, self.h, self.a_d, self.eta2,
                                p.alpha, self.c0, p.nu, p.delta, p.rho0, self.b_tait, gx, gy, gz,
                                acc, drho, visc, self._buf("no_walls", 0))
        bdrho = self._buf("bdrho", m)
        if p.boundary == "dbc" and m > 0:
            dbc_rates[bm, THREADS](self._d_bx, self._d_bv, brho, fcol, self.fluid_mass, origin, g.inv_cell,
                                   dims, f_start, self.h, self.a_d, bdrho)
        nt = self._d_targets.shape[0]
        if nt:
            boundary_pass[blocks(nt), THREADS](self._d_targets, self._d_bx, self._d_bv, brho, bp, wet, p_wet,
                                               fcol, self.fluid_mass, origin, g.inv_cell, dims, f_start,
                                               self.h, self.a_d, self.eta2, p.alpha, self.c0, p.nu,
                                               self._d["bound_acc"])
        self.__dict__["_stale"].add("bound_acc")
        return acc, drho, bdrho, visc

    def _time_step(self, acc, v, visc):
        n = acc.shape[0]
        if n == 0:
            return self.params.cfl * self.h / self.c0
        a2 = self._buf("a2", n)
        v2 = self._buf("v2", n)
        K.squares[blocks(n), THREADS](acc, v, a2, v2)
        return time_step_from_maxima(self.h, self.params.cfl, self.c0, _max(a2, init=0.0), _max(v2, init=0.0),
                                     _max(visc, init=0.0))

    # the step's four parts (FluidSystem.step) on device arrays
    def _state_at_n(self):
        d = self._d
        n, m = self.n_fluid, self.n_bound
        at_n = (self._buf("x0", (n, 3)), self._buf("v0", (n, 3)), self._buf("rho_n", n), self._buf("brho_n", m))
        for buf, name in zip(at_n, ("fluid_x", "fluid_v", "fluid_rho", "bound_rho")):
            if buf.size:
                buf.copy_to_device(d[name])
        return at_n

    def predictor(self):
        d, p = self._d, self.params
        x0, v0, rho_n, brho_n = self._at_n
        brho = d["bound_rho"]
        acc, drho, bdrho, visc = self.forces(x0, v0, rho_n, brho)
        dt = self._time_step(acc, v0, visc)
        self.check_time_step(dt)
        half = 0.5 * dt
        K.predictor[blocks(self.n_fluid), THREADS](x0, v0, rho_n, acc, drho, half, d["fluid_x"], d["fluid_v"],
                                                   d["fluid_rho"])
        if p.boundary == "dbc" and self.n_bound:
            K.wall_predictor[blocks(self.n_bound), THREADS](brho_n, bdrho, half, p.rho0, brho)
        self._mark_stale()
        return dt

    def corrector(self, dt):
        d, p = self._d, self.params
        x0, v0, rho_n, brho_n = self._at_n
        x, v, rho, brho = d["fluid_x"], d["fluid_v"], d["fluid_rho"], d["bound_rho"]
        acc, drho, bdrho, visc = self.forces(x, v, rho, brho)
        K.corrector[blocks(self.n_fluid), THREADS](x0, v0, rho_n, acc, drho, dt, x, v, rho)
        if p.boundary == "dbc" and self.n_bound:
            K.wall_corrector[blocks(self.n_bound), THREADS](brho_n, bdrho, dt, p.rho0, brho)
        d["fluid_acc"].copy_to_device(acc)
        self._mark_stale()

    def impermeable_walls(self):
        """The tank's planes on the device (:func:`sphidem.sph.impermeability.tank_planes`), with the
        corrections added to ``penetration`` as on the CPU."""
        if self.tank_size is None or not self.params.impermeable or self.n_fluid == 0:
            return False
        d = self._d
        n = self.n_fluid
        depth, dv = self._buf("imp_depth", n), self._buf("imp_dv", (n, 3))
        K.tank_planes[blocks(n), THREADS](d["fluid_x"], d["fluid_v"], self._d_size, bool(self.open_top),
                                          imp.MARGIN * self.params.dp, depth, dv)
        self._mark_stale()
        return self._tally_walls(depth, dv)

    def _tally_walls(self, depth, dv):
        """Add the corrections against the walls (device ``depth`` (N,), ``dv`` (N, 3)) to
        ``penetration`` (:func:`sphidem.sph.impermeability.tally`); returns whether there were any."""
        n = depth.shape[0]
        out = [self._buf(f"imp_{k}", n) for k in ("hit", "volume", "impulse")]
        K.corrections[blocks(n), THREADS](depth, dv, self.fluid_mass, self._d["fluid_rho"], *out)
        hits = _sum(out[0], init=0.0)
        if hits == 0.0:
            return False
        c = self.penetration
        c["wall_corrections"] += float(hits)
        c["wall_volume"] += float(_sum(out[1], init=0.0))
        c["wall_impulse"] += float(_sum(out[2], init=0.0))
        c["max_depth"] = max(c["max_depth"], float(_max(depth, init=0.0)))
        return True

    def outliers(self, size, open_top, tol, rho_lo, rho_hi):
        """:meth:`FluidSystem.outliers` on the device; the masks come back only when a particle is
        flagged."""
        n = self.n_fluid
        if n == 0:
            return None, None
        d = self._d
        out, dense, flag = self._buf("out", n, np.bool_), self._buf("dense", n, np.bool_), self._buf("flag", n)
        key = tuple(float(v) for v in size)
        if self._bufs.get("size_key") != key:
            self._bufs["size_key"] = key
            self._bufs["size"] = cuda.to_device(np.asarray(key, REAL))
        K.outliers[blocks(n), THREADS](d["fluid_x"], d["fluid_rho"], self._d_lo, self._d_hi, self._bufs["size"],
                                       bool(open_top), tol, rho_lo, rho_hi, out, dense, flag)
        if _sum(flag, init=0.0) == 0.0:
            return None, None
        return out.copy_to_host(), dense.copy_to_host()

    def check_finite(self):
        """The NaN guard on the device; the host names the particles only when one is found."""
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
            self._mark_stale()
            super().check_finite()
