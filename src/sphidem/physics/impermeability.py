"""The impermeability of a solid surface for a fluid particle: (v − v_s)·n ≥ 0 on the surface.

A particle found behind a surface is put back onto it along the normal n (into the fluid) and its
velocity relative to the surface loses its normal component where that points into the solid (a
perfectly inelastic contact); against two surfaces at once the smallest change that satisfies
both (see :mod:`sphidem.sph.impermeability` for where they are applied).
"""

from ..backends.compile import plain


@plain
def surface_contact(depth, nx, ny, nz, ux, uy, uz):
    """A fluid particle ``depth`` ≥ 0 behind a surface with unit normal n (into the fluid), with
    velocity u = v − v_s relative to the surface: returns the shift depth·n of its position and
    the change −min(u·n, 0) n of its velocity (the normal approach removed, the rest kept)."""
    un = ux * nx + uy * ny + uz * nz
    c = -min(un, 0.0)
    return depth * nx, depth * ny, depth * nz, c * nx, c * ny, c * nz


@plain
def two_surface_contact(u1, u2, c):
    """A particle against two surfaces at once, with normal approach speeds u_i = (v − v_i)·n_i
    (negative: approaching) and c = n1·n2: the multipliers (a, b) ≥ 0 of the smallest change
    Δv = a n1 + b n2 after which it approaches neither, u1 + a + bc ≥ 0 and u2 + ac + b ≥ 0 (the
    projection onto the cone of allowed velocities). Removing the two approaches one after the
    other can leave the first violated where the normals are nearly opposite, as in a wedge.

    Where the two surfaces close on the particle with nearly opposite normals (a squeeze, as in
    the gap under a grain rocking on the floor), no velocity of finite size approaches neither:
    the multipliers grow as (u1 + u2)/(1 − c²) and would hand the two solids equal and opposite
    impulses without bound (a cube was kicked to 13 m/s by one particle so). When the projection
    asks more of either multiplier than the sum of the approach speeds, each surface takes the
    particle's approach to it alone, (−u1, −u2)⁺, the impulse of an inelastic collision with that
    surface; what approach is left is corrected at the next step."""
    if u1 >= 0.0 and u2 >= 0.0:
        return 0.0, 0.0
    bound = max(-u1, 0.0) + max(-u2, 0.0)
    best_a = best_b = -1.0
    if u1 < 0.0 and u2 + (-u1) * c >= 0.0:       # the first surface alone
        best_a, best_b = -u1, 0.0
    if u2 < 0.0 and u1 + (-u2) * c >= 0.0:       # the second alone, if it changes v less
        if best_a < 0.0 or -u2 < best_a:
            best_a, best_b = 0.0, -u2
    if best_a >= 0.0:
        return best_a, best_b
    det = 1.0 - c * c
    if det > 1e-9:                                # both: (v − v_i)·n_i = 0 for each
        a = max((-u1 + c * u2) / det, 0.0)
        b = max((-u2 + c * u1) / det, 0.0)
        if a <= bound and b <= bound:
            return a, b
    return max(-u1, 0.0), max(-u2, 0.0)           # a squeeze, or parallel normals: each its own
