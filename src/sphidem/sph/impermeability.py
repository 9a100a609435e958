"""Impermeable solids: no fluid particle behind a tank wall's surface or inside a grain.

An mDBC boundary particle takes the density of the fluid at its ghost node, mirrored across the
surface into the water (English et al. 2022); it does not see a fluid particle that comes close
to the particle itself. A fluid particle that reaches the first layer of boundary particles
(pushed by gravity in a thin layer, at an impact, squeezed between two solids) therefore meets
no pressure that grows as it goes on, and passes through the wall: measured in
``docs/validation/leaks`` (with DBC the wall particles' own density rises as fluid approaches
them, and the water stays about dp/2 further out).

The condition the surface must hold is impermeability, (v − v_s)·n ≥ 0 on the surface. After
each step, a fluid particle found behind a solid's exact surface (the tank's planes; a grain's
level set φ > 0) is put back onto the surface along its normal n (pointing into the fluid), and
its velocity relative to the surface loses its normal component if that points into the solid
(a perfectly inelastic contact, :func:`sphidem.physics.impermeability.surface_contact`). The momentum it loses goes to the
grain (:mod:`sphidem.coupling.coupled_step`); a tank wall takes it. Every correction is counted
with the volume of water it moves back across the surface, the depth and the impulse (``FluidState.penetration``,
in ``leaks.csv`` and ``summary.json``), so that the correction is seen, not hidden.
DualSPHysics 5.4 has a velocity control with the same purpose (``NoPenetration``, for its
mDBC slip modes). ``sph.impermeable = false`` turns it off.
"""

import math

import numba
import numpy as np
from numba import prange

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..physics.impermeability import surface_contact, two_surface_contact
from ..physics.levelset import phi_grad_flat
from ..precision import JIT_PARALLEL, REAL

WALL = -2
"""``solid_surfaces``' name for the tank walls among the solids a particle was put out of"""
MARGIN = 1e-4
"""A corrected particle ends this fraction of dp outside the surface, so that round-off and the
surface's curvature leave it strictly outside (φ < 0)."""

PASSES = 8
"""Passes of :func:`solid_surfaces` at most: out of a lens, along it to its rim, out of the one
solid left there, and room for a third solid on the way."""

COUNTERS = ("wall_corrections", "wall_volume", "wall_impulse", "grain_corrections", "grain_volume",
            "grain_impulse", "grain_impulse_x", "grain_impulse_y", "grain_impulse_z", "max_depth",
            "lens_moves", "lens_distance", "lens_longest")
"""``FluidState.penetration`` keys: corrections (particle-steps); the volume of water moved back
across the surface, Σ (m/ρ)^⅔·depth (a particle's cross-section times how far it had crossed,
m³); the impulse Σ m|Δv| (N·s); the deepest correction (m); per tank walls and grains; the
net impulse the grains received, −Σ m Δv (N·s, x y z); and the particles moved along a slab
lens to its rim (:func:`lens_exit`): particle-steps, the distance Σ s and the longest s (m)."""


@plain(options="inline")
def tank_plane_body(i, x, v, size, open_top, margin, depth, dv):
    """Particle i of :func:`tank_planes`."""
    top = size[2]
    d = 0.0
    dv0 = 0.0
    dv1 = 0.0
    dv2 = 0.0
    sides = (not open_top) or x[i, 2] <= top
    for a in range(3):
        lo = x[i, a] < 0.0
        hi = x[i, a] > size[a] and (sides if a < 2 else not open_top)
        if lo or hi:
            n = 1.0 if lo else -1.0
            da = -x[i, a] if lo else x[i, a] - size[a]
            sx, sy, sz, cx, cy, cz = surface_contact(da + margin, n if a == 0 else 0.0,
                                               n if a == 1 else 0.0, n if a == 2 else 0.0,
                                               v[i, 0], v[i, 1], v[i, 2])
            x[i, 0] += sx
            x[i, 1] += sy
            x[i, 2] += sz
            v[i, 0] += cx
            v[i, 1] += cy
            v[i, 2] += cz
            dv0 += cx
            dv1 += cy
            dv2 += cz
            d = max(d, da)
    depth[i] = d
    dv[i, 0] = dv0
    dv[i, 1] = dv1
    dv[i, 2] = dv2


_tank_plane_body = cpu(tank_plane_body)


