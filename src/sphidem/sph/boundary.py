"""Boundary particles: tank walls, DBC and mDBC densities, and the fluid load on bodies.

**DBC** (Crespo et al. 2007; DualSPHysics v5 §2.4): boundary particles carry a density that
evolves by the continuity equation over their fluid neighbours,
dρ_b/dt = ρ_b Σ_f (m_f/ρ_f) v_bf·∇_bW_bf, clamped at ρ ≥ ρ0, and enter the fluid's momentum
equation like fluid particles.

**mDBC** (English et al. 2022, eqs. 10-13): each boundary particle b has a ghost node g
mirrored across the wall surface. The density and its gradient at g come from a first-order
(Liu & Liu) corrected SPH interpolation over the fluid neighbours of g,

  [Σ V W        Σ V W d_l    ] [ρ_g   ]   [Σ V W ρ_j   ]
  [Σ V ∂_kW     Σ V ∂_kW d_l ] [∂_lρ_g] = [Σ V ∂_kW ρ_j],  d = r_j − r_g, V = m_j/ρ_j,

extrapolated back: ρ_b = ρ_g + (r_b − r_g)·∇ρ_g. When |det| of the 4×4 matrix is below a
threshold the Shepard value ρ_S = Σ V W ρ_j / Σ V W is used. ρ_S is the value at the
kernel-weighted centroid r_c = r_g + Σ V W d / Σ V W of the neighbours (exactly so for a linear
field), not at r_g: next to a corner or the free surface r_c lies a spacing or more inside the
water. It is therefore carried from r_c to the particle with the hydrostatic gradient,
ρ_b = ρ_S + ρ0 g·(r_b − r_c)/c0² (the "pressure cloning" of later DualSPHysics versions, from
the centroid). ρ0 when g has no fluid neighbour. As for DBC the result is clamped at ρ ≥ ρ0,
so that walls never pull on the fluid. A particle with no fluid particle within 2h of itself is
not evaluated: its density and wet flag stay as they were in the arrays given (the last density;
the CPU backend's fresh wet flags are 1): no pair reads them, since every pair
term carries F(r), zero beyond 2h (the deeper layers of a wall under the water: a third of
those with fluid at the ghost in a tank at rest).

**Dry boundary particles** (``sph.mdbc_dry``). A boundary particle stands for the water
mirrored across the wall at its ghost node. Where the ghost node lies above the free surface
(side walls above the water line) there is no water to mirror, and such a particle should not
act on the fluid: with the pair pressure term −m(P_a + P_b)/(ρ_aρ_b)∇W it would still push the
surface particles next to the wall down and inwards with their own pressure P_a (in a
0.1 × 0.05 m tank with dp = H/10 this raises the mid-depth pressure by 4 % when every
particle is wet). The **ghost test** calls a ghost *wet* when the Shepard density carried hydrostatically
from r_c to r_g, ρ_S + ρ0 g·(r_g − r_c)/c0², exceeds ρ0 (positive gauge pressure at the
ghost), else *dry*; dry particles (wet = 0) drop out of the pressure term of the momentum
equation in both directions (fluid pass and boundary pass), and keep continuity and artificial
viscosity. That test alone ("hydrostatic") misjudges impacts: the fluid around a ghost node is
often in tension on average (ρ_S < ρ0) while the fluid particle arriving at the wall is
compressed to tens of kPa, and with its wall neighbours dry nothing stops it (a block thrown
on the floor at 3 m/s falls through it, ``tests/sph/test_sph_impact.py``). What remains of
the leaks with mDBC, that a boundary particle does not see fluid near itself, only near its
ghost, is taken back by the impermeability correction (:mod:`sphidem.sph.impermeability`). The default, **"pressure"**, therefore
keeps every wall neighbour of a fluid particle whose pressure exceeds the hydrostatic pressure
one kernel support deep, P_a > ρ0 g·2h, in the pressure term (the same pair rule in the
boundary pass, so that the action equals the reaction): in still water only particles within
about 2h of the surface can see a dry wall particle, and they stay below that pressure.
**"none"** makes every particle wet, as DualSPHysics' mDBC does. DBC particles are always wet.

Boundary particles are structure-of-arrays (see :class:`BoundaryParticles`) with a body id
(−1 = fixed wall); moving bodies (rigid grains) give their particles a velocity and ghost nodes
(r_g = r_b + 2φ(r_b)·n_out from a level set). Each boundary particle also receives the
acceleration a_b from its fluid neighbours (pressure and viscous terms of the momentum
equation), from which :func:`body_force_torque` sums the fluid force m_b a_b and torque per body.
"""

