"""Narrow phase and walls: node-to-level-set contacts (paper §2.1.2, eqs 3-7).

**Which nodes against which field.** For a candidate pair (i, j) both directions are tested:
the nodes of j in the level set of i, and the nodes of i in the level set of j, each node with
half the stiffness. A contact is thus the average of the two one-way evaluations, which makes
it symmetric: swapping the grains' order gives the same forces, and no choice of "master"
grain biases thin or concave features.

For a node at world position p of grain b tested in grain a: x_body = R_aᵀ(p − x_a);
φ_a(x_body) > 0 is an overlap δ = φ/|∇φ| (first-order distance to the zero level; |∇φ| < 1 near
curved voxel surfaces) along n = −R_a∇φ/|∇φ|, the outward normal of a, which is the direction
of the force on b. Forces act at the node; torques about each centre of mass; action =
reaction.

**History** is stored per (pair, node): each candidate pair owns a block of slots, one per
node of both grains; a slot's tangential spring is reset when its node separates, and a node
touching another grain uses another pair's slot, so it starts afresh. Blocks are carried from
step to step by merging the sorted pair lists.

**Dashpot.** Each node carries its spring; each contact (a pair, or a grain and a wall) one
dashpot C = 2ζ√(m* K_c), K_c the summed stiffness of its nodes in contact now, acting at their
stiffness-weighted centroid along their mean normal (:func:`sphidem.physics.contact.contact_dashpot`): the
contact is a spring–dashpot of damping ratio ζ whatever the number of nodes touching, and
rolling is free of dashpot resistance. ζ is ζ(e, p) for the contact's measured stiffening
exponent p (:mod:`sphidem.dem.restitution`), so flat, rounded and edge contacts all
restitute the requested e.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu
from ..physics.contact import contact_dashpot, node_force
from ..physics.levelset import phi_grad_flat
from ..precision import JIT, JIT_PARALLEL, REAL
from .restitution import zeta_at


@plain(options="inline")
def node_positions_body(g, x, rot, grain_shape, grain_node_start, node_start, nodes, out):
        s = grain_shape[g]
        first = node_start[s]
        base = grain_node_start[g]
        for n in range(grain_node_start[g + 1] - base):
            bx = nodes[first + n, 0]
            by = nodes[first + n, 1]
            bz = nodes[first + n, 2]
            for a in range(3):
                out[base + n, a] = x[g, a] + rot[g, a, 0] * bx + rot[g, a, 1] * by + rot[g, a, 2] * bz


_node_positions_body = cpu(node_positions_body)


@numba.njit(**JIT_PARALLEL)
def node_positions(x, rot, grain_shape, grain_node_start, node_start, nodes, out):
    """World positions of every grain's nodes: p = x_g + R_g·node."""
    for g in numba.prange(x.shape[0]):
        _node_positions_body(g, x, rot, grain_shape, grain_node_start, node_start, nodes, out)


@plain
def node_k(kn, area, per_area):
    return kn * area if per_area else kn


@plain(options="inline")
def overlap_at(a, px, py, pz, rot, r2, phi_flat, start, nx, ny, nz, ox, oy, oz, inv_h):
    """Overlap δ = φ/|∇φ| (0 if none) of the point at p − x_a = (px, py, pz) in the level set
    of grain a (its bounding radius² ``r2``, its grid ``phi_flat[start:]`` of nx × ny × nz,
    origin o, 1/spacing ``inv_h``), and a's outward normal there (0 when δ = 0)."""
    if px * px + py * py + pz * pz < r2:
        # into a's body frame: Rᵀ(p − x_a)
        bx = rot[a, 0, 0] * px + rot[a, 1, 0] * py + rot[a, 2, 0] * pz
        by = rot[a, 0, 1] * px + rot[a, 1, 1] * py + rot[a, 2, 1] * pz
        bz = rot[a, 0, 2] * px + rot[a, 1, 2] * py + rot[a, 2, 2] * pz
        phi, gx, gy, gz = phi_grad_flat(phi_flat, start, nx, ny, nz, ox, oy, oz, inv_h, bx, by, bz)
        if phi > 0.0:
            gl = math.sqrt(gx * gx + gy * gy + gz * gz)
            if gl > 1e-12:
                # outward normal of a in world: −R ∇φ/|∇φ|
                return (phi / gl, -(rot[a, 0, 0] * gx + rot[a, 0, 1] * gy + rot[a, 0, 2] * gz) / gl,
                        -(rot[a, 1, 0] * gx + rot[a, 1, 1] * gy + rot[a, 1, 2] * gz) / gl,
                        -(rot[a, 2, 0] * gx + rot[a, 2, 1] * gy + rot[a, 2, 2] * gz) / gl)
    return 0.0, 0.0, 0.0, 0.0