@numba.njit(**JIT_PARALLEL)
def tank_planes(x, v, size, open_top, margin, depth, dv):
    """Impermeable tank walls, the planes 0 and ``size`` of each axis (no top plane when
    ``open_top``; above an open top's height the side planes do not reach). Corrects x, v in
    place; ``depth`` (N,) m and ``dv`` (N, 3) m/s receive each particle's correction (0 if none)."""
    for i in prange(x.shape[0]):
        _tank_plane_body(i, x, v, size, open_top, margin, depth, dv)


class GrainBins:
    """Grains binned by centre on a grid of cells no smaller than the largest bounding diameter:
    a point inside a grain's bounding sphere lies in that grain's cell or a neighbouring one."""

    def __init__(self, centres, radius):
        centres = np.asarray(centres, REAL).reshape(-1, 3)
        rmax = float(np.max(radius)) if len(radius) else 1.0
        self.cell = 2.0 * rmax
        self.lo = (centres.min(axis=0) - self.cell) if len(centres) else np.zeros(3, REAL)
        span = (centres.max(axis=0) + self.cell - self.lo) if len(centres) else np.ones(3, REAL)
        self.dims = np.maximum(np.ceil(span / self.cell).astype(np.int64), 1)
        idx = np.floor((centres - self.lo) / self.cell).astype(np.int64)
        flat = idx[:, 0] + self.dims[0] * (idx[:, 1] + self.dims[1] * idx[:, 2])
        self.order = np.argsort(flat, kind="stable").astype(np.int64)
        ncell = int(np.prod(self.dims))
        self.start = np.searchsorted(flat[self.order], np.arange(ncell + 1)).astype(np.int64)


@plain(options="inline")
def _deepest_grains(px, py, pz, gx, rot, shape_of, radius, phi_flat, phi_start, phi_dims, phi_origin,
                    phi_inv_h, bins_lo, inv_cell, bins_dims, bins_start, bins_order):
    """The two grains the point lies deepest inside (φ > 0): (k1, d1, n1x, n1y, n1z, k2, d2, n2x,
    n2y, n2z), depth d = φ/|∇φ| (m), n = −R∇φ/|∇φ| into the fluid; k = −1 where none."""
    cx = int(math.floor((px - bins_lo[0]) * inv_cell))
    cy = int(math.floor((py - bins_lo[1]) * inv_cell))
    cz = int(math.floor((pz - bins_lo[2]) * inv_cell))
    k1 = -1
    k2 = -1
    d1 = 0.0
    d2 = 0.0
    n1x = n1y = n1z = 0.0
    n2x = n2y = n2z = 0.0
    for zz in range(max(cz - 1, 0), min(cz + 1, bins_dims[2] - 1) + 1):
        for yy in range(max(cy - 1, 0), min(cy + 1, bins_dims[1] - 1) + 1):
            for xx in range(max(cx - 1, 0), min(cx + 1, bins_dims[0] - 1) + 1):
                c = xx + bins_dims[0] * (yy + bins_dims[1] * zz)
                for m in range(bins_start[c], bins_start[c + 1]):
                    k = bins_order[m]
                    rx = px - gx[k, 0]
                    ry = py - gx[k, 1]
                    rz = pz - gx[k, 2]
                    if rx * rx + ry * ry + rz * rz >= radius[k] * radius[k]:
                        continue
                    # body frame: r_body = Rᵀ r
                    bx = rot[k, 0, 0] * rx + rot[k, 1, 0] * ry + rot[k, 2, 0] * rz
                    by = rot[k, 0, 1] * rx + rot[k, 1, 1] * ry + rot[k, 2, 1] * rz
                    bz = rot[k, 0, 2] * rx + rot[k, 1, 2] * ry + rot[k, 2, 2] * rz
                    s = shape_of[k]
                    phi, g0, g1, g2 = phi_grad_flat(phi_flat, phi_start[s], phi_dims[s, 0], phi_dims[s, 1],
                                                    phi_dims[s, 2], phi_origin[s, 0], phi_origin[s, 1],
                                                    phi_origin[s, 2], phi_inv_h[s], bx, by, bz)
                    gn = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
                    if phi <= 0.0 or gn == 0.0:
                        continue
                    d = phi / gn
                    nx = -(rot[k, 0, 0] * g0 + rot[k, 0, 1] * g1 + rot[k, 0, 2] * g2) / gn
                    ny = -(rot[k, 1, 0] * g0 + rot[k, 1, 1] * g1 + rot[k, 1, 2] * g2) / gn
                    nz = -(rot[k, 2, 0] * g0 + rot[k, 2, 1] * g1 + rot[k, 2, 2] * g2) / gn
                    if d > d1:
                        k2, d2, n2x, n2y, n2z = k1, d1, n1x, n1y, n1z
                        k1, d1, n1x, n1y, n1z = k, d, nx, ny, nz
                    elif d > d2:
                        k2, d2, n2x, n2y, n2z = k, d, nx, ny, nz
    return k1, d1, n1x, n1y, n1z, k2, d2, n2x, n2y, n2z


