"""SPH boundary particles of grains, sampled from their level sets (DESIGN §6, paper §2.2.3).

Each grain gets, once, the points of a dp lattice that lie in the shell 0 ≤ φ ≤ n_layers·dp
under its surface (n_layers covers the kernel support 2h), with the outward normal
n = −∇φ/|∇φ| and the mDBC ghost node r_g = r + 2φ(r)·n (the mirror image across the surface),
stored in its body frame. The lattice is by default (``sph.grain_lattice = "body"``) the
lattice (i + ½)dp from the centre of mass in the body frame, shared by all grains of a shape,
so that a lattice-sized box has its particles dp/2 inside its faces; it meets the fluid's
lattice at arbitrary offsets. "tank" takes the fluid's lattice, (i + ½)dp in the tank, at the
grain's initial pose, as DualSPHysics' GenCase fills a body: fluid and boundary particles then
continue one lattice across the surface at the start, but a grain placed off the lattice has
its particles up to dp/2 off its surface (:mod:`sphidem.case.fluid_scene`,
``docs/validation/floating_box/README.md``). They move rigidly with their grain by the exact transform of its pose, so the shape
never drifts: x = x_G + R r, v = v_G + ω × (x − x_G).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..grains.grain_shape import GrainShape
from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..precision import JIT_PARALLEL, REAL


@dataclass
class ShellParticles:
    """Boundary particles of one shape in its body frame: positions, normals, ghosts (n, 3)."""

    x: np.ndarray
    normal: np.ndarray
    ghost: np.ndarray


def fitted_axes(shape: GrainShape, dp: float):
    """The body-frame lattice fitted to the shape's extent [lo, hi] along each axis (its surface
    nodes'): n = round((hi − lo)/dp) sites of spacing s = (hi − lo)/n at lo + (i + ½)s, and one more
    beyond each end. A box's faces then have their first layer s/2 under them, and two boxes face
    to face a spacing s across their contact, as on the tank's walls; s lies within dp/(2n) of dp
    (±10 % for a grain 5 dp wide)."""
    lo, hi = shape.nodes.min(axis=0), shape.nodes.max(axis=0)
    axes = []
    for a in range(3):
        length = float(hi[a] - lo[a])
        n = max(1, int(round(length / dp)))
        s = length / n
        axes.append(lo[a] + (np.arange(-1, n + 1) + 0.5) * s)
    return axes


def sample_shell(shape: GrainShape, dp: float, n_layers: int, centre=None, rot=None,
                 conform: bool = False, fitted: bool = False) -> ShellParticles:
    """Lattice points with 0 ≤ φ ≤ n_layers·dp, in the body frame: the lattice (i + ½)dp of the
    body frame, or, given the grain's pose (``centre`` (3,), ``rot`` (3, 3) body → world), the
    tank's lattice (i + ½)dp around it, mapped into the body frame r = Rᵀ(x − x_G); ``fitted``:
    the body-frame lattice fitted to the shape's extents (:func:`fitted_axes`).

    ``conform``: each point of layer k = ⌊φ/dp⌋ moves along the normal onto the level φ = (k + ½)dp,
    so that the first layer lies dp/2 under the surface everywhere, as on the tank's walls (the
    mDBC convention); on the lattice a curved surface's first layer lies anywhere from 0 to dp
    under it, and the water can come up to dp/2 into the grain where it lies deep. Projecting a
    slab of thickness dp onto its mid-level keeps the number of points per unit area."""
    r = shape.bounding_radius + dp
    n = int(math.ceil(r / dp))
    if centre is None and fitted:
        pts = np.stack(np.meshgrid(*fitted_axes(shape, dp), indexing="ij"), axis=-1).reshape(-1, 3)
    elif centre is None:
        axis = (np.arange(-n, n) + 0.5) * dp
        pts = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    else:
        centre = np.asarray(centre, float)
        k0 = np.floor(centre / dp - 0.5).astype(int)  # the site (k0 + ½)dp just below the centre
        axes = [(np.arange(k - n, k + n + 2) + 0.5) * dp - c for k, c in zip(k0, centre)]
        pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3) @ np.asarray(rot, float)
    pts = pts[np.linalg.norm(pts, axis=1) <= r]
    phi, grad = shape.phi_grad(pts)
    keep = (phi >= 0.0) & (phi <= n_layers * dp)
    pts, phi, grad = pts[keep], phi[keep], grad[keep]
    if conform:
        target = (np.minimum(np.floor(phi / dp), n_layers - 1) + 0.5) * dp
        moved, phi_m, grad_m = pts, phi, grad
        for _ in range(3):  # Newton on φ along ∇φ (|∇φ| ≈ 1): a few passes for curved levels
            g2 = np.maximum(np.einsum("ij,ij->i", grad_m, grad_m), 1e-30)
            moved = moved + ((target - phi_m) / g2)[:, None] * grad_m
            phi_m, grad_m = shape.phi_grad(moved)
        # A point reaches its level within dp/2 along the normal (√3 dp/2 along a box's corner
        # diagonal, where the smoothed ∇φ points). Where ∇φ is not defined (the medial axis: the
        # middle of a grain a few dp thick) Newton can leave the layer, even the grain (seen:
        # 1.1 dp outside a cube 4.8 dp wide): such a point stays on the lattice.
        ok = (np.abs(phi_m - target) < 0.05 * dp) & (np.linalg.norm(moved - pts, axis=1) < dp)
        pts = np.where(ok[:, None], moved, pts)
        phi = np.where(ok, phi_m, phi)
        grad = np.where(ok[:, None], grad_m, grad)
    normal = -grad / np.maximum(np.linalg.norm(grad, axis=1), 1e-30)[:, None]
    ghost = pts + 2.0 * phi[:, None] * normal
    return ShellParticles(np.ascontiguousarray(pts, REAL), np.ascontiguousarray(normal, REAL),
                          np.ascontiguousarray(ghost, REAL))


@plain(options="inline")
def place_body(k, order, grain, body_x, body_n, body_g, gx, rot, gv, gw, out_x, out_v, out_n, out_g):
    """Grain particle k: world position, velocity, normal and ghost into entry ``order[k]``."""
    p = order[k]
    g = grain[k]
    for a in range(3):
        out_x[p, a] = gx[g, a] + rot[g, a, 0] * body_x[k, 0] + rot[g, a, 1] * body_x[k, 1] + rot[g, a, 2] * body_x[k, 2]
        out_n[p, a] = rot[g, a, 0] * body_n[k, 0] + rot[g, a, 1] * body_n[k, 1] + rot[g, a, 2] * body_n[k, 2]
        out_g[p, a] = gx[g, a] + rot[g, a, 0] * body_g[k, 0] + rot[g, a, 1] * body_g[k, 1] + rot[g, a, 2] * body_g[k, 2]
    rx = out_x[p, 0] - gx[g, 0]
    ry = out_x[p, 1] - gx[g, 1]
    rz = out_x[p, 2] - gx[g, 2]
    out_v[p, 0] = gv[g, 0] + gw[g, 1] * rz - gw[g, 2] * ry
    out_v[p, 1] = gv[g, 1] + gw[g, 2] * rx - gw[g, 0] * rz
    out_v[p, 2] = gv[g, 2] + gw[g, 0] * ry - gw[g, 1] * rx


_place_body = cpu(place_body)


@numba.njit(**JIT_PARALLEL)
def place(order, grain, body_x, body_n, body_g, gx, rot, gv, gw, out_x, out_v, out_n, out_g):
    """World position, velocity, normal and ghost of boundary particles ``order[k]``.

    ``order[k]`` is the system's index of the k-th grain particle, ``grain[k]`` its grain and
    body_* its body-frame data; rot (G, 3, 3) body → world.
    """
    for k in numba.prange(order.shape[0]):
        _place_body(k, order, grain, body_x, body_n, body_g, gx, rot, gv, gw, out_x, out_v, out_n, out_g)
