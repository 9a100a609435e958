"""Stability guards: stop a run that has gone wrong, naming the step, time, quantity and grains."""

from __future__ import annotations

import math

import numba
import numpy as np

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT, JIT_STRICT
from ..sph.neighbours import neighbour_pairs

OVERLAP_LIMIT = 0.5
"""largest node overlap accepted during a run, as a fraction of the smallest equivalent radius"""


class UnstableRun(Exception):
    """The run cannot go on; the message says why, where and who."""


def _ids(mask) -> str:
    idx = np.nonzero(mask)[0]
    shown = ", ".join(str(i) for i in idx[:10])
    return shown + (f" and {idx.size - 10} more" if idx.size > 10 else "")


def check_state(state, solver, case) -> None:
    """Raise :class:`UnstableRun` on NaN/inf, grains escaping the tank, runaway overlaps."""
    where = f"step {state.step}, t = {state.t:.6g} s"
    bad = ~(np.isfinite(state.x).all(axis=1) & np.isfinite(state.v).all(axis=1) & np.isfinite(state.L).all(axis=1))
    if bad.any():
        raise UnstableRun(f"{where}: non-finite position or velocity of grains {_ids(bad)}")
    size = np.asarray(case.domain.size)
    model = solver.model
    r = model.grain_radius
    top = np.inf if case.domain.open_top else size[2] + r
    outside = (np.any(state.x < -r[:, None], axis=1) | np.any(state.x[:, :2] > size[:2] + r[:, None], axis=1)
               | (state.x[:, 2] > top))
    if outside.any():
        raise UnstableRun(f"{where}: grains {_ids(outside)} left the tank [0, {size.tolist()}] m")
    rmin = min(s.equivalent_radius for s in model.shapes)
    if solver.report.max_overlap > OVERLAP_LIMIT * rmin:
        raise UnstableRun(f"{where}: a node overlap of {solver.report.max_overlap:.3g} m exceeds "
                          f"{OVERLAP_LIMIT:g} of the smallest equivalent radius ({rmin:.3g} m): the time step "
                          "is too large or the stiffness too low for these speeds")


@plain(options="inline")
def outlier_body(i, x, rho, lo, hi, size, open_top, tol, rho_lo, rho_hi, out, dense):
    """Particle i: ``out[i]`` (left the domain [lo, hi] or more than ``tol`` behind a tank wall,
    see :func:`through_walls`), ``dense[i]`` (density out of [rho_lo, rho_hi]); returns whether
    either is set."""
    o = False
    for a in range(3):
        o = o or x[i, a] < lo[a] or x[i, a] > hi[a] or x[i, a] < -tol
    o = o or x[i, 0] > size[0] + tol or x[i, 1] > size[1] + tol
    o = o or (not open_top and x[i, 2] > size[2] + tol)
    d = rho[i] < rho_lo or rho[i] > rho_hi
    out[i] = o
    dense[i] = d
    return o or d


_outlier_body = cpu(outlier_body)


@numba.njit(**JIT)
def fluid_outliers(x, rho, lo, hi, size, open_top, tol, rho_lo, rho_hi, out, dense):
    """:func:`outlier_body` over the fluid; returns how many particles are flagged."""
    n = 0
    for i in range(x.shape[0]):
        n += _outlier_body(i, x, rho, lo, hi, size, open_top, tol, rho_lo, rho_hi, out, dense)
    return n


@numba.njit(**JIT_STRICT)
def all_finite(x, v, rho, brho):
    """True if every fluid position, velocity and density and every boundary density is finite
    (one pass, no temporary arrays: the check runs after every step). Compiled without fastmath:
    with ``reassoc`` and ``nsz`` together LLVM folds the test to True when one term is NaN."""
    for i in range(x.shape[0]):
        if not (math.isfinite(x[i, 0] + x[i, 1] + x[i, 2] + v[i, 0] + v[i, 1] + v[i, 2] + rho[i])):
            return False
    for i in range(brho.shape[0]):
        if not math.isfinite(brho[i]):
            return False
    return True


def through_walls(x, size, open_top: bool, dp: float) -> np.ndarray:
    """Mask of the points that passed through a tank wall: more than dp/2 behind a wall's
    surface (the walls are the planes 0 and ``size`` of each axis), i.e. beyond the first
    layer of wall particles, where a fluid particle has no physical place."""
    x = np.ascontiguousarray(x, float)
    out, dense = np.empty(len(x), np.bool_), np.empty(len(x), np.bool_)
    inf = np.full(3, np.inf)
    fluid_outliers(x, np.zeros(len(x)), -inf, inf, np.asarray(size, float), bool(open_top), 0.5 * dp,
                   -np.inf, np.inf, out, dense)
    return out