@plain
def node_overlap(a, b, n, x, rot, radius, grain_shape, grain_node_start, node_world, phi_flat, phi_start,
                 phi_dims, phi_origin, phi_inv_h, slot, tmp_delta, tmp_n):
    """Overlap δ of node n of grain b in the level set of grain a (:func:`overlap_at`), into
    ``tmp_delta[slot]``, with a's outward normal there into ``tmp_n[slot]`` when δ > 0 (the
    device's thread per slot)."""
    s = grain_shape[a]
    base = grain_node_start[b]
    delta, n0, n1, n2 = overlap_at(a, node_world[base + n, 0] - x[a, 0], node_world[base + n, 1] - x[a, 1],
                                   node_world[base + n, 2] - x[a, 2], rot, radius[a] * radius[a], phi_flat,
                                   phi_start[s], phi_dims[s, 0], phi_dims[s, 1], phi_dims[s, 2], phi_origin[s, 0],
                                   phi_origin[s, 1], phi_origin[s, 2], phi_inv_h[s])
    if delta > 0.0:
        tmp_n[slot, 0] = n0
        tmp_n[slot, 1] = n1
        tmp_n[slot, 2] = n2
    tmp_delta[slot] = delta


@plain
def pair_slot(k, pairs, hist_start, grain_node_start):
    """History slot k → (pair p, grain a of the field, grain b of the node, node n of b): the
    slots of pair (i, j) are the nodes of j in i's field, then those of i in j's."""
    lo = 0
    hi = pairs.shape[0]
    while hi - lo > 1:  # the pair whose block holds k: hist_start[p] ≤ k < hist_start[p + 1]
        mid = (lo + hi) // 2
        if hist_start[mid] <= k:
            lo = mid
        else:
            hi = mid
    i = pairs[lo, 0]
    j = pairs[lo, 1]
    local = k - hist_start[lo]
    nj = grain_node_start[j + 1] - grain_node_start[j]
    if local < nj:
        return lo, i, j, local
    return lo, j, i, local - nj