@plain(options="inline")
def _deepest_plane(px, py, pz, size, open_top):
    """The tank plane the point lies deepest behind: (depth (m), n into the tank); depth 0 if none."""
    sides = (not open_top) or pz <= size[2]
    d = 0.0
    nx = ny = nz = 0.0
    if -px > d:
        d, nx, ny, nz = -px, 1.0, 0.0, 0.0
    if sides and px - size[0] > d:
        d, nx, ny, nz = px - size[0], -1.0, 0.0, 0.0
    if -py > d:
        d, nx, ny, nz = -py, 0.0, 1.0, 0.0
    if sides and py - size[1] > d:
        d, nx, ny, nz = py - size[1], 0.0, -1.0, 0.0
    if -pz > d:
        d, nx, ny, nz = -pz, 0.0, 0.0, 1.0
    if not open_top and pz - size[2] > d:
        d, nx, ny, nz = pz - size[2], 0.0, 0.0, -1.0
    return d, nx, ny, nz


@plain
def _solids_at(px, py, pz, gx, rot, shape_of, radius, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h,
               bins_lo, inv_cell, bins_dims, bins_start, bins_order, walls, size, open_top):
    """How many solids the point lies in (0, 1, or 2 for two or more), and its depth in the
    deepest (m) with that solid's normal n into the fluid: (count, depth, nx, ny, nz)."""
    k1, d1, n1x, n1y, n1z, k2, _, _, _, _ = _deepest_grains(px, py, pz, gx, rot, shape_of, radius, phi_flat,
                                                            phi_start, phi_dims, phi_origin, phi_inv_h, bins_lo,
                                                            inv_cell, bins_dims, bins_start, bins_order)
    dw = wx = wy = wz = 0.0
    if walls:
        dw, wx, wy, wz = _deepest_plane(px, py, pz, size, open_top)
    count = (1 if k1 >= 0 else 0) + (1 if k2 >= 0 else 0) + (1 if dw > 0.0 else 0)
    if dw > d1:
        return min(count, 2), dw, wx, wy, wz
    return min(count, 2), d1, n1x, n1y, n1z


@plain
def lens_exit(px, py, pz, nx, ny, nz, sx, sy, sz, reach, h, margin, gx, rot, shape_of, radius, phi_flat,
              phi_start, phi_dims, phi_origin, phi_inv_h, bins_lo, inv_cell, bins_dims, bins_start, bins_order,
              walls, size, open_top):
    """The nearest way out of a slab lens, the overlap of two flat faces pressed together (a cube
    on the floor or on a cube), normals n and about −n, where a step along either normal only
    enters the other solid. The lens ends sideways, at the rim of the faces' contact: along 8
    directions t ⟂ n (every 45°; and s's part ⟂ n, where the faces open apart, if it has one) the
    points q = p + k h t, k = 1, 2, ... up to ``reach`` (m), are tested until q lies in no solid,
    or in one whose surface is at most h away along its normal, with nothing beyond. Returns (the
    shortest such distance, t), or (0, 0, 0, 0) if there is none within reach."""
    # a basis (e1, e2) of the plane ⟂ n, from the axis least aligned with n
    if abs(nx) < 0.9:
        ax, ay, az = 1.0, 0.0, 0.0
    else:
        ax, ay, az = 0.0, 1.0, 0.0
    an = ax * nx + ay * ny + az * nz
    e1x = ax - an * nx
    e1y = ay - an * ny
    e1z = az - an * nz
    e1n = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    e1x /= e1n
    e1y /= e1n
    e1z /= e1n
    e2x = ny * e1z - nz * e1y
    e2y = nz * e1x - nx * e1z
    e2z = nx * e1y - ny * e1x
    sn = sx * nx + sy * ny + sz * nz
    tsx = sx - sn * nx
    tsy = sy - sn * ny
    tsz = sz - sn * nz
    tsn = math.sqrt(tsx * tsx + tsy * tsy + tsz * tsz)
    best = 0.0
    bx = by = bz = 0.0
    for j in range(9):
        if j < 8:
            c = math.cos(0.25 * math.pi * j)
            s = math.sin(0.25 * math.pi * j)
            tx = c * e1x + s * e2x
            ty = c * e1y + s * e2y
            tz = c * e1z + s * e2z
        else:
            if tsn < 1e-9:
                break
            tx = tsx / tsn
            ty = tsy / tsn
            tz = tsz / tsn
        k = 1
        while k * h <= reach and (best == 0.0 or k * h < best):
            qx = px + k * h * tx
            qy = py + k * h * ty
            qz = pz + k * h * tz
            count, d, mx, my, mz = _solids_at(qx, qy, qz, gx, rot, shape_of, radius, phi_flat, phi_start,
                                              phi_dims, phi_origin, phi_inv_h, bins_lo, inv_cell, bins_dims,
                                              bins_start, bins_order, walls, size, open_top)
            if count == 1 and d <= h:  # out along that solid's normal: into nothing?
                d += margin
                count = _solids_at(qx + d * mx, qy + d * my, qz + d * mz, gx, rot, shape_of, radius, phi_flat,
                                   phi_start, phi_dims, phi_origin, phi_inv_h, bins_lo, inv_cell, bins_dims,
                                   bins_start, bins_order, walls, size, open_top)[0]
            if count == 0:
                best = k * h
                bx, by, bz = tx, ty, tz
                break
            k += 1
    return best, bx, by, bz