def _return_lone_droplets(fluid, flagged, rho_lo, where) -> np.ndarray:
    """Of the ``flagged`` particles, those under ``rho_lo`` with no other fluid particle within
    the kernel's support 2h get ρ = ρ0 and are counted in ``state.droplets``; returns their mask.

    Why: with the continuity equation a particle's density falls as it moves away from the
    particles it had in reach, dρ_a/dt = Σ_b m_b v_ab·∇_a W_ab < 0, and one sliding off a solid face
    or thrown off the water alone keeps that deficit with nothing left to restore it, though a
    droplet in air is at atmospheric pressure (ρ = ρ0). Its mass is a particle's, unchanged; no
    other particle is in its reach, so no other is affected at this step."""
    st = fluid.state
    rho = st.fluid_rho
    low = np.nonzero(flagged & (rho < rho_lo))[0]
    mask = np.zeros(len(rho), bool)
    if low.size == 0:
        return mask
    # each query meets itself: alone when that is its one pair within the support
    pairs = neighbour_pairs(st.fluid_x[low], st.fluid_x, 2.0 * fluid.model.h, fluid.model.grid)
    alone = low[np.bincount(pairs[:, 0], minlength=low.size) == 1]
    if alone.size:
        mask[alone] = True
        fluid.last_droplets = (f"{where}: {alone.size} lone droplet(s) returned from ρ = "
                               f"{rho[alone].min():.4g}-{rho[alone].max():.4g} kg/m³ to ρ0 (ids {st.fluid_id[alone][:10].tolist()})")
        rho = rho.copy()
        rho[alone] = fluid.params.rho0
        st.fluid_rho = rho  # an assignment: on a device backend it is sent back
        rho_prev = st.fluid_rho_prev.copy()
        rho_prev[alone] = fluid.params.rho0  # and ρ^{n−1}, which the Verlet step starts from
        st.fluid_rho_prev = rho_prev
        st.droplets += int(alone.size)
    return mask


def check_fluid(fluid, case) -> np.ndarray:
    """Exclude fluid particles that left the domain, passed through a tank wall
    (:func:`through_walls`) or whose density left ``run.rho_out``·ρ0 (DualSPHysics' RhopOut:
    700-1300 kg/m³ for water), as DualSPHysics does with its domain and density limits; stop
    the run when more than ``run.max_fluid_out_fraction`` of the fluid has been excluded. A
    particle under the low density limit with no fluid within 2h is a lone droplet: with
    ``run.lone_droplets = "rho0"`` it is returned to ρ0 and kept (:func:`_return_lone_droplets`).
    Returns the ids excluded now."""
    rho0 = fluid.params.rho0
    lo, hi = case.run.rho_out
    out, dense = fluid.outliers(np.asarray(case.domain.size, float), bool(case.domain.open_top),
                                0.5 * fluid.params.dp, lo * rho0, hi * rho0)
    if out is None:
        return np.zeros(0, np.int64)
    x = fluid.state.fluid_x
    n = x.shape[0]
    where = f"step {fluid.state.n_steps}, t = {fluid.state.t:.6g} s"
    if case.run.lone_droplets == "rho0":
        dense = dense & ~_return_lone_droplets(fluid, dense & ~out, lo * rho0, where)
        if not (out.any() or dense.any()):
            return np.zeros(0, np.int64)
    # above the walls' top: left through the open top (the one acceptable way out); else a wall
    top = out & (x[:, 2] > float(case.domain.size[2])) if case.domain.open_top else np.zeros(n, bool)
    wall = out & ~top
    n_top, n_wall, n_dense = int(top.sum()), int(wall.sum()), int((dense & ~out).sum())
    rho = fluid.state.fluid_rho[dense]
    detail = []
    if n_top:
        detail.append(f"{n_top} left through the open top (ids {fluid.state.fluid_id[top][:10].tolist()})")
    if n_wall:
        detail.append(f"{n_wall} left the domain or passed through a wall (ids {fluid.state.fluid_id[wall][:10].tolist()})")
    if n_dense:
        detail.append(f"{n_dense} had a density out of [{lo:g}, {hi:g}]·ρ0 (ids {fluid.state.fluid_id[dense & ~out][:10].tolist()}, "
                      f"ρ from {rho.min():.4g} to {rho.max():.4g} kg/m³)")
    ids = fluid.exclude_fluid(out | dense)
    fluid.state.excluded_by["top"] += n_top
    fluid.state.excluded_by["wall"] += n_wall
    fluid.state.excluded_by["density"] += n_dense
    total = fluid.n_fluid + fluid.state.n_excluded
    if fluid.state.n_excluded > case.run.max_fluid_out_fraction * total:
        raise UnstableRun(f"{where}: fluid particles excluded: " + "; ".join(detail)
                          + f"; {fluid.state.n_excluded} excluded in all ({fluid.state.n_excluded / total:.2%}, "
                          f"limit {case.run.max_fluid_out_fraction:.2%})")
    fluid.last_exclusion = f"{where}: excluded " + "; ".join(detail)
    return ids
