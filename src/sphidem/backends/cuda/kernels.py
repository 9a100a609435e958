"""One-thread-per-item CUDA kernels around the plain bodies of the SPH passes and updates.

Each kernel is the CPU's prange loop with ``cuda.grid(1)`` for the loop index: the bodies
(:mod:`sphidem.sph.interaction`, :mod:`sphidem.sph.boundary`, :mod:`sphidem.sph.integrator`,
:mod:`sphidem.sph.impermeability`, :mod:`sphidem.sph.columns`) are compiled as device functions
by :data:`~sphidem.backends.cuda.compiler.gpu`. Every pass is a gather (each thread writes only
its own entries): no atomics, and the sums run in the cell order, so a run is deterministic.
"""

import math

import numba
from numba import cuda

from ...backends.compile import plain
from ...coupling import grain_particles
from ...run import guards
from ...sph import boundary, columns, impermeability, integrator, interaction
from ...sph.boundary import boundary_body, dbc_rate_body
from ...sph.interaction import fluid_body
from .compiler import gpu, gpu_mixed

_pressure_body = gpu(interaction.pressure_body)
_mdbc_body = gpu(boundary.mdbc_body)
_pack_body = gpu(columns.pack_body)
_predictor_body = gpu(integrator.predictor_body)
_corrector_body = gpu(integrator.corrector_body)
_wall_predictor_body = gpu(integrator.wall_predictor_body)
_wall_corrector_body = gpu(integrator.wall_corrector_body)
_verlet_body = gpu(integrator.verlet_body)
_wall_verlet_body = gpu(integrator.wall_verlet_body)
_velocity_change_body = gpu(integrator.velocity_change_body)
_tank_plane_body = gpu(impermeability.tank_plane_body)
_outlier_body = gpu(guards.outlier_body)
_place_body = gpu(grain_particles.place_body)
_force_torque_chunk = gpu(boundary.force_torque_chunk)
_add_load = gpu(boundary.add_load)
_solid_surface_body = gpu(impermeability.solid_surface_body)


@cuda.jit
def pack(x, v, rho, p, order, out):
    k = cuda.grid(1)
    if k < order.shape[0]:
        _pack_body(k, x, v, rho, p, order, out)


@cuda.jit
def pressure(rho, rho0, b, p_min, out):
    i = cuda.grid(1)
    if i < rho.shape[0]:
        _pressure_body(i, rho, rho0, b, p_min, out)


@cuda.jit
def mdbc_state(bx, bghost, fcol, fmass, origin, inv_cell, dims, f_start,
               h, a_d, rho0, det_limit, gx, gy, gz, c0, reached_only, brho, bwet):
    b = cuda.grid(1)
    if b < bx.shape[0]:
        _mdbc_body(b, bx, bghost, fcol, fmass, origin, inv_cell, dims, f_start,
                   h, a_d, rho0, det_limit, gx, gy, gz, c0, reached_only, brho, bwet)


# the pair passes are plain kernels, compiled once per precision (sphidem.precision)

@plain(options="kernel")
def fluid_pass_kernel(fcol, f_order, fmass, bcol, bwet, p_wet, bmass, origin, inv_cell, dims, f_start,
                      b_start, h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz, acc, drho, visc,
                      no_walls):
    # the DBC walls' density rate comes from their own gather (dbc_rates), not from these pairs
    k = cuda.grid(1)
    if k < fcol.shape[1]:
        fluid_body(k, fcol, f_order, fmass, bcol, bwet, p_wet, bmass, origin, inv_cell, dims, f_start,
                   b_start, h, a_d, eta2, alpha, c0, nu, delta, rho0, b_tait, gx, gy, gz, acc, drho, visc,
                   False, no_walls, numba.uint64(0))


@plain(options="kernel")
def boundary_pass_kernel(targets, bx, bv, brho, bp, bwet, p_wet, fcol, fmass, origin, inv_cell, dims, f_start,
                         h, a_d, eta2, alpha, c0, nu, bacc):
    k = cuda.grid(1)
    if k < targets.shape[0]:
        boundary_body(targets[k], bx, bv, brho, bp, bwet, p_wet, fcol, fmass, origin, inv_cell, dims,
                      f_start, h, a_d, eta2, alpha, c0, nu, bacc)


