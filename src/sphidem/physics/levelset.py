"""Trilinear level set: φ and the exact gradient of the trilinear interpolant.

A level set is a regular grid ``phi[i, j, k]`` of signed distances (φ > 0 inside) at the grid
points ``origin + (i, j, k)·spacing`` of the grain's principal frame. Between grid points

    φ(x) = Σ_corners c_abc · w_a(fx) w_b(fy) w_c(fz),   w_0(f) = 1 − f, w_1(f) = f,

and ∇φ is the exact derivative of that polynomial (piecewise, continuous in φ, not in ∇φ).
Outside the grid, φ is the value at the nearest grid point minus the distance to the grid box
(a lower bound of the true value, so a point off the grid never counts as an overlap).
"""

import math

from ..backends.compile import plain


@plain
def phi_grad_flat(flat, start, nx, ny, nz, ox, oy, oz, inv_h, x, y, z):
    """φ and ∇φ at the body-frame point (x, y, z) of the grid of nx × ny × nz values stored
    C-ordered at ``flat[start:start + nx·ny·nz]``, origin (ox, oy, oz) and 1/spacing ``inv_h``:
    returns (φ, gx, gy, gz)."""
    u = (x - ox) * inv_h
    v = (y - oy) * inv_h
    w = (z - oz) * inv_h
    # clamp into the grid box; the clamped-off part is the distance outside (grid units)
    uc = min(max(u, 0.0), nx - 1.0)
    vc = min(max(v, 0.0), ny - 1.0)
    wc = min(max(w, 0.0), nz - 1.0)
    i = min(int(uc), nx - 2)
    j = min(int(vc), ny - 2)
    k = min(int(wc), nz - 2)
    fx = uc - i
    fy = vc - j
    fz = wc - k
    # flat indexing of the C-ordered grid: the eight corners of the cell
    sx = ny * nz
    base = start + i * sx + j * nz + k
    c000 = flat[base]
    c001 = flat[base + 1]
    c010 = flat[base + nz]
    c011 = flat[base + nz + 1]
    c100 = flat[base + sx]
    c101 = flat[base + sx + 1]
    c110 = flat[base + sx + nz]
    c111 = flat[base + sx + nz + 1]
    # interpolate along x, then y, then z
    c00 = c000 + fx * (c100 - c000)
    c10 = c010 + fx * (c110 - c010)
    c01 = c001 + fx * (c101 - c001)
    c11 = c011 + fx * (c111 - c011)
    c0 = c00 + fy * (c10 - c00)
    c1 = c01 + fy * (c11 - c01)
    value = c0 + fz * (c1 - c0)
    gz = (c1 - c0) * inv_h
    gy = ((c10 - c00) * (1.0 - fz) + (c11 - c01) * fz) * inv_h
    d00 = c100 - c000
    d10 = c110 - c010
    d01 = c101 - c001
    d11 = c111 - c011
    gx = ((d00 + fy * (d10 - d00)) * (1.0 - fz) + (d01 + fy * (d11 - d01)) * fz) * inv_h
    du = u - uc
    dv = v - vc
    dw = w - wc
    outside = du * du + dv * dv + dw * dw
    if outside > 0.0:
        value -= math.sqrt(outside) / inv_h
    return value, gx, gy, gz