from dataclasses import dataclass

import math

import numba
import numpy as np
from numba import prange

from ..backends.compile import plain
from ..backends.cpu.compiler import cpu, cpu_mixed
from ..physics.kernel import wendland_f_near, wendland_wf_near
from ..physics.mdbc import linear_extrapolation, solve4
from ..physics.sph_pairs import continuity_pair, momentum_pair
from ..precision import INDEX, JIT_PAIRS_PARALLEL, REAL, real, wide
from .cell_walk import REACH, block_empty, cell_coords, cell_range, point_within, row_window
from .columns import position_columns

FIXED_WALL = -1
"""Body id of the fixed tank walls."""

DRY_TESTS = ("pressure", "hydrostatic", "none")
"""``sph.mdbc_dry``, see the module text; the first is the default."""


@dataclass
class BoundaryParticles:
    """Boundary particles, structure of arrays (M particles).

    x (M,3) m position; v (M,3) m/s velocity; normal (M,3) unit outward normal of the body
    surface (pointing into the fluid); ghost (M,3) m mDBC ghost node; body (M,) int body id,
    −1 for the fixed walls.
    """

    x: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    ghost: np.ndarray
    body: np.ndarray

    def __len__(self):
        return self.x.shape[0]

    @staticmethod
    def concatenate(parts):
        """One set of boundary particles from several."""
        return BoundaryParticles(*(np.ascontiguousarray(np.concatenate([getattr(p, f) for p in parts]))
                                   for f in ("x", "v", "normal", "ghost", "body")))


def _axis_coords(length, dp, n_layers, upper):
    """Coordinates of the wall particles along one axis of the box [0, length]: the layers
    −(k + ½)dp (and length + (k + ½)dp), and between them the in-plane sites (i + ½)s with
    s = length/round(length/dp). Where length is a multiple of dp, s = dp and the sites are
    the fluid's lattice; otherwise the spacing is stretched to fit (by at most a factor
    1 ± 1/(2 round(length/dp))) rather than left with a seam of up to 2 dp between the last
    site and the far wall's first layer, which the fluid runs through."""
    n_in = max(int(round(length / dp)), 1)
    inner = (np.arange(n_in) + 0.5) * (length / n_in)
    lower = -(np.arange(n_layers)[::-1] + 0.5) * dp
    parts = [lower, inner]
    if upper:
        parts.append(length + (np.arange(n_layers) + 0.5) * dp)
    return np.concatenate(parts), n_layers, n_layers + n_in


def wall_layers(h, dp):
    """Number of boundary layers needed to cover the kernel support 2h: ceil(2h/dp)."""
    return int(math.ceil(2.0 * h / dp - 1e-9))


def tank_walls(size, dp, n_layers, body=FIXED_WALL):
    """Floor and four side walls of the open box [0, size] as layers of boundary particles.

    Particles sit on the lattice (i + ½)dp, the fluid's lattice, so the wall surface is half a
    spacing from the first layer on both sides (the mDBC convention); along a side that is
    not a multiple of dp the in-plane spacing is stretched to fit (:func:`_axis_coords`). The ghost node of a
    particle is its mirror image through the nearest point of the box (edges and corners
    mirror through the edge or corner); the normal points from the particle to that point.
    """
    size = np.asarray(size, dtype=REAL)
    cx, ix0, ix1 = _axis_coords(size[0], dp, n_layers, True)
    cy, iy0, iy1 = _axis_coords(size[1], dp, n_layers, True)
    cz, iz0, iz1 = _axis_coords(size[2], dp, n_layers, False)
    gx, gy, gz = np.meshgrid(cx, cy, cz, indexing="ij")
    jx, jy, jz = np.meshgrid(np.arange(cx.size), np.arange(cy.size), np.arange(cz.size),
                             indexing="ij")
    inside = ((jx >= ix0) & (jx < ix1) & (jy >= iy0) & (jy < iy1) & (jz >= iz0) & (jz < iz1))
    keep = ~inside
    x = np.stack([gx[keep], gy[keep], gz[keep]], axis=1).astype(REAL)
    surf = np.clip(x, 0.0, size)
    d = surf - x
    normal = d / np.linalg.norm(d, axis=1)[:, None]
    ghost = 2.0 * surf - x
    m = x.shape[0]
    return BoundaryParticles(x=np.ascontiguousarray(x), v=np.zeros((m, 3), REAL),
                             normal=np.ascontiguousarray(normal), ghost=np.ascontiguousarray(ghost),
                             body=np.full(m, body, dtype=INDEX))