@plain(options="inline")
def overlap_sums(a, b, x, rot, radius, grain_shape, grain_node_start, node_start, node_area, node_world,
                 phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, fresh,
                 slot0, tmp_delta, tmp_n, hist_ft, kn_half, per_area, sign):
    """Sums over the nodes of grain b in contact with grain a: (Σk, Σkδ, count, max δ, Σk·p (3),
    Σk·sign·n (3)), ``sign`` turning the normals into one common direction for the pair; the
    springs of the nodes not in contact are reset. With ``fresh`` the overlaps are computed here
    (:func:`overlap_at`) into ``tmp_delta``/``tmp_n`` from slot ``slot0`` (the CPU: one pass over
    the nodes); without, they are read from there (the device's thread per slot wrote them)."""
    s = grain_shape[a]
    start = phi_start[s]
    nx, ny, nz = phi_dims[s, 0], phi_dims[s, 1], phi_dims[s, 2]
    ox, oy, oz = phi_origin[s, 0], phi_origin[s, 1], phi_origin[s, 2]
    inv_h = phi_inv_h[s]
    r2 = radius[a] * radius[a]
    xa, ya, za = x[a, 0], x[a, 1], x[a, 2]
    base = grain_node_start[b]
    first = node_start[grain_shape[b]]
    k_sum = kd_sum = dmax = 0.0
    cx = cy = cz = mx = my = mz = 0.0
    count = 0
    for n in range(grain_node_start[b + 1] - base):
        slot = slot0 + n
        if fresh:
            delta, n0, n1, n2 = overlap_at(a, node_world[base + n, 0] - xa, node_world[base + n, 1] - ya,
                                           node_world[base + n, 2] - za, rot, r2, phi_flat, start, nx, ny, nz,
                                           ox, oy, oz, inv_h)
            tmp_delta[slot] = delta
            if delta > 0.0:
                tmp_n[slot, 0] = n0
                tmp_n[slot, 1] = n1
                tmp_n[slot, 2] = n2
        else:
            delta = tmp_delta[slot]
            n0, n1, n2 = 0.0, 0.0, 0.0
            if delta > 0.0:
                n0, n1, n2 = tmp_n[slot, 0], tmp_n[slot, 1], tmp_n[slot, 2]
        if delta > 0.0:
            k = node_k(kn_half, node_area[first + n], per_area)
            k_sum += k
            kd_sum += k * delta
            count += 1
            dmax = max(dmax, delta)
            cx += k * node_world[base + n, 0]
            cy += k * node_world[base + n, 1]
            cz += k * node_world[base + n, 2]
            mx += k * sign * n0
            my += k * sign * n1
            mz += k * sign * n2
        else:
            hist_ft[slot, 0] = 0.0
            hist_ft[slot, 1] = 0.0
            hist_ft[slot, 2] = 0.0
    return k_sum, kd_sum, count, dmax, cx, cy, cz, mx, my, mz


@plain
def velocity_at(g, x, v, omega, px, py, pz):
    """Velocity of grain g's material point at (px, py, pz): v + ω × r."""
    r0, r1, r2 = px - x[g, 0], py - x[g, 1], pz - x[g, 2]
    return (v[g, 0] + omega[g, 1] * r2 - omega[g, 2] * r1,
            v[g, 1] + omega[g, 2] * r0 - omega[g, 0] * r2,
            v[g, 2] + omega[g, 0] * r1 - omega[g, 1] * r0)


@plain
def spring_sums(a, b, x, v, omega, grain_shape, grain_node_start, node_start, node_area, node_world,
                     slot0, tmp_delta, tmp_n, hist_ft, kn_half, kt_half, per_area, mu, dt):
    """Spring forces of the nodes of b found in a: (force on b (3), torque on b (3), torque on a (3))."""
    f0 = f1 = f2 = tb0 = tb1 = tb2 = ta0 = ta1 = ta2 = 0.0
    base = grain_node_start[b]
    first = node_start[grain_shape[b]]
    for n in range(grain_node_start[b + 1] - base):
        slot = slot0 + n
        delta = tmp_delta[slot]
        if delta <= 0.0:
            continue
        area = node_area[first + n]
        p0 = node_world[base + n, 0]
        p1 = node_world[base + n, 1]
        p2 = node_world[base + n, 2]
        vb = velocity_at(b, x, v, omega, p0, p1, p2)
        va = velocity_at(a, x, v, omega, p0, p1, p2)
        # relative velocity of b with respect to a at the node (eq 6)
        fx, fy, fz, tx, ty, tz, fn = node_force(delta, tmp_n[slot, 0], tmp_n[slot, 1], tmp_n[slot, 2],
                                                vb[0] - va[0], vb[1] - va[1], vb[2] - va[2],
                                                hist_ft[slot, 0], hist_ft[slot, 1], hist_ft[slot, 2],
                                                node_k(kn_half, area, per_area), 0.0,
                                                node_k(kt_half, area, per_area), mu, dt)
        hist_ft[slot, 0] = tx
        hist_ft[slot, 1] = ty
        hist_ft[slot, 2] = tz
        rb0, rb1, rb2 = p0 - x[b, 0], p1 - x[b, 1], p2 - x[b, 2]
        ra0, ra1, ra2 = p0 - x[a, 0], p1 - x[a, 1], p2 - x[a, 2]
        f0 += fx
        f1 += fy
        f2 += fz
        tb0 += rb1 * fz - rb2 * fy
        tb1 += rb2 * fx - rb0 * fz
        tb2 += rb0 * fy - rb1 * fx
        ta0 -= ra1 * fz - ra2 * fy
        ta1 -= ra2 * fx - ra0 * fz
        ta2 -= ra0 * fy - ra1 * fx
    return f0, f1, f2, tb0, tb1, tb2, ta0, ta1, ta2


