"""mDBC: the corrected interpolation at a ghost node and its extrapolation (English et al.
2022, eqs. 10-13).

The density and its gradient at the ghost node g solve the first-order (Liu & Liu) system

  [Σ V W        Σ V W d_l    ] [ρ_g   ]   [Σ V W ρ_j   ]
  [Σ V ∂_kW     Σ V ∂_kW d_l ] [∂_lρ_g] = [Σ V ∂_kW ρ_j],  d = r_j − r_g, V = m_j/ρ_j,

and are carried to the boundary particle linearly, ρ_b = ρ_g + (r_b − r_g)·∇ρ_g.
"""

from ..backends.compile import plain


@plain(options="pairs")
def solve4(a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33,
           b0, b1, b2, b3):
    """Solve A x = b for a 4×4 A by cofactors; returns (det, x0, x1, x2, x3).

    x is meaningless when det is 0 or tiny; the caller checks det first.
    """
    s0 = a00 * a11 - a10 * a01
    s1 = a00 * a12 - a10 * a02
    s2 = a00 * a13 - a10 * a03
    s3 = a01 * a12 - a11 * a02
    s4 = a01 * a13 - a11 * a03
    s5 = a02 * a13 - a12 * a03
    c5 = a22 * a33 - a32 * a23
    c4 = a21 * a33 - a31 * a23
    c3 = a21 * a32 - a31 * a22
    c2 = a20 * a33 - a30 * a23
    c1 = a20 * a32 - a30 * a22
    c0 = a20 * a31 - a30 * a21
    det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
    if det == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    inv = 1.0 / det
    x0 = ((a11 * c5 - a12 * c4 + a13 * c3) * b0 + (-a01 * c5 + a02 * c4 - a03 * c3) * b1
          + (a31 * s5 - a32 * s4 + a33 * s3) * b2 + (-a21 * s5 + a22 * s4 - a23 * s3) * b3) * inv
    x1 = ((-a10 * c5 + a12 * c2 - a13 * c1) * b0 + (a00 * c5 - a02 * c2 + a03 * c1) * b1
          + (-a30 * s5 + a32 * s2 - a33 * s1) * b2 + (a20 * s5 - a22 * s2 + a23 * s1) * b3) * inv
    x2 = ((a10 * c4 - a11 * c2 + a13 * c0) * b0 + (-a00 * c4 + a01 * c2 - a03 * c0) * b1
          + (a30 * s4 - a31 * s2 + a33 * s0) * b2 + (-a20 * s4 + a21 * s2 - a23 * s0) * b3) * inv
    x3 = ((-a10 * c3 + a11 * c1 - a12 * c0) * b0 + (a00 * c3 - a01 * c1 + a02 * c0) * b1
          + (-a30 * s3 + a31 * s1 - a32 * s0) * b2 + (a20 * s3 - a21 * s1 + a22 * s0) * b3) * inv
    return det, x0, x1, x2, x3


@plain(options="pairs")
def linear_extrapolation(value, gx, gy, gz, dx, dy, dz):
    """value + g·d: a field known with its gradient g at one point, carried by d (m)."""
    return value + gx * dx + gy * dy + gz * dz