# --------------------------------------------------------------------------------------------
# mDBC density at the boundary particles


@plain(options="pairs-inline")
def mdbc_body(b, bx, bghost, fcol, fmass, origin, inv_cell, dims, f_start,
              h, a_d, rho0, det_limit, gx, gy, gz, c0, reached_only, brho, bwet):
    """mDBC density ``brho[b]`` and wet flag ``bwet[b]`` of boundary particle b from the fluid
    around its ghost node (the module text). With ``reached_only``, a particle with no fluid
    particle within 2h of itself is left as it is in both arrays: no pair reads them (every
    pair term carries F(r) = 0 beyond 2h)."""
    fx = fcol[0]
    fy = fcol[1]
    fz = fcol[2]
    frho = fcol[6]
    gpx = bghost[b, 0]
    gpy = bghost[b, 1]
    gpz = bghost[b, 2]
    r2max = 4.0 * h * h
    inv_h = 1.0 / h
    f_coef = -5.0 * a_d / (h * h)
    a00 = a01 = a02 = a03 = 0.0
    a10 = a11 = a12 = a13 = 0.0
    a20 = a21 = a22 = a23 = 0.0
    a30 = a31 = a32 = a33 = 0.0
    r0 = r1 = r2_ = r3 = 0.0
    cx = min(max(int((gpx - origin[0]) * inv_cell), 0), dims[0] - 1)
    cy = min(max(int((gpy - origin[1]) * inv_cell), 0), dims[1] - 1)
    cz = min(max(int((gpz - origin[2]) * inv_cell), 0), dims[2] - 1)
    if block_empty(cx, cy, cz, dims, f_start):
        brho[b] = rho0
        bwet[b] = 0.0
        return
    # The deeper layers' ghost nodes lie well inside the water while the particles themselves
    # are out of every fluid particle's reach (a third of those with fluid at the ghost, in a
    # tank at rest): a walk with an exit at the first hit is cheaper than their interpolation.
    if reached_only and not point_within(bx[b, 0], bx[b, 1], bx[b, 2], fx, fy, fz, origin, inv_cell, dims,
                                         f_start, r2max):
        return
    for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            base = dims[0] * (yy + dims[1] * zz)
            if f_start[base + min(cx + REACH, dims[0] - 1) + 1] == f_start[base + max(cx - REACH, 0)]:
                continue  # no fluid in the row (most wall particles): skip the window
            x0, x1 = row_window(gpx, gpy, gpz, cx, yy, zz, origin, inv_cell, dims, r2max)
            lo, hi = cell_range(f_start, base, x0, x1)
            for j in range(lo, hi):
                dx = fx[j] - gpx
                dy = fy[j] - gpy
                dz = fz[j] - gpz
                r2 = dx * dx + dy * dy + dz * dz
                near = r2 < r2max  # a select, not a branch: the loop vectorises
                rhoj = frho[j]
                vol = fmass / rhoj if near else 0.0
                wk, fk = wendland_wf_near(math.sqrt(r2), inv_h, a_d, f_coef)
                w = wk * vol
                # ∇_g W = F (r_g − r_j) = −F d
                f = -fk * vol
                gwx = f * dx
                gwy = f * dy
                gwz = f * dz
                a00 += w
                a01 += w * dx
                a02 += w * dy
                a03 += w * dz
                a10 += gwx
                a11 += gwx * dx
                a12 += gwx * dy
                a13 += gwx * dz
                a20 += gwy
                a21 += gwy * dx
                a22 += gwy * dy
                a23 += gwy * dz
                a30 += gwz
                a31 += gwz * dx
                a32 += gwz * dy
                a33 += gwz * dz
                r0 += w * rhoj
                r1 += gwx * rhoj
                r2_ += gwy * rhoj
                r3 += gwz * rhoj
    if a00 <= 0.0:
        brho[b] = rho0
        bwet[b] = 0.0
        return
    # Shepard value and where it belongs: the kernel-weighted centroid r_c of the neighbours
    # (for a linear field Σ V W ρ_j / Σ V W = ρ(r_c) exactly, not ρ(r_g)).
    rho_s = r0 / a00
    ccx = gpx + a01 / a00
    ccy = gpy + a02 / a00
    ccz = gpz + a03 / a00
    k_hyd = rho0 / (c0 * c0)  # dρ/dz = ρ0 g_z / c0² in still water (dp/dρ = c0² at ρ0)
    # wet: is the ghost under the free surface? The Shepard density carried hydrostatically
    # from r_c to r_g must exceed ρ0 (positive gauge pressure at the ghost).
    rho_gh = rho_s + k_hyd * (gx * (gpx - ccx) + gy * (gpy - ccy) + gz * (gpz - ccz))
    bwet[b] = 1.0 if rho_gh > rho0 else 0.0
    det, rg, drx, dry, drz = solve4(a00, a01, a02, a03, a10, a11, a12, a13,
                                    a20, a21, a22, a23, a30, a31, a32, a33, r0, r1, r2_, r3)
    if abs(det) >= det_limit:
        rho = linear_extrapolation(rg, drx, dry, drz, bx[b, 0] - gpx, bx[b, 1] - gpy, bx[b, 2] - gpz)
    else:
        # zeroth order: the Shepard value, carried from r_c to r_b hydrostatically
        rho = rho_s + k_hyd * (gx * (bx[b, 0] - ccx) + gy * (bx[b, 1] - ccy)
                               + gz * (bx[b, 2] - ccz))
    brho[b] = max(rho, rho0)


