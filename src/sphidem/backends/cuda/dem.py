"""The DEM sub-steps on the device: :class:`CudaDemSolver` and :class:`CudaDemState`.

One DEM step is the CPU's (:class:`sphidem.dem.solver.DemSolver`) as kernels over the same plain
bodies: the rotation matrices and node positions per grain, the level-set lookup of every node of
every candidate pair (both directions) with a thread each, then per pair the sums over its nodes
in node order with their tangential springs and the dashpot, the walls per grain, the loads
gathered per grain in a fixed order, gravity, the external loads and the damping, and
Newton–Euler. An :meth:`~CudaDemSolver.advance` of n sub-steps uploads the poses (a few numbers
per grain) once and downloads them once; the contact histories (a spring per node and pair, per
node and wall: megabytes for a pack) stay on the device, copied to the host only for a checkpoint
or a read of ``state.hist_ft`` / ``state.wall_ft``.

**Candidate pairs** are found on the host once per advance (18 grains: microseconds), with the
bounding radii enlarged by a skin that no pair can close within the advance: 4 × the fastest
surface speed |v| + |ω| R times the advance's length, at least 5 % of the smallest radius; a
pair touching at the end of the advance that was not a candidate (grains accelerating from rest)
sends the advance back to its start with a 4× wider skin. A
candidate whose spheres do not overlap gives exactly no force and keeps its springs at zero (a
node outside the other grain's sphere is never in contact), so the superset changes nothing:
the results are the CPU's to round-off. When the list changes, the springs of the pairs that stay
are carried over (:func:`sphidem.dem.contacts.carry_history`, on a host copy).
"""

import numpy as np
from numba import cuda

from ...dem import broad_phase, contacts, damping, rigid_motion
from ...dem.solver import DemSolver, DemState, StepReport
from ...precision import INDEX, REAL
from .cells import THREADS, blocks
from .compiler import gpu

_rotation_body = gpu(rigid_motion.rotation_body)
_node_positions_body = gpu(contacts.node_positions_body)
_pair_slot = gpu(contacts.pair_slot)
_node_overlap = gpu(contacts.node_overlap)
_pair_body = gpu(contacts.pair_body)
_wall_body = gpu(contacts.wall_body)
_gather_body = gpu(contacts.gather_body)
_loads_body = gpu(damping.grain_loads_body)
_integrate_body = gpu(rigid_motion.integrate_body)

SKIN_SPEED = 4.0
"""The candidates' skin in units of (fastest surface speed × advance length)."""
SKIN_MIN = 0.05
"""... and at least this fraction of the smallest bounding radius."""


@cuda.jit
def rotations(q, rot):
    g = cuda.grid(1)
    if g < q.shape[0]:
        _rotation_body(g, q, rot)


@cuda.jit
def node_positions(x, rot, grain_shape, grain_node_start, node_start, nodes, out):
    g = cuda.grid(1)
    if g < x.shape[0]:
        _node_positions_body(g, x, rot, grain_shape, grain_node_start, node_start, nodes, out)


@cuda.jit
def slot_overlaps(pairs, hist_start, x, rot, radius, grain_shape, grain_node_start, node_world, phi_flat,
                  phi_start, phi_dims, phi_origin, phi_inv_h, tmp_delta, tmp_n):
    """One thread per history slot (pair, node): the level-set lookups, the costly part."""
    k = cuda.grid(1)
    if k < hist_start[pairs.shape[0]]:
        p, a, b, n = _pair_slot(k, pairs, hist_start, grain_node_start)
        _node_overlap(a, b, n, x, rot, radius, grain_shape, grain_node_start, node_world, phi_flat, phi_start,
                      phi_dims, phi_origin, phi_inv_h, k, tmp_delta, tmp_n)


@cuda.jit
def pair_forces(pairs, hist_start, x, v, omega, rot, mass, radius, grain_shape, grain_node_start, node_start,
                node_area, node_world, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h,
                tmp_delta, tmp_n, hist_ft, kn, kt, per_area, zeta_table, mu, dt,
                out_force_j, out_torque_i, out_torque_j, out_max_overlap, out_nodes):
    """One thread per pair: the sums over its nodes in node order (their overlaps from
    :func:`slot_overlaps`), springs and dashpot."""
    p = cuda.grid(1)
    if p < pairs.shape[0]:
        _pair_body(p, pairs, hist_start, x, v, omega, rot, mass, radius, grain_shape, grain_node_start,
                   node_start, node_area, node_world, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h,
                   False, tmp_delta, tmp_n, hist_ft, kn, kt, per_area, zeta_table, mu, dt,
                   out_force_j, out_torque_i, out_torque_j, out_max_overlap, out_nodes)