@plain
def pair_body(p, pairs, hist_start, x, v, omega, rot, mass, radius, grain_shape, grain_node_start, node_start,
              node_area, node_world, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, fresh,
              tmp_delta, tmp_n, hist_ft, kn, kt, per_area, zeta_table, mu, dt,
              out_force_j, out_torque_i, out_torque_j, out_max_overlap, out_nodes):
    """Pair p's contact: its nodes' overlaps (computed here with ``fresh``, the CPU's one pass
    over the nodes; else read from ``tmp_delta``, ``tmp_n``, which the device's thread per slot
    wrote: :func:`overlap_sums`), the springs, the contact's dashpot, the force on j and the
    torques on i and j."""
    kn_half = 0.5 * kn
    kt_half = 0.5 * kt
    i = pairs[p, 0]
    j = pairs[p, 1]
    nj = grain_node_start[j + 1] - grain_node_start[j]
    slot_a = hist_start[p]  # nodes of j in the field of i (normals: force on j)
    slot_b = hist_start[p] + nj  # nodes of i in the field of j (normals: force on i, flipped)
    sa = overlap_sums(i, j, x, rot, radius, grain_shape, grain_node_start, node_start, node_area, node_world,
                      phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, fresh,
                      slot_a, tmp_delta, tmp_n, hist_ft, kn_half, per_area, 1.0)
    sb = overlap_sums(j, i, x, rot, radius, grain_shape, grain_node_start, node_start, node_area, node_world,
                      phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, fresh,
                      slot_b, tmp_delta, tmp_n, hist_ft, kn_half, per_area, -1.0)
    for c in range(3):
        out_force_j[p, c] = 0.0
        out_torque_i[p, c] = 0.0
        out_torque_j[p, c] = 0.0
    out_max_overlap[p] = max(sa[3], sb[3])
    out_nodes[p] = sa[2] + sb[2]
    k_contact = sa[0] + sb[0]
    if k_contact <= 0.0:
        return
    fa = spring_sums(i, j, x, v, omega, grain_shape, grain_node_start, node_start, node_area, node_world,
                          slot_a, tmp_delta, tmp_n, hist_ft, kn_half, kt_half, per_area, mu, dt)
    fb = spring_sums(j, i, x, v, omega, grain_shape, grain_node_start, node_start, node_area, node_world,
                          slot_b, tmp_delta, tmp_n, hist_ft, kn_half, kt_half, per_area, mu, dt)
    # fa: force on j, torque on j, torque on i;  fb: force on i, torque on i, torque on j
    fx = fa[0] - fb[0]
    fy = fa[1] - fb[1]
    fz = fa[2] - fb[2]
    tjx, tjy, tjz = fa[3] + fb[6], fa[4] + fb[7], fa[5] + fb[8]
    tix, tiy, tiz = fa[6] + fb[3], fa[7] + fb[4], fa[8] + fb[5]
    # the contact's dashpot at the centroid of its nodes, along their mean normal (toward j)
    cx = (sa[4] + sb[4]) / k_contact
    cy = (sa[5] + sb[5]) / k_contact
    cz = (sa[6] + sb[6]) / k_contact
    mx, my, mz = sa[7] + sb[7], sa[8] + sb[8], sa[9] + sb[9]
    ml = math.sqrt(mx * mx + my * my + mz * mz)
    if ml > 0.0:
        mx /= ml
        my /= ml
        mz /= ml
        m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
        zeta = zeta_at(zeta_table, k_contact * out_max_overlap[p] / (sa[1] + sb[1]))
        vj = velocity_at(j, x, v, omega, cx, cy, cz)
        vi = velocity_at(i, x, v, omega, cx, cy, cz)
        vn = (vj[0] - vi[0]) * mx + (vj[1] - vi[1]) * my + (vj[2] - vi[2]) * mz
        fd = -contact_dashpot(zeta, m_eff, k_contact) * vn
        dx, dy, dz = fd * mx, fd * my, fd * mz
        fx += dx
        fy += dy
        fz += dz
        rj0, rj1, rj2 = cx - x[j, 0], cy - x[j, 1], cz - x[j, 2]
        ri0, ri1, ri2 = cx - x[i, 0], cy - x[i, 1], cz - x[i, 2]
        tjx += rj1 * dz - rj2 * dy
        tjy += rj2 * dx - rj0 * dz
        tjz += rj0 * dy - rj1 * dx
        tix -= ri1 * dz - ri2 * dy
        tiy -= ri2 * dx - ri0 * dz
        tiz -= ri0 * dy - ri1 * dx
    out_force_j[p, 0] = fx
    out_force_j[p, 1] = fy
    out_force_j[p, 2] = fz
    out_torque_j[p, 0] = tjx
    out_torque_j[p, 1] = tjy
    out_torque_j[p, 2] = tjz
    out_torque_i[p, 0] = tix
    out_torque_i[p, 1] = tiy
    out_torque_i[p, 2] = tiz