_mdbc_body = cpu(mdbc_body)


@numba.njit(**JIT_PAIRS_PARALLEL)
def mdbc_state_parallel(bx, bghost, fcol, fmass, origin, inv_cell, dims, f_start,
                        h, a_d, rho0, det_limit, gx, gy, gz, c0, reached_only, brho, bwet):
    """mDBC density ``brho`` and wet flag ``bwet`` (1 wet, 0 dry) of every boundary particle
    (with ``reached_only``: of every one with fluid within 2h; the others keep theirs).

    Gravity (gx, gy, gz) and c0 carry a Shepard value from the centroid of its neighbours
    hydrostatically (fallback, and the wet test at the ghost node). ``fcol``: the fluid
    columns in cell order (:mod:`sphidem.sph.columns`; position and density are read).
    prange gather.
    """
    for b in prange(bx.shape[0]):
        _mdbc_body(b, bx, bghost, fcol, fmass, origin, inv_cell, dims, f_start,
                   h, a_d, rho0, det_limit, gx, gy, gz, c0, reached_only, brho, bwet)


def mdbc_density_parallel(bx, bghost, fx, frho, fmass, origin, inv_cell, dims, f_start,
                          f_order, h, a_d, rho0, det_limit, brho):
    """mDBC density of every boundary particle from its ghost node, without gravity (the
    Shepard fallback is then the plain Shepard value); see :func:`mdbc_state_parallel`."""
    mdbc_state_parallel(bx, bghost, position_columns(fx, frho, f_order), fmass, origin, inv_cell, dims,
                    f_start, h, a_d, rho0, det_limit, 0.0, 0.0, 0.0, 1.0, False, brho,
                    np.empty(bx.shape[0], REAL))


# --------------------------------------------------------------------------------------------
# fluid → boundary: the acceleration each boundary particle receives


