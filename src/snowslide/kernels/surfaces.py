"""Per-particle contacts with the roof faces and the ground (DESIGN §4, §5)."""

from __future__ import annotations

import math

from numba import njit

from snowslide._jitcache import JIT_INLINE
from snowslide.physics.contact import contact_normal_force
from snowslide.physics.friction import capped_spring
from snowslide.physics.ground import ground_normal_force
from snowslide.physics.roof import friction_cap


@njit(**JIT_INLINE)
def roof_face_under(x, i, r, origin, up, across, normal, length, width):
    """(face, height) of the face particle i touches (centre over it, |h| < r)."""
    best, best_h = -1, 0.0
    for fc in range(origin.shape[0]):
        a = s = h = 0.0
        for c in range(3):
            rel = x[i, c] - origin[fc, c]
            a += rel * across[fc, c]
            s += rel * up[fc, c]
            h += rel * normal[fc, c]
        if 0.0 <= a <= width[fc] and 0.0 <= s <= length[fc] and -r < h < r:
            if best < 0 or h < best_h:
                best, best_h = fc, h
    return best, best_h


@njit(**JIT_INLINE)
def roof_contact(
    i,
    x,
    v,
    radius,
    mass,
    adhesion,
    origin,
    up,
    across,
    normal,
    length,
    width,
    k,
    zeta,
    kt_ratio,
    mu_s,
    mu_k,
    dt,
    # outputs
    spring,
    stuck,
    face_of,
    f,
):
    """Penalty normal + stick-slip tangential roof force on i, added into f (3,).

    No torque: roof friction acts through the centre (DESIGN §4).
    """
    r = radius[i]
    fc, h = roof_face_under(x, i, r, origin, up, across, normal, length, width)
    if fc < 0 or fc != face_of[i]:
        spring[i, 0] = spring[i, 1] = spring[i, 2] = 0.0
    face_of[i] = fc
    if fc < 0:
        return
    n0, n1, n2 = normal[fc, 0], normal[fc, 1], normal[fc, 2]
    vn = v[i, 0] * n0 + v[i, 1] * n1 + v[i, 2] * n2
    eta = 2.0 * zeta * math.sqrt(mass[i] * k)
    fn = contact_normal_force(r - h, -vn, k, eta)
    u0, u1, u2 = spring[i, 0], spring[i, 1], spring[i, 2]
    un = u0 * n0 + u1 * n1 + u2 * n2
    kt = kt_ratio * k
    cap = friction_cap(fn, mu_s, mu_k, adhesion[i], stuck[i] != 0)
    # critically damped stick spring: its oscillations die within one period
    ft = capped_spring(
        u0 - un * n0,
        u1 - un * n1,
        u2 - un * n2,
        -(v[i, 0] - vn * n0),
        -(v[i, 1] - vn * n1),
        -(v[i, 2] - vn * n2),
        dt,
        kt,
        2.0 * math.sqrt(mass[i] * kt),
        cap,
    )
    spring[i, 0], spring[i, 1], spring[i, 2] = ft[3], ft[4], ft[5]
    if ft[6]:
        stuck[i] = 0
    f[0] += fn * n0 + ft[0]
    f[1] += fn * n1 + ft[1]
    f[2] += fn * n2 + ft[2]


@njit(**JIT_INLINE)
def ground_contact(
    i,
    x,
    v,
    radius,
    mass,
    k,
    zeta,
    mu,
    dt,
    # outputs
    spring,
    f,
):
    """Ground plane z = 0: restitution spring-dashpot + Coulomb spring, into f."""
    eta = 2.0 * zeta * math.sqrt(mass[i] * k)
    fn = ground_normal_force(x[i, 2], v[i, 2], radius[i], k, eta)
    if x[i, 2] >= radius[i]:
        spring[i, 0] = spring[i, 1] = spring[i, 2] = 0.0
        return
    kt = 0.5 * k
    ft = capped_spring(
        spring[i, 0],
        spring[i, 1],
        0.0,
        -v[i, 0],
        -v[i, 1],
        0.0,
        dt,
        kt,
        2.0 * math.sqrt(mass[i] * kt),
        mu * max(fn, 0.0),
    )
    spring[i, 0], spring[i, 1] = ft[3], ft[4]
    f[0] += ft[0]
    f[1] += ft[1]
    f[2] += fn