_pair_body = cpu(pair_body)


@numba.njit(**JIT_PARALLEL)
def pair_forces(pairs, hist_start, x, v, omega, rot, mass, radius, grain_shape, grain_node_start,
                node_start, node_area, node_world, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h,
                tmp_delta, tmp_n, hist_ft, kn, kt, per_area, zeta_table, mu, dt,
                out_force_j, out_torque_i, out_torque_j, out_max_overlap, out_nodes):
    """Contact force on j (force on i = −that) and torques on i and j, for every pair."""
    for p in numba.prange(pairs.shape[0]):
        _pair_body(p, pairs, hist_start, x, v, omega, rot, mass, radius, grain_shape, grain_node_start,
                   node_start, node_area, node_world, phi_flat, phi_start, phi_dims, phi_origin, phi_inv_h, True,
                   tmp_delta, tmp_n, hist_ft, kn, kt, per_area, zeta_table, mu, dt,
                   out_force_j, out_torque_i, out_torque_j, out_max_overlap, out_nodes)


@plain(options="inline")
def wall_body(g, x, v, omega, mass, grain_shape, grain_node_start, node_start, node_area, node_world,
               wall_point, wall_normal, wall_ft, kn, kt, per_area, zeta_table, mu, dt, fixed,
               out_force, out_torque, out_max_overlap):
    for c in range(3):
        out_force[g, c] = 0.0
        out_torque[g, c] = 0.0
    out_max_overlap[g] = 0.0
    if fixed[g]:
        return
    base = grain_node_start[g]
    first = node_start[grain_shape[g]]
    count = grain_node_start[g + 1] - base
    for w in range(wall_point.shape[0]):
        wx, wy, wz = wall_normal[w, 0], wall_normal[w, 1], wall_normal[w, 2]
        k_contact = kd = dmax = cx = cy = cz = 0.0
        for n in range(count):
            p0 = node_world[base + n, 0]
            p1 = node_world[base + n, 1]
            p2 = node_world[base + n, 2]
            d = (p0 - wall_point[w, 0]) * wx + (p1 - wall_point[w, 1]) * wy + (p2 - wall_point[w, 2]) * wz
            if d < 0.0:
                area = node_area[first + n]
                k_node = node_k(kn, area, per_area)
                k_contact += k_node
                kd -= k_node * d
                dmax = max(dmax, -d)
                cx += k_node * p0
                cy += k_node * p1
                cz += k_node * p2
                vel = velocity_at(g, x, v, omega, p0, p1, p2)
                fx, fy, fz, tx, ty, tz, fn = node_force(-d, wx, wy, wz, vel[0], vel[1], vel[2],
                                                        wall_ft[base + n, w, 0], wall_ft[base + n, w, 1],
                                                        wall_ft[base + n, w, 2], k_node, 0.0,
                                                        node_k(kt, area, per_area), mu, dt)
                wall_ft[base + n, w, 0] = tx
                wall_ft[base + n, w, 1] = ty
                wall_ft[base + n, w, 2] = tz
                r0, r1, r2 = p0 - x[g, 0], p1 - x[g, 1], p2 - x[g, 2]
                out_force[g, 0] += fx
                out_force[g, 1] += fy
                out_force[g, 2] += fz
                out_torque[g, 0] += r1 * fz - r2 * fy
                out_torque[g, 1] += r2 * fx - r0 * fz
                out_torque[g, 2] += r0 * fy - r1 * fx
            else:
                wall_ft[base + n, w, 0] = 0.0
                wall_ft[base + n, w, 1] = 0.0
                wall_ft[base + n, w, 2] = 0.0
        if k_contact <= 0.0:
            continue
        out_max_overlap[g] = max(out_max_overlap[g], dmax)
        # the contact's dashpot at the centroid of its nodes, along the wall normal
        cx /= k_contact
        cy /= k_contact
        cz /= k_contact
        zeta = zeta_at(zeta_table, k_contact * dmax / kd)
        vel = velocity_at(g, x, v, omega, cx, cy, cz)
        fd = -contact_dashpot(zeta, mass[g], k_contact) * (vel[0] * wx + vel[1] * wy + vel[2] * wz)
        dx, dy, dz = fd * wx, fd * wy, fd * wz
        r0, r1, r2 = cx - x[g, 0], cy - x[g, 1], cz - x[g, 2]
        out_force[g, 0] += dx
        out_force[g, 1] += dy
        out_force[g, 2] += dz
        out_torque[g, 0] += r1 * dz - r2 * dy
        out_torque[g, 1] += r2 * dx - r0 * dz
        out_torque[g, 2] += r0 * dy - r1 * dx