@plain(options="pairs-inline")
def boundary_body(b, bx, bv, brho, bp, bwet, p_wet, fcol, fmass,
                  origin, inv_cell, dims, f_start, h, a_d, eta2, alpha, c0, nu, bacc):
    """The acceleration ``bacc[b]`` that its fluid neighbours give boundary particle b."""
    fx = fcol[0]
    fy = fcol[1]
    fz = fcol[2]
    fvx = fcol[3]
    fvy = fcol[4]
    fvz = fcol[5]
    frho = fcol[6]
    fpr = fcol[7]
    xb = bx[b, 0]
    yb = bx[b, 1]
    zb = bx[b, 2]
    vxb = bv[b, 0]
    vyb = bv[b, 1]
    vzb = bv[b, 2]
    # real(): pair arithmetic, wide(): sums (see sphidem.precision and the fluid pass)
    rhob = real(brho[b])
    inv_b = 1.0 / rhob
    prb = real(bp[b])
    wet = real(bwet[b])
    hr = real(h)
    mass_f = real(fmass)
    eta2r = real(eta2)
    alpha_r = real(alpha)
    c0_r = real(c0)
    nu_r = real(nu)
    r2max = 4.0 * hr * hr
    inv_h = 1.0 / hr
    f_coef = real(-5.0 * a_d / (h * h))
    ax = wide(0.0)
    ay = wide(0.0)
    az = wide(0.0)
    cx = min(max(int((xb - origin[0]) * inv_cell), 0), dims[0] - 1)
    cy = min(max(int((yb - origin[1]) * inv_cell), 0), dims[1] - 1)
    cz = min(max(int((zb - origin[2]) * inv_cell), 0), dims[2] - 1)
    if block_empty(cx, cy, cz, dims, f_start):
        bacc[b, 0] = 0.0
        bacc[b, 1] = 0.0
        bacc[b, 2] = 0.0
        return
    for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            base = dims[0] * (yy + dims[1] * zz)
            if f_start[base + min(cx + REACH, dims[0] - 1) + 1] == f_start[base + max(cx - REACH, 0)]:
                continue  # no fluid in the row: skip the window
            x0, x1 = row_window(xb, yb, zb, cx, yy, zz, origin, inv_cell, dims, r2max)
            lo, hi = cell_range(f_start, base, x0, x1)
            for j in range(lo, hi):
                dx = real(xb - fx[j])
                dy = real(yb - fy[j])
                dz = real(zb - fz[j])
                r2 = dx * dx + dy * dy + dz * dz
                fr = wendland_f_near(r2, inv_h, f_coef) if r2 < r2max else 0.0
                rhoj = real(frho[j])
                dvx = real(vxb - fvx[j])
                dvy = real(vyb - fvy[j])
                dvz = real(vzb - fvz[j])
                dot = dvx * dx + dvy * dy + dvz * dz
                inv_j = 1.0 / rhoj
                inv_e = 1.0 / (r2 + eta2r)
                inv_sum = 1.0 / (rhob + rhoj)
                dot_rr2 = dot * inv_e
                wet_pair = 1.0 if fpr[j] > p_wet else wet
                s, lam = momentum_pair(prb, real(fpr[j]), inv_b, inv_j, wet_pair, dot_rr2, inv_sum, fr, r2,
                                       inv_e, mass_f, hr, alpha_r, c0_r, nu_r)
                ax += s * dx
                ay += s * dy
                az += s * dz
                if nu > 0.0:
                    ax += lam * dvx
                    ay += lam * dvy
                    az += lam * dvz
    bacc[b, 0] = ax
    bacc[b, 1] = ay
    bacc[b, 2] = az


@plain(options="pairs-inline")
def dbc_rate_body(b, bx, bv, brho, fcol, fmass, origin, inv_cell, dims, f_start, h, a_d, out):
    """DBC density rate dρ_b/dt = ρ_b Σ_f (m_f/ρ_f) v_bf·∇_bW_bf of boundary particle b, by a
    gather over its fluid neighbours (the CUDA backend's; the CPU takes the same terms from the
    fluid pass, :mod:`sphidem.sph.chunks`)."""
    xb, yb, zb = bx[b, 0], bx[b, 1], bx[b, 2]
    hr = real(h)
    mass_f = real(fmass)
    r2max = 4.0 * hr * hr
    f_coef = real(-5.0 * a_d / (h * h))
    s = wide(0.0)
    cx, cy, cz = cell_coords(xb, yb, zb, origin, inv_cell, dims)
    if not block_empty(cx, cy, cz, dims, f_start):
        for zz in range(max(cz - REACH, 0), min(cz + REACH, dims[2] - 1) + 1):
            for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
                base = dims[0] * (yy + dims[1] * zz)
                x0, x1 = row_window(xb, yb, zb, cx, yy, zz, origin, inv_cell, dims, r2max)
                lo, hi = cell_range(f_start, base, x0, x1)
                for j in range(lo, hi):
                    dx = real(fcol[0, j] - xb)
                    dy = real(fcol[1, j] - yb)
                    dz = real(fcol[2, j] - zb)
                    r2 = dx * dx + dy * dy + dz * dz
                    fr = wendland_f_near(r2, 1.0 / hr, f_coef) if r2 < r2max else 0.0
                    dot = (real(fcol[3, j] - bv[b, 0]) * dx + real(fcol[4, j] - bv[b, 1]) * dy
                           + real(fcol[5, j] - bv[b, 2]) * dz)
                    s += continuity_pair(mass_f / real(fcol[6, j]), dot, fr)
    out[b] = brho[b] * s


