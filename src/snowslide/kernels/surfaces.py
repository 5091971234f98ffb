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
    """The face particle i touches, as a thin finite plate: (face, distance,
    n0, n1, n2), or face -1.

    distance: from the centre to the nearest point of the face, below r; n is
    the unit vector from that point to the centre. Over the face that is the
    face normal on the centre's side and the distance is |h|; past an edge it
    points from the edge. Of two faces, the nearer. The distance to a plate is
    continuous, so no particle meets a face's penalty already overlapping it
    (one that swung under the eave on a bond, or came back over an edge).
    """
    best, best_d = -1, r
    bn0 = bn1 = bn2 = 0.0
    for fc in range(origin.shape[0]):
        a = s = h = 0.0
        for c in range(3):
            rel = x[i, c] - origin[fc, c]
            a += rel * across[fc, c]
            s += rel * up[fc, c]
            h += rel * normal[fc, c]
        ca = min(max(a, 0.0), width[fc])
        cs = min(max(s, 0.0), length[fc])
        if ca == a and cs == s:  # over the face
            d = abs(h)
            side = 1.0 if h >= 0.0 else -1.0
            m0, m1, m2 = (
                side * normal[fc, 0],
                side * normal[fc, 1],
                side * normal[fc, 2],
            )
        else:  # past an edge or a corner: from the nearest point of the rim
            e0 = x[i, 0] - origin[fc, 0] - ca * across[fc, 0] - cs * up[fc, 0]
            e1 = x[i, 1] - origin[fc, 1] - ca * across[fc, 1] - cs * up[fc, 1]
            e2 = x[i, 2] - origin[fc, 2] - ca * across[fc, 2] - cs * up[fc, 2]
            d = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
            if d == 0.0:
                continue
            m0, m1, m2 = e0 / d, e1 / d, e2 / d
        if d < best_d:
            best, best_d = fc, d
            bn0, bn1, bn2 = m0, m1, m2
    return best, best_d, bn0, bn1, bn2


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

    No torque: roof friction acts through the centre (DESIGN §4). The face is a
    thin finite plate (:func:`roof_face_under`): a particle below it is pushed
    down, one past the eave rests on the edge. A half-space penalty over the
    face alone pushed a particle that swung back under the eave up through
    the plate with up to 2 r of overlap: a random-scenario test caught it
    injecting energy.
    """
    r = radius[i]
    fc, d, n0, n1, n2 = roof_face_under(
        x, i, r, origin, up, across, normal, length, width
    )
    if fc < 0 or fc != face_of[i]:
        spring[i, 0] = spring[i, 1] = spring[i, 2] = 0.0
    face_of[i] = fc
    if fc < 0:
        return
    vn = v[i, 0] * n0 + v[i, 1] * n1 + v[i, 2] * n2
    eta = 2.0 * zeta * math.sqrt(mass[i] * k)
    fn = contact_normal_force(r - d, -vn, k, eta)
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