@cuda.jit
def wall_forces(x, v, omega, mass, grain_shape, grain_node_start, node_start, node_area, node_world,
                wall_point, wall_normal, wall_ft, kn, kt, per_area, zeta_table, mu, dt, fixed,
                out_force, out_torque, out_max_overlap):
    g = cuda.grid(1)
    if g < x.shape[0]:
        _wall_body(g, x, v, omega, mass, grain_shape, grain_node_start, node_start, node_area, node_world,
                   wall_point, wall_normal, wall_ft, kn, kt, per_area, zeta_table, mu, dt, fixed,
                   out_force, out_torque, out_max_overlap)


@cuda.jit
def gather_and_integrate(pairs, by_i_start, by_j_start, by_j, pair_force_j, pair_torque_i, pair_torque_j,
                         wall_force, wall_torque, mass, gravity, ext_force, ext_torque, x, v, q, L, omega,
                         inertia, fixed, mode, c, dt, force, torque):
    """Per grain: the contact loads in a fixed order, gravity, the external loads, the damping,
    then Newton–Euler (each grain reads only its own loads: one kernel)."""
    g = cuda.grid(1)
    if g < force.shape[0]:
        _gather_body(g, pairs, by_i_start, by_j_start, by_j, pair_force_j, pair_torque_i, pair_torque_j,
                     wall_force, wall_torque, force, torque)
        _loads_body(g, mass, gravity, ext_force, ext_torque, v, omega, L, mode, c, force, torque)
        _integrate_body(g, x, v, q, L, omega, force, torque, mass, inertia, fixed, dt)


class CudaDemState(DemState):
    """A :class:`~sphidem.dem.solver.DemState` whose contact springs live on the device.

    ``hist_ft`` and ``wall_ft`` read on the host copy the device's (once per change); assigned,
    they go to the device. The poses and the pair list are host arrays, as on the CPU.
    """

    @classmethod
    def of(cls, state: DemState) -> "CudaDemState":
        """The same state, its springs moved to the device."""
        if isinstance(state, cls):
            return state
        new = cls.__new__(cls)
        new.__dict__.update(state.__dict__)
        for name in ("hist_ft", "wall_ft"):
            new._put(name, new.__dict__.pop(name))
        return new

    def _put(self, name, host):
        self.__dict__[f"d_{name}"] = cuda.to_device(np.ascontiguousarray(host, REAL))
        self.__dict__[f"_h_{name}"] = host

    def _get(self, name):
        d = self.__dict__
        if d.get(f"_h_{name}") is None:
            host = d[f"d_{name}"].copy_to_host()
            host.setflags(write=False)  # an in-place write would not reach the device: assign instead
            d[f"_h_{name}"] = host
        return d[f"_h_{name}"]

    def springs_moved(self):
        """The device's springs changed: host copies are stale."""
        self.__dict__["_h_hist_ft"] = self.__dict__["_h_wall_ft"] = None

    hist_ft = property(lambda self: self._get("hist_ft"), lambda self, v: self._put("hist_ft", v))
    wall_ft = property(lambda self: self._get("wall_ft"), lambda self, v: self._put("wall_ft", v))

    def copy(self) -> "CudaDemState":
        new = CudaDemState.__new__(CudaDemState)
        for k in ("x", "v", "q", "L", "omega", "pairs", "hist_start"):
            new.__dict__[k] = getattr(self, k).copy()
        new.t, new.step = self.t, self.step
        for name in ("hist_ft", "wall_ft"):
            src = self.__dict__[f"d_{name}"]
            dst = cuda.device_array(src.shape, src.dtype)
            if src.size:
                dst.copy_to_device(src)
            new.__dict__[f"d_{name}"] = dst
            new.__dict__[f"_h_{name}"] = self.__dict__[f"_h_{name}"]
        return new

    def restore(self, other: DemState) -> None:
        self.__dict__.update(CudaDemState.of(other).copy().__dict__)