@plain
def _surface_velocity(k, px, py, pz, gx, gv, gw):
    rx = px - gx[k, 0]
    ry = py - gx[k, 1]
    rz = pz - gx[k, 2]
    return (gv[k, 0] + gw[k, 1] * rz - gw[k, 2] * ry, gv[k, 1] + gw[k, 2] * rx - gw[k, 0] * rz,
            gv[k, 2] + gw[k, 0] * ry - gw[k, 1] * rx)


@plain
def _approach(k, nx, ny, nz, wx, wy, wz, p, v, gx, gv, gw):
    """The normal of solid k (a grain, or the wall w where k < 0) and the particle's normal speed
    relative to that surface, (v − v_s)·n (negative: approaching)."""
    if k < 0:
        return wx, wy, wz, v[0] * wx + v[1] * wy + v[2] * wz
    sx, sy, sz = _surface_velocity(k, p[0], p[1], p[2], gx, gv, gw)
    return nx, ny, nz, (v[0] - sx) * nx + (v[1] - sy) * ny + (v[2] - sz) * nz


@plain(options="inline")
def solid_surface_body(i, x, v, gx, gv, gw, rot, shape_of, radius, phi_flat, phi_start, phi_dims,
                       phi_origin, phi_inv_h, bins_lo, bins_cell, bins_dims, bins_start, bins_order,
                       walls, size, open_top, margin, max_step, depth, who, dv, wall_depth, wall_dv, slide):
    """Particle i of :func:`solid_surfaces`."""
    inv_cell = 1.0 / bins_cell
    for q in range(3):
        depth[i, q] = 0.0
        who[i, q] = -1
        for a in range(3):
            dv[i, q, a] = 0.0
    wall_depth[i] = 0.0
    wall_dv[i, 0] = 0.0
    wall_dv[i, 1] = 0.0
    wall_dv[i, 2] = 0.0
    slide[i] = 0.0
    last = -1  # the solid the previous pass put the particle out of: a grain, WALL, or -1
    lx = ly = lz = 0.0  # its outward normal there
    for _ in range(PASSES):
        k1, d1, n1x, n1y, n1z, k2, d2, n2x, n2y, n2z = _deepest_grains(
            x[i, 0], x[i, 1], x[i, 2], gx, rot, shape_of, radius, phi_flat, phi_start, phi_dims,
            phi_origin, phi_inv_h, bins_lo, inv_cell, bins_dims, bins_start, bins_order)
        dw = wx = wy = wz = 0.0
        if walls:
            dw, wx, wy, wz = _deepest_plane(x[i, 0], x[i, 1], x[i, 2], size, open_top)
        if k1 < 0 and dw == 0.0:
            break
        # the second solid: another grain, or a wall
        two = k2 >= 0 or (k1 >= 0 and dw > 0.0)
        if k1 >= 0 and k2 < 0 and dw > 0.0:
            d2, n2x, n2y, n2z = dw, wx, wy, wz
        if not two and last != -1 and last != (k1 if k1 >= 0 else WALL) and (k1 >= 0 or last >= 0):
            # out of one solid into the next (between two grains, or a grain and the floor,
            # put out of each in turn): both at once, the one just left at depth 0 along its
            # normal there, or the passes alternate and end inside one of them
            two = True
            if k1 < 0:  # in the wall now, out of grain `last` before
                k1, d1, n1x, n1y, n1z = -1, dw, wx, wy, wz
                k2, d2, n2x, n2y, n2z = last, 0.0, lx, ly, lz
            elif last == WALL:
                k2, d2, n2x, n2y, n2z = -1, 0.0, lx, ly, lz
                wx, wy, wz = lx, ly, lz
            else:
                k2, d2, n2x, n2y, n2z = last, 0.0, lx, ly, lz
        if two:
            last = -1
        else:
            if k1 < 0:  # a wall only
                d1, n1x, n1y, n1z = dw, wx, wy, wz
            last = k1 if k1 >= 0 else WALL
            lx, ly, lz = n1x, n1y, n1z
        if not two:
            ux = n1x
            uy = n1y
            uz = n1z
            step = d1 + margin
        else:
            ux = n1x + n2x
            uy = n1y + n2y
            uz = n1z + n2z
            un = math.sqrt(ux * ux + uy * uy + uz * uz)
            # along u = (n1 + n2)/|n1 + n2| each depth falls by s u·n_i = s|n1 + n2|/2: the
            # step that clears both tangent planes at once (near a contact's lens the normals
            # are nearly opposite and the way out is sideways)
            need = 2.0 * max(d1, d2) / un + margin if un >= 1e-6 else math.inf
            if un >= 1e-6:
                ux /= un
                uy /= un
                uz /= un
            # taken where it is at most dp and lands in no solid: with the normals nearly
            # opposite (two flat faces pressed together, or a cube's bottom edge on the floor
            # beside its neighbour) u is the small difference of two normals, as much the level
            # set's wobble as the gap's opening, and a step of several mm along it lands as
            # often in the next lens
            wedge = need <= max_step and _solids_at(
                x[i, 0] + need * ux, x[i, 1] + need * uy, x[i, 2] + need * uz, gx, rot, shape_of, radius,
                phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, bins_lo, inv_cell, bins_dims, bins_start,
                bins_order, walls, size, open_top)[0] == 0
            if wedge:
                step = need
            else:
                # Between two flat faces pressed together (a cube on a cube or on the floor) the
                # lens is a slab, u·n_i → 0 and that step without bound (0.5 m was seen), while
                # along either normal the particle only enters the other solid: out to the
                # slab's rim, found by marching along it (the lens lies within the smaller grain)
                kr = k1 if k2 < 0 else (k2 if k1 < 0 else (k1 if radius[k1] < radius[k2] else k2))
                s, tx, ty, tz = lens_exit(x[i, 0], x[i, 1], x[i, 2], n1x, n1y, n1z, ux, uy, uz,
                                          2.0 * radius[kr], 0.25 * max_step, margin, gx, rot,
                                          shape_of, radius, phi_flat, phi_start, phi_dims, phi_origin,
                                          phi_inv_h, bins_lo, inv_cell, bins_dims, bins_start, bins_order,
                                          walls, size, open_top)
                if s > 0.0:
                    ux, uy, uz = tx, ty, tz
                    step = s
                    slide[i] += s
                elif need <= max_step:  # no way out within reach: the step that clears both planes
                    step = need
                elif un < 1e-6:  # or along the deeper normal
                    ux, uy, uz = n1x, n1y, n1z
                    step = d1 + margin
                else:
                    step = max_step
        x[i, 0] += step * ux
        x[i, 1] += step * uy
        x[i, 2] += step * uz
        # the velocity: no approach into either solid, relative to its surface
        m1x, m1y, m1z, u1 = _approach(k1, n1x, n1y, n1z, wx, wy, wz, x[i], v[i], gx, gv, gw)
        a = max(-u1, 0.0)
        b = 0.0
        m2x = m2y = m2z = 0.0
        if two:
            m2x, m2y, m2z, u2 = _approach(k2, n2x, n2y, n2z, wx, wy, wz, x[i], v[i], gx, gv, gw)
            a, b = two_surface_contact(u1, u2, m1x * m2x + m1y * m2y + m1z * m2z)
        for side in range(2 if two else 1):
            if side == 0:
                k, cx, cy, cz, dk = k1, a * m1x, a * m1y, a * m1z, d1
            else:
                k, cx, cy, cz, dk = k2, b * m2x, b * m2y, b * m2z, d2
            v[i, 0] += cx
            v[i, 1] += cy
            v[i, 2] += cz
            if k < 0:
                wall_depth[i] = max(wall_depth[i], dk)
                wall_dv[i, 0] += cx
                wall_dv[i, 1] += cy
                wall_dv[i, 2] += cz
            else:
                q = 0
                while q < 2 and who[i, q] >= 0 and who[i, q] != k:
                    q += 1
                who[i, q] = k
                depth[i, q] = max(depth[i, q], dk)
                dv[i, q, 0] += cx
                dv[i, q, 1] += cy
                dv[i, q, 2] += cz


