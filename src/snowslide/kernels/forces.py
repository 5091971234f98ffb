"""Force passes of one step; race-free: every loop iteration writes its own slot.

Pass 1 (per bond) evaluates Eqs. (2), (3) and (5) and stores the force and the
two torques of each bond. Pass 2 (per particle) gathers its bonds through a CSR
incidence list, adds contacts from its full Verlet row, the roof, the ground and
gravity. Pass 3 integrates (semi-implicit Euler, symplectic).
"""

from __future__ import annotations

import math

from numba import njit, prange

from snowslide.physics.bonds import (
    bond_normal_force,
    breaks_in_shear,
    breaks_in_tension,
)
from snowslide.physics.contact import contact_normal_force
from snowslide.physics.friction import capped_spring


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _contact_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j):
    """Velocity of j's contact point relative to i's; contact at r_i along n from i."""
    ci = _cross(omega[i, 0], omega[i, 1], omega[i, 2], n0, n1, n2)
    cj = _cross(omega[j, 0], omega[j, 1], omega[j, 2], n0, n1, n2)
    return (
        v[j, 0] - v[i, 0] - r_j * cj[0] - r_i * ci[0],
        v[j, 1] - v[i, 1] - r_j * cj[1] - r_i * ci[1],
        v[j, 2] - v[i, 2] - r_j * cj[2] - r_i * ci[2],
    )


@njit(cache=True, parallel=True)
def bond_pass(
    x,
    v,
    omega,
    radius,
    bond_i,
    bond_j,
    rest_length,
    k_n,
    k_s,
    eta_n,
    eta_s,
    limit,
    cohesion,
    lam,
    dt,
    # outputs
    shear,
    intact,
    bond_force,
    torque_i,
    torque_j,
):
    """Eqs. (2), (3), (5) per bond; zero force for broken bonds.

    shear     : (B, 3) accumulated shear displacement u_s [m], kept tangent to n
                and at its length when the bond turns (in/out)
    bond_force: (B, 3) force on i [N] (j gets the opposite)
    torque_*  : (B, 3) torque on i and on j [N m]
    """
    for b in prange(bond_i.shape[0]):
        for a in range(3):
            bond_force[b, a] = 0.0
            torque_i[b, a] = 0.0
            torque_j[b, a] = 0.0
        if not intact[b]:
            continue
        i, j = bond_i[b], bond_j[b]
        d0, d1, d2 = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
        d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        n0, n1, n2 = d0 / d, d1 / d, d2 / d
        r_i = d * radius[i] / (radius[i] + radius[j])  # lever arms sum to d, so a
        r_j = d - r_i  # rigid rotation has zero relative contact velocity
        w0, w1, w2 = _contact_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j)
        wn = w0 * n0 + w1 * n1 + w2 * n2
        w0, w1, w2 = w0 - wn * n0, w1 - wn * n1, w2 - wn * n2
        # turn the stored shear displacement into the new tangent plane
        u0, u1, u2 = shear[b, 0], shear[b, 1], shear[b, 2]
        un = u0 * n0 + u1 * n1 + u2 * n2
        old = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        u0, u1, u2 = u0 - un * n0, u1 - un * n1, u2 - un * n2
        new = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        if new > 0.0:
            s = old / new
            u0, u1, u2 = u0 * s, u1 * s, u2 * s
        u0, u1, u2 = u0 + w0 * dt, u1 + w1 * dt, u2 + w2 * dt
        stretch = d - rest_length[b]
        fn = bond_normal_force(stretch, wn, k_n[b], eta_n[b])
        f0 = k_s[b] * u0 + eta_s[b] * w0
        f1 = k_s[b] * u1 + eta_s[b] * w1
        f2 = k_s[b] * u2 + eta_s[b] * w2
        fs = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        if breaks_in_tension(stretch, rest_length[b], limit[b]) or breaks_in_shear(
            fs, fn, cohesion[b], lam
        ):
            intact[b] = False
            shear[b, 0] = shear[b, 1] = shear[b, 2] = 0.0
            continue
        shear[b, 0], shear[b, 1], shear[b, 2] = u0, u1, u2
        bond_force[b, 0] = fn * n0 + f0
        bond_force[b, 1] = fn * n1 + f1
        bond_force[b, 2] = fn * n2 + f2
        t = _cross(n0, n1, n2, f0, f1, f2)
        for a in range(3):
            torque_i[b, a] = r_i * t[a]
            torque_j[b, a] = r_j * t[a]


@njit(cache=True)
def gather_bonds(i, inc_ptr, inc_bond, bond_i, bond_force, torque_i, torque_j, f, t):
    """Add the bond forces and torques on particle i into f, t (3,)."""
    for p in range(inc_ptr[i], inc_ptr[i + 1]):
        b = inc_bond[p]
        sign = 1.0 if bond_i[b] == i else -1.0
        tq = torque_i if bond_i[b] == i else torque_j
        for a in range(3):
            f[a] += sign * bond_force[b, a]
            t[a] += tq[b, a]


@njit(cache=True)
def contact_row(
    i,
    x,
    v,
    omega,
    radius,
    mass,
    nl_ptr,
    nl_j,
    nl_bond,
    intact,
    k,
    zeta,
    mu,
    kt_ratio,
    dt,
    hist,
    f,
    t,
):
    """Add the unbonded contacts of particle i (its Verlet row) into f, t."""
    for p in range(nl_ptr[i], nl_ptr[i + 1]):
        j = nl_j[p]
        b = nl_bond[p]
        if b >= 0 and intact[b]:  # bonded pairs interact through the bond only
            continue
        d0, d1, d2 = x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2]
        d2sum = d0 * d0 + d1 * d1 + d2 * d2
        reach = radius[i] + radius[j]
        if d2sum >= reach * reach or d2sum == 0.0:
            hist[p, 0] = hist[p, 1] = hist[p, 2] = 0.0
            continue
        d = math.sqrt(d2sum)
        overlap = reach - d
        n0, n1, n2 = d0 / d, d1 / d, d2 / d
        m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
        eta = 2.0 * zeta * math.sqrt(m_eff * k)
        r_i, r_j = radius[i] - 0.5 * overlap, radius[j] - 0.5 * overlap
        w0, w1, w2 = _contact_velocity(v, omega, i, j, n0, n1, n2, r_i, r_j)
        wn = w0 * n0 + w1 * n1 + w2 * n2
        fn = contact_normal_force(overlap, -wn, k, eta)
        u0, u1, u2 = hist[p, 0], hist[p, 1], hist[p, 2]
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
        hist[p, 0], hist[p, 1], hist[p, 2] = ft[3], ft[4], ft[5]
        f[0] += -fn * n0 + ft[0]
        f[1] += -fn * n1 + ft[1]
        f[2] += -fn * n2 + ft[2]
        tq = _cross(n0, n1, n2, ft[0], ft[1], ft[2])
        for a in range(3):
            t[a] += r_i * tq[a]