_wall_body = cpu(wall_body)


@numba.njit(**JIT_PARALLEL)
def wall_forces(x, v, omega, mass, grain_shape, grain_node_start, node_start, node_area, node_world,
                wall_point, wall_normal, wall_ft, kn, kt, per_area, zeta_table, mu, dt, fixed,
                out_force, out_torque, out_max_overlap):
    """Forces and torques of the walls (planes, normals into the domain) on every grain."""
    for g in numba.prange(x.shape[0]):
        _wall_body(g, x, v, omega, mass, grain_shape, grain_node_start, node_start, node_area, node_world,
                   wall_point, wall_normal, wall_ft, kn, kt, per_area, zeta_table, mu, dt, fixed,
                   out_force, out_torque, out_max_overlap)


@plain(options="inline")
def gather_body(g, pairs, by_i_start, by_j_start, by_j, pair_force_j, pair_torque_i, pair_torque_j,
           wall_force, wall_torque, out_force, out_torque):
        fx = wall_force[g, 0]
        fy = wall_force[g, 1]
        fz = wall_force[g, 2]
        tx = wall_torque[g, 0]
        ty = wall_torque[g, 1]
        tz = wall_torque[g, 2]
        for p in range(by_i_start[g], by_i_start[g + 1]):
            fx -= pair_force_j[p, 0]
            fy -= pair_force_j[p, 1]
            fz -= pair_force_j[p, 2]
            tx += pair_torque_i[p, 0]
            ty += pair_torque_i[p, 1]
            tz += pair_torque_i[p, 2]
        for s in range(by_j_start[g], by_j_start[g + 1]):
            p = by_j[s]
            fx += pair_force_j[p, 0]
            fy += pair_force_j[p, 1]
            fz += pair_force_j[p, 2]
            tx += pair_torque_j[p, 0]
            ty += pair_torque_j[p, 1]
            tz += pair_torque_j[p, 2]
        out_force[g, 0] = fx
        out_force[g, 1] = fy
        out_force[g, 2] = fz
        out_torque[g, 0] = tx
        out_torque[g, 1] = ty
        out_torque[g, 2] = tz