class CudaDemSolver(DemSolver):
    """:class:`~sphidem.dem.solver.DemSolver` whose steps run on the device (``run.backend = "cuda"``);
    its state is a :class:`CudaDemState` (:meth:`CudaDemState.of`)."""

    def __init__(self, model, parallel=None):
        super().__init__(model, parallel)
        m = model
        up = lambda a, dtype=REAL: cuda.to_device(np.ascontiguousarray(a, dtype))  # noqa: E731
        self._d = {
            "grain_shape": up(m.grain_shape, INDEX), "grain_node_start": up(m.grain_node_start, INDEX),
            "node_start": up(m.node_start, INDEX), "nodes": up(m.nodes), "node_area": up(m.node_area),
            "phi_flat": up(m.phi_flat), "phi_start": up(m.phi_start, INDEX), "phi_dims": up(m.phi_dims, INDEX),
            "phi_origin": up(m.phi_origin), "phi_inv_h": up(m.phi_inv_h), "mass": up(m.grain_mass),
            "radius": up(m.grain_radius), "inertia": up(m.grain_inertia),
            "fixed": up(m.grain_fixed, np.bool_), "wall_point": up(m.wall_point), "wall_normal": up(m.wall_normal),
            "zeta": up(self.zeta_table),
        }
        g, n = m.n_grains, m.n_nodes
        self._buf = {k: cuda.device_array(shape, REAL) for k, shape in
                     (("rot", (g, 3, 3)), ("node_world", (n, 3)), ("wall_force", (g, 3)), ("wall_torque", (g, 3)),
                      ("wall_overlap", g), ("force", (g, 3)), ("torque", (g, 3)))}
        self._pairs_host = None
        self.retries = 0
        """advances redone with a wider skin (a contact the candidates missed)"""

    def step(self, state, dt=None, external_force=None, external_torque=None):
        return self.advance(state, self.dt if dt is None else float(dt), 1, external_force, external_torque)

    def _pair_list(self, state, span, widen=1.0):
        """Candidates for an advance of ``span`` seconds (the module text), on the device."""
        m = self.model
        r = m.grain_radius
        speed = float(np.max(np.linalg.norm(state.v, axis=1) + np.linalg.norm(state.omega, axis=1) * r,
                             initial=0.0))
        skin = widen * max(SKIN_SPEED * speed * span, SKIN_MIN * (float(r.min()) if r.size else 0.0))
        pairs = broad_phase.candidate_pairs(state.x, r + 0.5 * skin)
        if not np.array_equal(pairs, state.pairs):
            start, ft = contacts.history_for(pairs, state, m.grain_node_start, m.n_grains)
            state.pairs, state.hist_start, state.hist_ft = pairs, start, ft
        if self._pairs_host is None or not np.array_equal(pairs, self._pairs_host):
            by_i, by_j_start, by_j = contacts.pair_index(pairs, m.n_grains)
            n = max(pairs.shape[0], 1)
            self._pd = {"pairs": cuda.to_device(pairs if pairs.size else np.zeros((1, 2), np.int64)),
                        "hist_start": cuda.to_device(state.hist_start), "by_i": cuda.to_device(by_i),
                        "by_j_start": cuda.to_device(by_j_start), "by_j": cuda.to_device(by_j if by_j.size else
                                                                                          np.zeros(1, np.int64)),
                        "tmp_delta": cuda.device_array(max(int(state.hist_start[-1]), 1), REAL),
                        "tmp_n": cuda.device_array((max(int(state.hist_start[-1]), 1), 3), REAL),
                        "pf": cuda.device_array((n, 3), REAL), "pti": cuda.device_array((n, 3), REAL),
                        "ptj": cuda.device_array((n, 3), REAL), "pover": cuda.device_array(n, REAL),
                        "pnodes": cuda.device_array(n, np.int64)}
            self._pairs_host = pairs.copy()
        return pairs.shape[0]

    def advance(self, state, dt, n_sub, external_force=None, external_torque=None):
        """``n_sub`` steps of ``dt`` on the device with the external loads held; the poses come
        back to ``state`` at the end."""
        if not isinstance(state, CudaDemState):
            raise TypeError("CudaDemSolver steps a CudaDemState (CudaDemState.of(state))")
        dt = float(dt)
        saved = state.copy()
        for widen in (1.0, 4.0, 16.0, 64.0):
            n_pairs = self._pair_list(state, dt * n_sub, widen)
            self._substeps(state, dt, n_sub, n_pairs, external_force, external_torque)
            # a pair that touches at the end but was not a candidate was missed for part of the
            # advance (grains accelerated from rest, say): again from the start, a wider skin
            now = broad_phase.candidate_pairs(state.x, self.model.grain_radius)
            if _subset(now, self._pairs_host):
                break
            state.restore(saved)
            self.retries += 1
        else:
            raise RuntimeError("the DEM's candidate pairs missed a contact even with a 64× skin")
        return state

    def _substeps(self, state, dt, n_sub, n_pairs, external_force, external_torque):
        m, p, d, b = self.model, self.model.params, self._d, self._buf
        pd = self._pd
        n_slots = int(state.hist_start[-1])
        g = m.n_grains
        pose = {k: cuda.to_device(np.ascontiguousarray(getattr(state, k), REAL)) for k in ("x", "v", "q", "L", "omega")}
        ext_f = cuda.to_device(np.ascontiguousarray(self._zeros if external_force is None else external_force, REAL))
        ext_t = cuda.to_device(np.ascontiguousarray(self._zeros if external_torque is None else external_torque, REAL))
        gravity = cuda.to_device(np.ascontiguousarray(self.gravity, REAL))
        mode, c = self.damping_now()
        bg = blocks(g)
        for _ in range(n_sub):
            rotations[bg, THREADS](pose["q"], b["rot"])
            node_positions[bg, THREADS](pose["x"], b["rot"], d["grain_shape"], d["grain_node_start"], d["node_start"],
                                        d["nodes"], b["node_world"])
            if n_pairs:
                slot_overlaps[blocks(n_slots), THREADS](
                    pd["pairs"], pd["hist_start"], pose["x"], b["rot"], d["radius"], d["grain_shape"],
                    d["grain_node_start"], b["node_world"], d["phi_flat"], d["phi_start"], d["phi_dims"],
                    d["phi_origin"], d["phi_inv_h"], pd["tmp_delta"], pd["tmp_n"])
                pair_forces[blocks(n_pairs), THREADS](
                    pd["pairs"], pd["hist_start"], pose["x"], pose["v"], pose["omega"], b["rot"], d["mass"],
                    d["radius"], d["grain_shape"], d["grain_node_start"], d["node_start"], d["node_area"],
                    b["node_world"], d["phi_flat"], d["phi_start"], d["phi_dims"], d["phi_origin"], d["phi_inv_h"],
                    pd["tmp_delta"], pd["tmp_n"], state.d_hist_ft, p.kn, p.kt, bool(p.per_area), d["zeta"], p.friction, dt,
                    pd["pf"], pd["pti"], pd["ptj"], pd["pover"], pd["pnodes"])
            wall_forces[bg, THREADS](pose["x"], pose["v"], pose["omega"], d["mass"], d["grain_shape"],
                                     d["grain_node_start"], d["node_start"], d["node_area"], b["node_world"],
                                     d["wall_point"], d["wall_normal"], state.d_wall_ft, p.kn, p.kt, bool(p.per_area),
                                     d["zeta"], self.mu_wall, dt, d["fixed"], b["wall_force"], b["wall_torque"],
                                     b["wall_overlap"])
            gather_and_integrate[bg, THREADS](
                pd["pairs"], pd["by_i"], pd["by_j_start"], pd["by_j"], pd["pf"], pd["pti"], pd["ptj"],
                b["wall_force"], b["wall_torque"], d["mass"], gravity, ext_f, ext_t, pose["x"], pose["v"], pose["q"],
                pose["L"], pose["omega"], d["inertia"], d["fixed"], mode, c, dt, b["force"], b["torque"])
        state.springs_moved()
        for k, arr in pose.items():
            setattr(state, k, arr.copy_to_host())
        state.t += dt * n_sub
        state.step += n_sub
        self.force, self.torque = b["force"].copy_to_host(), b["torque"].copy_to_host()
        self.wall_overlap = b["wall_overlap"].copy_to_host()
        self.pair_overlap = pd["pover"].copy_to_host()[:n_pairs]
        self.report = StepReport(max_overlap=float(max(self.pair_overlap.max(initial=0.0),
                                                       self.wall_overlap.max(initial=0.0))),
                                 contact_nodes=int(pd["pnodes"].copy_to_host()[:n_pairs].sum()), pairs=int(n_pairs))


def _subset(pairs, candidates):
    """Whether every row of ``pairs`` (P, 2) is a row of ``candidates``."""
    if pairs.shape[0] == 0:
        return True
    g = int(max(pairs.max(), candidates.max(initial=0))) + 1
    return bool(np.isin(pairs[:, 0] * g + pairs[:, 1], candidates[:, 0] * g + candidates[:, 1]).all())