@plain(options="kernel")
def dbc_rates_kernel(bx, bv, brho, fcol, fmass, origin, inv_cell, dims, f_start, h, a_d, out):
    b = cuda.grid(1)
    if b < bx.shape[0]:
        dbc_rate_body(b, bx, bv, brho, fcol, fmass, origin, inv_cell, dims, f_start, h, a_d, out)


fluid_pass = gpu(fluid_pass_kernel)
boundary_pass = gpu(boundary_pass_kernel)
dbc_rates = gpu(dbc_rates_kernel)
fluid_pass_mixed = gpu_mixed(fluid_pass_kernel)
boundary_pass_mixed = gpu_mixed(boundary_pass_kernel)
dbc_rates_mixed = gpu_mixed(dbc_rates_kernel)


@cuda.jit
def predictor(x0, v0, rho_n, acc, drho, half, x, v, rho):
    i = cuda.grid(1)
    if i < x.shape[0]:
        _predictor_body(i, x0, v0, rho_n, acc, drho, half, x, v, rho)


@cuda.jit
def corrector(x0, v0, rho_n, acc, drho, dt, x, v, rho):
    i = cuda.grid(1)
    if i < x.shape[0]:
        _corrector_body(i, x0, v0, rho_n, acc, drho, dt, x, v, rho)


@cuda.jit
def wall_predictor(brho_n, bdrho, half, rho0, brho):
    b = cuda.grid(1)
    if b < brho.shape[0]:
        _wall_predictor_body(b, brho_n, bdrho, half, rho0, brho)


@cuda.jit
def wall_corrector(brho_n, bdrho, dt, rho0, brho):
    b = cuda.grid(1)
    if b < brho.shape[0]:
        _wall_corrector_body(b, brho_n, bdrho, dt, rho0, brho)


@cuda.jit
def verlet(v_prev, rho_prev, acc, drho, dt, euler, x, v, rho):
    i = cuda.grid(1)
    if i < x.shape[0]:
        _verlet_body(i, v_prev, rho_prev, acc, drho, dt, euler, x, v, rho)


@cuda.jit
def wall_verlet(brho_prev, bdrho, dt, euler, rho0, brho):
    b = cuda.grid(1)
    if b < brho.shape[0]:
        _wall_verlet_body(b, brho_prev, bdrho, dt, euler, rho0, brho)


@cuda.jit
def velocity_change(v_before, v, v_prev):
    i = cuda.grid(1)
    if i < v.shape[0]:
        _velocity_change_body(i, v_before, v, v_prev)


@cuda.jit
def tank_planes(x, v, size, open_top, margin, depth, dv):
    i = cuda.grid(1)
    if i < x.shape[0]:
        _tank_plane_body(i, x, v, size, open_top, margin, depth, dv)


@cuda.jit
def gather_rows(src, order, out):
    """out[k] = src[order[k]] for a 2D array (rows)."""
    k = cuda.grid(1)
    if k < order.shape[0]:
        for a in range(src.shape[1]):
            out[k, a] = src[order[k], a]


@cuda.jit
def gather(src, order, out):
    """out[k] = src[order[k]] for a 1D array."""
    k = cuda.grid(1)
    if k < order.shape[0]:
        out[k] = src[order[k]]


@cuda.jit
def squares(acc, v, a2, v2):
    """|a|² and |v|² per particle (the time step's maxima)."""
    i = cuda.grid(1)
    if i < acc.shape[0]:
        a2[i] = acc[i, 0] * acc[i, 0] + acc[i, 1] * acc[i, 1] + acc[i, 2] * acc[i, 2]
        v2[i] = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]


@cuda.jit
def not_finite(x, v, rho, flag):
    """1 where a particle's position, velocity or density is not finite, else 0."""
    i = cuda.grid(1)
    if i < x.shape[0]:
        s = x[i, 0] + x[i, 1] + x[i, 2] + v[i, 0] + v[i, 1] + v[i, 2] + rho[i]
        flag[i] = 0.0 if math.isfinite(s) else 1.0


@cuda.jit
def not_finite_1d(a, flag):
    i = cuda.grid(1)
    if i < a.shape[0]:
        flag[i] = 0.0 if math.isfinite(a[i]) else 1.0