@plain(options="pairs-parallel")
def boundary_pass_loop(targets, bx, bv, brho, bp, bwet, p_wet, fcol, fmass,
                           origin, inv_cell, dims, f_start, h, a_d, eta2, alpha, c0, nu, bacc):
    """The acceleration a_b that the fluid neighbours give the boundary particles ``targets``
    (pressure and viscous terms, the reaction of the fluid pass's pairs; the others are left as
    they are). The DBC density rate of every boundary particle comes from the fluid pass
    (:mod:`sphidem.sph.wall_rate`)."""
    for k in prange(targets.shape[0]):
        boundary_body(targets[k], bx, bv, brho, bp, bwet, p_wet, fcol, fmass,
                       origin, inv_cell, dims, f_start, h, a_d, eta2, alpha, c0, nu, bacc)


boundary_pass_parallel = cpu(boundary_pass_loop)
boundary_pass_mixed = cpu_mixed(boundary_pass_loop)
"""The boundary pass with float32 pair arithmetic (``run.precision = "mixed"``)."""


# --------------------------------------------------------------------------------------------
# fluid load per body

_CHUNKS = 64


@plain(options="pairs")
def add_load(buf, c, k, fx, fy, fz, rx, ry, rz):
    """Add the force (fx, fy, fz) and its moment r × F about a body's centre (arm r) to
    ``buf[c, k, 0:6]``."""
    buf[c, k, 0] += fx
    buf[c, k, 1] += fy
    buf[c, k, 2] += fz
    buf[c, k, 3] += ry * fz - rz * fy
    buf[c, k, 4] += rz * fx - rx * fz
    buf[c, k, 5] += rx * fy - ry * fx


@plain(options="pairs")
def force_torque_chunk(c, nchunk, targets, bx, bacc, bmass, body, centres, buf):
    """Chunk c of ``nchunk`` fixed chunks of the boundary entries ``targets``: each body's
    Σ m a and Σ (r − x_B) × m a over its particles in the chunk, added to ``buf[c, body]``."""
    n = targets.shape[0]
    lo = (n * c) // nchunk
    hi = (n * (c + 1)) // nchunk
    for q in range(lo, hi):
        p = targets[q]
        k = body[p]
        if k < 0 or k >= centres.shape[0]:
            continue
        fxp = bmass * bacc[p, 0]
        fyp = bmass * bacc[p, 1]
        fzp = bmass * bacc[p, 2]
        rx = bx[p, 0] - centres[k, 0]
        ry = bx[p, 1] - centres[k, 1]
        rz = bx[p, 2] - centres[k, 2]
        add_load(buf, c, k, fxp, fyp, fzp, rx, ry, rz)


_force_torque_chunk = cpu(force_torque_chunk)


@numba.njit(**JIT_PAIRS_PARALLEL)
def _force_torque_chunks(targets, bx, bacc, bmass, body, centres, buf):
    for c in prange(buf.shape[0]):
        _force_torque_chunk(c, buf.shape[0], targets, bx, bacc, bmass, body, centres, buf)


def body_force_torque(bound_x, bound_acc, bound_mass, bound_body, centres, targets=None):
    """Fluid force F_B = Σ_p m_p a_p and torque Σ_p (r_p − x_B) × m_p a_p per body id.

    Bodies are ids 0..B−1 (``centres`` (B,3) m); particles with other ids (the fixed walls, −1)
    are skipped; ``targets``: the entries to visit (default: all). Partial sums go into fixed
    index chunks (a per-chunk buffer, not per thread), summed in chunk order: the result is
    bitwise the same for any thread count.
    Returns force (B,3) N and torque (B,3) N·m.
    """
    centres = np.ascontiguousarray(centres, dtype=REAL).reshape(-1, 3)
    buf = np.zeros((_CHUNKS, centres.shape[0], 6), dtype=REAL)
    if targets is None:
        targets = np.arange(bound_x.shape[0], dtype=INDEX)
    _force_torque_chunks(targets, bound_x, bound_acc, float(bound_mass), bound_body, centres, buf)
    tot = np.zeros((centres.shape[0], 6), dtype=REAL)
    for c in range(_CHUNKS):
        tot += buf[c]
    return tot[:, :3].copy(), tot[:, 3:].copy()