_gather_body = cpu(gather_body)


@numba.njit(**JIT_PARALLEL)
def gather(pairs, by_i_start, by_j_start, by_j, pair_force_j, pair_torque_i, pair_torque_j,
           wall_force, wall_torque, out_force, out_torque):
    """Sum pair and wall loads per grain in a fixed order (deterministic, race-free)."""
    for g in numba.prange(out_force.shape[0]):
        _gather_body(g, pairs, by_i_start, by_j_start, by_j, pair_force_j, pair_torque_i, pair_torque_j,
           wall_force, wall_torque, out_force, out_torque)


@numba.njit(**JIT)
def pair_index(pairs, n_grains):
    """CSR of pairs by first grain (pairs are sorted by i) and by second grain (pair order)."""
    by_i_start = np.zeros(n_grains + 1, dtype=np.int64)
    by_j_start = np.zeros(n_grains + 1, dtype=np.int64)
    for p in range(pairs.shape[0]):
        by_i_start[pairs[p, 0] + 1] += 1
        by_j_start[pairs[p, 1] + 1] += 1
    for g in range(n_grains):
        by_i_start[g + 1] += by_i_start[g]
        by_j_start[g + 1] += by_j_start[g]
    fill = by_j_start[:-1].copy()
    by_j = np.empty(pairs.shape[0], dtype=np.int64)
    for p in range(pairs.shape[0]):
        j = pairs[p, 1]
        by_j[fill[j]] = p
        fill[j] += 1
    return by_i_start, by_j_start, by_j


@numba.njit(**JIT)
def carry_history(old_pairs, old_start, old_ft, new_pairs, new_start, new_ft, n_grains):
    """Copy the history blocks of pairs present in both sorted lists; new pairs start at zero."""
    new_ft[:] = 0.0
    o = 0
    for p in range(new_pairs.shape[0]):
        key = new_pairs[p, 0] * n_grains + new_pairs[p, 1]
        while o < old_pairs.shape[0] and old_pairs[o, 0] * n_grains + old_pairs[o, 1] < key:
            o += 1
        if o < old_pairs.shape[0] and old_pairs[o, 0] * n_grains + old_pairs[o, 1] == key:
            size = new_start[p + 1] - new_start[p]
            for s in range(size):
                for c in range(3):
                    new_ft[new_start[p] + s, c] = old_ft[old_start[o] + s, c]


def history_for(pairs, state, grain_node_start, n_grains):
    """(hist_start (P + 1,), hist_ft (H, 3)) of the sorted pair list ``pairs``: a block of slots
    per pair, one per node of both grains, with the springs of the pairs already in ``state``
    carried over and the others at zero."""
    sizes = (grain_node_start[pairs[:, 0] + 1] - grain_node_start[pairs[:, 0]]
             + grain_node_start[pairs[:, 1] + 1] - grain_node_start[pairs[:, 1]])
    hist_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    hist_ft = np.empty((int(hist_start[-1]), 3), REAL)
    carry_history(state.pairs, state.hist_start, state.hist_ft, pairs, hist_start, hist_ft, n_grains)
    return hist_start, hist_ft