_solid_surface_body = cpu(solid_surface_body)


@numba.njit(**JIT_PARALLEL)
def solid_surfaces(x, v, gx, gv, gw, rot, shape_of, radius, phi_flat, phi_start, phi_dims,
                   phi_origin, phi_inv_h, bins_lo, bins_cell, bins_dims, bins_start, bins_order,
                   walls, size, open_top, margin, max_step, depth, who, dv, wall_depth, wall_dv, slide):
    """Impermeable grains and tank planes together. A fluid particle with φ > 0 in a grain's level
    set goes onto that surface along n = −∇φ/|∇φ| (world frame) and loses its inward velocity
    relative to the surface, v_s = v_G + ω × (x − x_G); behind a plane, likewise with the wall at
    rest (:func:`tank_planes`; only if ``walls``, the tank [0, ``size``]). Where it is inside two solids at once (in the lens where two grains,
    or a grain and a wall, overlap by their contact), it moves along the sum of their normals,
    out of the lens sideways, as far as clears both tangent planes: 2 max(d1, d2)/|n1 + n2|, at
    most ``max_step`` (m) a pass; where that is not enough (a slab between two flat faces), along
    the slab to its rim (:func:`lens_exit`; ``slide`` (N,) m receives the distance). Up to 8
    passes. Corrects x, v in place; ``depth`` (N, 3) m, ``who``
    (N, 3) grain (−1: none) and ``dv`` (N, 3, 3) m/s receive the corrections per grain (up to three
    grains), ``wall_depth`` (N,) and ``wall_dv`` (N, 3) those against the walls."""
    for i in prange(x.shape[0]):
        _solid_surface_body(i, x, v, gx, gv, gw, rot, shape_of, radius, phi_flat, phi_start, phi_dims,
                            phi_origin, phi_inv_h, bins_lo, bins_cell, bins_dims, bins_start, bins_order,
                            walls, size, open_top, margin, max_step, depth, who, dv, wall_depth, wall_dv,
                            slide)


