"""Per-node contact law (paper eqs 3-7), as scalar functions shared by every contact kernel.

For one node in contact, with unit normal n (the direction of the force on the node's grain),
overlap δ ≥ 0 and relative velocity v_r of the node's grain with respect to the other body
at the node:

    F_n = (k_n δ − γ v_r·n) n                                    normal spring (+ dashpot)
    F_t ← |F_t| (F_t − (F_t·n) n)/|F_t − (F_t·n) n|              history rotated into the new
                                                                 tangent plane (eq 5's R)
    F_t ← F_t − k_t [v_r − (v_r·n) n] Δt                         tangential spring (eq 5)
    |F_t| ≤ μ max(F_n, 0)                                        Coulomb cap (eq 7)

The contact kernels call it with γ = 0 and add one dashpot per contact
(:func:`contact_dashpot`). The dashpot is linear and not clipped, so a contact ends when the
overlap returns to zero and a linear contact gives e = exp(−πζ/√(1 − ζ²)) exactly (see
:func:`damping_ratio`). The Coulomb cap then bounds the spring by μ k_n δ per node.
"""

import math

from ..backends.compile import plain


@plain
def damping_ratio(restitution):
    """ζ from the restitution coefficient e of a linear spring–dashpot: ζ = −ln e/√(π² + ln² e)."""
    if restitution >= 1.0:
        return 0.0
    if restitution <= 0.0:
        return 1.0
    le = math.log(restitution)
    return -le / math.sqrt(math.pi * math.pi + le * le)


@plain
def contact_dashpot(zeta, m_eff, k_contact):
    """Dashpot of a whole contact, C = 2ζ√(m* K_c), K_c = Σ k_node over its nodes in contact.

    Applied once per contact, at the stiffness-weighted centroid of its nodes along their mean
    normal: the contact is a spring–dashpot of damping ratio ζ whatever the number of nodes
    touching, and a grain rolling without slip (zero normal velocity at the centroid) feels
    no spurious rolling resistance, which a dashpot on every node would create (front nodes
    compressing, rear nodes releasing).
    """
    if k_contact <= 0.0:
        return 0.0
    return 2.0 * zeta * math.sqrt(m_eff * k_contact)


@plain
def node_force(delta, nx, ny, nz, vx, vy, vz, tx, ty, tz, k_n, gamma, k_t, mu, dt):
    """Force on the node's grain and the updated tangential spring.

    Returns (fx, fy, fz, tx, ty, tz, f_normal): total force, new tangential spring, and the
    normal force magnitude k_n δ − γ v_n.
    """
    vn = vx * nx + vy * ny + vz * nz
    fn = k_n * delta - gamma * vn
    # rotate the stored spring into the current tangent plane, keeping its length
    t_len = math.sqrt(tx * tx + ty * ty + tz * tz)
    if t_len > 0.0:
        tn = tx * nx + ty * ny + tz * nz
        tx -= tn * nx
        ty -= tn * ny
        tz -= tn * nz
        p_len = math.sqrt(tx * tx + ty * ty + tz * tz)
        if p_len > 0.0:
            s = t_len / p_len
            tx *= s
            ty *= s
            tz *= s
    # increment with the tangential relative velocity
    tx -= k_t * (vx - vn * nx) * dt
    ty -= k_t * (vy - vn * ny) * dt
    tz -= k_t * (vz - vn * nz) * dt
    cap = mu * max(fn, 0.0)
    t_len = math.sqrt(tx * tx + ty * ty + tz * tz)
    if t_len > cap:
        s = cap / t_len if t_len > 0.0 else 0.0
        tx *= s
        ty *= s
        tz *= s
    return fn * nx + tx, fn * ny + ty, fn * nz + tz, tx, ty, tz, fn