@cuda.jit
def corrections(depth, dv, mass, rho, hit, volume, impulse):
    """Per particle, for the impermeability counters (:func:`sphidem.sph.impermeability.tally`):
    1 if corrected, the volume moved back (m/ρ)^⅔·depth, and the impulse m|Δv|."""
    i = cuda.grid(1)
    if i < depth.shape[0]:
        d = depth[i]
        hit[i] = 1.0 if d > 0.0 else 0.0
        volume[i] = (mass / rho[i]) ** (2.0 / 3.0) * d if d > 0.0 else 0.0
        impulse[i] = mass * math.sqrt(dv[i, 0] * dv[i, 0] + dv[i, 1] * dv[i, 1] + dv[i, 2] * dv[i, 2])


@cuda.jit
def positive(a, flag):
    """``flag`` 1.0 where ``a`` > 0, else 0.0."""
    i = cuda.grid(1)
    if i < a.shape[0]:
        flag[i] = 1.0 if a[i] > 0.0 else 0.0


@cuda.jit
def outliers(x, rho, lo, hi, size, open_top, tol, rho_lo, rho_hi, out, dense, flag):
    """The run's exclusion test per particle (:func:`sphidem.run.guards.outlier_body`); ``flag``
    1.0 where either mask is set."""
    i = cuda.grid(1)
    if i < x.shape[0]:
        flag[i] = 1.0 if _outlier_body(i, x, rho, lo, hi, size, open_top, tol, rho_lo, rho_hi, out, dense) else 0.0


@cuda.jit
def place(order, grain, body_x, body_n, body_g, gx, rot, gv, gw, out_x, out_v, out_n, out_g):
    k = cuda.grid(1)
    if k < order.shape[0]:
        _place_body(k, order, grain, body_x, body_n, body_g, gx, rot, gv, gw, out_x, out_v, out_n, out_g)


@cuda.jit
def force_torque(targets, bx, bacc, bmass, body, centres, buf):
    """The fluid load per body in fixed chunks of ``targets`` (one thread a chunk; ``buf``
    (C, B, 6) zeroed), summed on the host in chunk order: deterministic."""
    c = cuda.grid(1)
    if c < buf.shape[0]:
        _force_torque_chunk(c, buf.shape[0], targets, bx, bacc, bmass, body, centres, buf)


@cuda.jit
def solid_surfaces(x, v, gx, gv, gw, rot, shape_of, radius, phi_flat, phi_start, phi_dims, phi_origin,
                   phi_inv_h, bins_lo, bins_cell, bins_dims, bins_start, bins_order, walls, size, open_top,
                   margin, max_step, depth, who, dv, wall_depth, wall_dv, slide):
    i = cuda.grid(1)
    if i < x.shape[0]:
        _solid_surface_body(i, x, v, gx, gv, gw, rot, shape_of, radius, phi_flat, phi_start, phi_dims,
                            phi_origin, phi_inv_h, bins_lo, bins_cell, bins_dims, bins_start, bins_order, walls,
                            size, open_top, margin, max_step, depth, who, dv, wall_depth, wall_dv, slide)


@cuda.jit
def grain_corrections(x, rho, mass, gx, depth, who, dv, buf, stats):
    """Chunk c of the fluid: per grain the impulse −m Δv and its moment about the centre
    (``buf`` (C, G, 6), zeroed), and the corrections' tally (``stats`` (C, 7): count, volume
    (m/ρ)^⅔·depth, Σ m|Δv|, net −m Δv x y z, entries met) of
    :func:`sphidem.sph.impermeability.tally`; the deepest is a max over ``depth`` on the host."""
    c = cuda.grid(1)
    nchunk = buf.shape[0]
    if c < nchunk:
        n = x.shape[0]
        for i in range((n * c) // nchunk, (n * (c + 1)) // nchunk):
            area = (mass / rho[i]) ** (2.0 / 3.0)
            for q in range(3):
                g = who[i, q]
                if g < 0:
                    continue
                stats[c, 6] += 1.0
                jx = -mass * dv[i, q, 0]
                jy = -mass * dv[i, q, 1]
                jz = -mass * dv[i, q, 2]
                rx = x[i, 0] - gx[g, 0]
                ry = x[i, 1] - gx[g, 1]
                rz = x[i, 2] - gx[g, 2]
                _add_load(buf, c, g, jx, jy, jz, rx, ry, rz)
                if depth[i, q] > 0.0:
                    stats[c, 0] += 1.0
                    stats[c, 1] += area * depth[i, q]
                stats[c, 2] += math.sqrt(jx * jx + jy * jy + jz * jz)
                stats[c, 3] += jx
                stats[c, 4] += jy
                stats[c, 5] += jz