def new_counters():
    """Zeroed ``FluidState.penetration`` counters (:data:`COUNTERS`)."""
    return {k: 0.0 for k in COUNTERS}


def tally(counters, prefix, depth, dv, mass, rho):
    """Add the corrections of one pass (depth (N,) or (N, k) m, dv (N, 3) or (N, k, 3) m/s) to
    ``counters`` under ``prefix`` ("wall" or "grain"); returns whether there was any."""
    hit = depth > 0.0
    if not hit.any():
        return False
    area = (mass / rho) ** (2.0 / 3.0)
    area = area[:, None] if depth.ndim == 2 else area
    counters[f"{prefix}_corrections"] += float(hit.sum())
    counters[f"{prefix}_volume"] += float(np.sum(area * depth))
    counters[f"{prefix}_impulse"] += float(mass * np.sum(np.linalg.norm(dv, axis=-1)))
    if prefix == "grain":
        net = -mass * dv.reshape(-1, 3).sum(axis=0)
        for a, k in enumerate("xyz"):
            counters[f"grain_impulse_{k}"] += float(net[a])
    counters["max_depth"] = max(counters["max_depth"], float(depth.max()))
    return True


def tally_slides(counters, slide):
    """Add the moves along slab lenses of one pass (``slide`` (N,) m) to ``counters``."""
    moved = slide > 0.0
    if moved.any():
        counters["lens_moves"] += float(moved.sum())
        counters["lens_distance"] += float(slide.sum())
        counters["lens_longest"] = max(counters["lens_longest"], float(slide.max()))
