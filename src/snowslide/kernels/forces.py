"""Pass 1 of a step: the forces of pairs, scatter-free and race-free.

Bonds are sorted by (i, j) with i < j, so particle i owns the bonds
``bond_ptr[i]:bond_ptr[i + 1]``. Pass 1 runs over particles; each evaluates
its own bonds (Eqs. 2, 3, 5), adds their force and torque on itself directly,
and leaves the force and torque on the other end j in that bond's slot for
pass 2 to gather. A broken bond's pair touches through the unbonded contact
law, with the bond's shear slot as its tangential spring, so breaking never
forces a Verlet rebuild; the Verlet rows hold only pairs that were never
bonded. Every iteration writes its own particle's row and its own bonds'
slots, so the result is the same for any thread count.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE
from snowslide.kernels.chunks import chunk, chunk_count
from snowslide.kernels.params import (
    P_CK,
    P_CKT,
    P_CMU,
    P_CZETA,
    P_DT,
    P_GZ,
    P_LAMBDA,
    P_SHEAR_RATIO,
)
from snowslide.physics.bonds import (
    bond_normal_force,
    breaks_in_shear_squared,
    breaks_in_tension,
)
from snowslide.physics.contact import contact_normal_force
from snowslide.physics.friction import capped_spring


@njit(**JIT_INLINE)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(**JIT_INLINE)
def relative_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j):
    """Velocity of j's contact point relative to i's; contact at r_i along n
    from i, at r_j from j: v_j - v_i - (r_i w_i + r_j w_j) x n."""
    o0 = r_i * omega[i, 0] + r_j * omega[j, 0]
    o1 = r_i * omega[i, 1] + r_j * omega[j, 1]
    o2 = r_i * omega[i, 2] + r_j * omega[j, 2]
    c0, c1, c2 = _cross(o0, o1, o2, n0, n1, n2)
    return v[j, 0] - v[i, 0] - c0, v[j, 1] - v[i, 1] - c1, v[j, 2] - v[i, 2] - c2


@njit(**JIT_INLINE)
def turn_into_plane(u0, u1, u2, n0, n1, n2):
    """The shear spring u turned into the plane normal to the unit vector n,
    at its length: u less its n component, scaled by 1 / sqrt(1 - q) where
    q = (u.n)^2 / |u|^2 (a series, to 3e-13, for the small turns of a step)."""
    old2 = u0 * u0 + u1 * u1 + u2 * u2
    if old2 == 0.0:
        return u0, u1, u2
    inv_old2 = 1.0 / old2  # needs only u: off the path that waits for n
    un = u0 * n0 + u1 * n1 + u2 * n2
    q = un * un * inv_old2
    if q < 1.0e-4:
        s = 1.0 + q * (0.5 + 0.375 * q)
    elif q < 1.0:
        s = math.sqrt(1.0 / (1.0 - q))
    else:  # u along n: no tangent direction left to keep
        return 0.0, 0.0, 0.0
    return (u0 - un * n0) * s, (u1 - un * n1) * s, (u2 - un * n2) * s


@njit(**JIT_INLINE)
def bond_law(x, v, omega, radius, i, j, rest, k_n, k_s, eta_n, eta_s, limit,
             cohesion, lam, dt, u0, u1, u2):  # fmt: skip
    """Eqs. (2), (3), (5) on the bond between particles i and j.

    u0..u2 : the shear spring [m] before the step.
    Returns (broken, F0, F1, F2, c0, c1, c2, r_i, r_j, u0, u1, u2): F the force
    on i [N]; c = n x F_s, so that the torques are r_i c on i and r_j c on j
    [N m]; the lever arms r_i, r_j [m] (they sum to d, so a rigid rotation
    moves no spring); the new spring. A bond that breaks returns no force.
    """
    d0, d1, d2 = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
    d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    inv = 1.0 / d
    n0, n1, n2 = d0 * inv, d1 * inv, d2 * inv
    r_i = d * (radius[i] / (radius[i] + radius[j]))
    r_j = d - r_i
    w0, w1, w2 = relative_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j)
    wn = w0 * n0 + w1 * n1 + w2 * n2
    w0, w1, w2 = w0 - wn * n0, w1 - wn * n1, w2 - wn * n2
    u0, u1, u2 = turn_into_plane(u0, u1, u2, n0, n1, n2)
    u0, u1, u2 = u0 + w0 * dt, u1 + w1 * dt, u2 + w2 * dt
    stretch = d - rest
    fn = bond_normal_force(stretch, wn, k_n, eta_n)
    f0 = k_s * u0 + eta_s * w0
    f1 = k_s * u1 + eta_s * w1
    f2 = k_s * u2 + eta_s * w2
    if breaks_in_tension(stretch, rest, limit) or breaks_in_shear_squared(
        f0 * f0 + f1 * f1 + f2 * f2, fn, cohesion, lam
    ):
        return True, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, r_i, r_j, u0, u1, u2
    c0, c1, c2 = _cross(n0, n1, n2, f0, f1, f2)
    return (False, fn * n0 + f0, fn * n1 + f1, fn * n2 + f2, c0, c1, c2, r_i, r_j,
            u0, u1, u2)  # fmt: skip


@njit(**JIT_INLINE)
def contact_law(x, v, omega, radius, mass, i, j, k, zeta, mu, kt_ratio, dt, u0, u1,
                u2):  # fmt: skip
    """Unbonded spring-dashpot contact with capped friction between i and j.

    u0..u2 : the pair's tangential spring [m] before the step.
    Returns (touching, F0, F1, F2, c0, c1, c2, r_i, r_j, u0, u1, u2) like
    :func:`bond_law`; apart: no force and a zero spring.
    """
    d0, d1, d2 = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
    d2sum = d0 * d0 + d1 * d1 + d2 * d2
    reach = radius[i] + radius[j]
    if d2sum >= reach * reach or d2sum == 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    d = math.sqrt(d2sum)
    overlap = reach - d
    inv = 1.0 / d
    n0, n1, n2 = d0 * inv, d1 * inv, d2 * inv
    m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
    eta = 2.0 * zeta * math.sqrt(m_eff * k)
    r_i, r_j = radius[i] - 0.5 * overlap, radius[j] - 0.5 * overlap
    w0, w1, w2 = relative_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j)
    wn = w0 * n0 + w1 * n1 + w2 * n2
    fn = contact_normal_force(overlap, -wn, k, eta)
    un = u0 * n0 + u1 * n1 + u2 * n2
    kt = kt_ratio * k
    ft = capped_spring(
        u0 - un * n0,
        u1 - un * n1,
        u2 - un * n2,
        w0 - wn * n0,
        w1 - wn * n1,
        w2 - wn * n2,
        dt,
        kt,
        2.0 * zeta * math.sqrt(m_eff * kt),
        mu * fn,
    )
    c0, c1, c2 = _cross(n0, n1, n2, ft[0], ft[1], ft[2])
    return (True, -fn * n0 + ft[0], -fn * n1 + ft[1], -fn * n2 + ft[2], c0, c1, c2,
            r_i, r_j, ft[3], ft[4], ft[5])  # fmt: skip


@njit(**JIT, parallel=True, fastmath={"contract"})
def pair_pass(
    params,
    x,
    v,
    omega,
    radius,
    mass,
    bond_ptr,
    bond_j,
    rest_length,
    k_n,
    eta_n,
    limit,
    cohesion,
    nl_ptr,
    nl_j,
    # in/out
    shear,
    intact,
    nl_hist,
    # outputs
    force,
    torque,
    force_j,
    torque_j,
):
    """Gravity, own bonds and Verlet contacts of every particle (pass 1).

    shear              : (B, 3) bond shear springs; a broken bond's contact spring
    force, torque      : (N, 3) on each particle from gravity, the bonds it owns
                         and its unbonded contacts [N], [N m]
    force_j, torque_j  : (B, 3) float32: force and torque of bond b on its end j
                         (relative rounding 6e-8; half the memory and traffic
                         of float64, the largest arrays of a run)
    fastmath "contract" only fuses a * b + c into one instruction: the same
    code runs every particle, so results do not depend on the thread count.
    """
    gz, lam, dt = params[P_GZ], params[P_LAMBDA], params[P_DT]
    ck, czeta, cmu, ckt = params[P_CK], params[P_CZETA], params[P_CMU], params[P_CKT]
    shear_ratio = params[P_SHEAR_RATIO]  # k_s / k_n; eta_s / eta_n is its sqrt
    sqrt_ratio = math.sqrt(shear_ratio)
    n_chunks = chunk_count(x.shape[0])
    for c in prange(n_chunks):  # equal work: owned bonds + Verlet row + 1
        lo, hi = chunk(c, n_chunks, bond_ptr, nl_ptr, 1)
        for ii in range(lo, hi):
            i = np.uint64(ii)  # unsigned: no negative-index fix-up
            fx, fy, fz = 0.0, 0.0, mass[i] * gz
            tx = ty = tz = 0.0
            for q in range(bond_ptr[i], bond_ptr[i + 1]):
                b = np.uint64(q)  # unsigned indices skip the negative-index fix-up
                j = np.uint64(bond_j[b])
                broken = not intact[b]
                if not broken:
                    kn, en = k_n[b], eta_n[b]
                    res = bond_law(x, v, omega, radius, i, j, rest_length[b], kn,
                                   shear_ratio * kn, en, sqrt_ratio * en, limit[b],
                                   cohesion[b], lam, dt, shear[b, 0], shear[b, 1],
                                   shear[b, 2])  # fmt: skip
                    if res[0]:  # broken now: from this step on the pair only touches
                        intact[b] = False
                        shear[b, 0] = shear[b, 1] = shear[b, 2] = 0.0
                        broken = True
                if broken:
                    res = contact_law(x, v, omega, radius, mass, i, j, ck, czeta, cmu,
                                      ckt, dt, shear[b, 0], shear[b, 1],
                                      shear[b, 2])  # fmt: skip
                shear[b, 0], shear[b, 1], shear[b, 2] = res[9], res[10], res[11]
                # the far end's force crosses to pass 2 in float32: i takes the same
                # rounded value, so the pair's forces stay exactly opposite
                g0, g1, g2 = np.float32(res[1]), np.float32(res[2]), np.float32(res[3])
                force_j[b, 0], force_j[b, 1], force_j[b, 2] = -g0, -g1, -g2
                fx += np.float64(g0)
                fy += np.float64(g1)
                fz += np.float64(g2)
                r_i, r_j = res[7], res[8]
                tx += r_i * res[4]
                ty += r_i * res[5]
                tz += r_i * res[6]
                torque_j[b, 0] = r_j * res[4]
                torque_j[b, 1] = r_j * res[5]
                torque_j[b, 2] = r_j * res[6]
            for q in range(nl_ptr[i], nl_ptr[i + 1]):
                p = np.uint64(q)
                j = np.uint64(nl_j[p])
                res = contact_law(x, v, omega, radius, mass, i, j, ck, czeta, cmu,
                                  ckt, dt, nl_hist[p, 0], nl_hist[p, 1],
                                  nl_hist[p, 2])  # fmt: skip
                if res[0]:
                    nl_hist[p, 0], nl_hist[p, 1], nl_hist[p, 2] = (
                        res[9],
                        res[10],
                        res[11],
                    )
                    fx += res[1]
                    fy += res[2]
                    fz += res[3]
                    tx += res[7] * res[4]
                    ty += res[7] * res[5]
                    tz += res[7] * res[6]
                elif (
                    nl_hist[p, 0] != 0.0 or nl_hist[p, 1] != 0.0 or nl_hist[p, 2] != 0.0
                ):
                    nl_hist[p, 0] = nl_hist[p, 1] = nl_hist[p, 2] = 0.0  # apart
            force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
            torque[i, 0], torque[i, 1], torque[i, 2] = tx, ty, tz
