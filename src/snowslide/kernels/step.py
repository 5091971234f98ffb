"""The step loop in compiled code: many steps per call (DESIGN §7).

Scalars travel in one ``params`` array indexed by the ``P_*`` constants below,
so that the kernels' signatures stay short and equal for every caller.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from snowslide.kernels.forces import bond_pass, contact_row, gather_bonds
from snowslide.kernels.grid import build_neighbours
from snowslide.kernels.surfaces import ground_contact, roof_contact

P_DT, P_GZ, P_LAMBDA = 0, 1, 2
P_CK, P_CZETA, P_CMU, P_CKT = 3, 4, 5, 6
P_RK, P_RZETA, P_RKT, P_MUS, P_MUK = 7, 8, 9, 10, 11
P_GK, P_GZETA, P_GMU = 12, 13, 14
P_SKIN = 15
N_PARAMS = 16

STATUS_OK, STATUS_NONFINITE = 0, 1


@njit(cache=True, parallel=True)
def particle_pass(
    params,
    x,
    v,
    omega,
    radius,
    mass,
    adhesion,
    inc_ptr,
    inc_bond,
    bond_i,
    bond_force,
    torque_i,
    torque_j,
    intact,
    nl_ptr,
    nl_j,
    nl_bond,
    origin,
    up,
    across,
    normal,
    length,
    width,
    # outputs
    nl_hist,
    roof_spring,
    roof_stuck,
    roof_face,
    ground_spring,
    force,
    torque,
):
    """Force and torque on every particle: gravity, bonds, contacts, roof, ground."""
    dt = params[P_DT]
    for i in prange(x.shape[0]):
        f = force[i]  # row views: accumulate in place, no allocation per particle
        t = torque[i]
        f[0] = f[1] = 0.0
        f[2] = mass[i] * params[P_GZ]
        t[0] = t[1] = t[2] = 0.0
        gather_bonds(i, inc_ptr, inc_bond, bond_i, bond_force, torque_i, torque_j, f, t)
        contact_row(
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
            params[P_CK],
            params[P_CZETA],
            params[P_CMU],
            params[P_CKT],
            dt,
            nl_hist,
            f,
            t,
        )
        roof_contact(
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
            params[P_RK],
            params[P_RZETA],
            params[P_RKT],
            params[P_MUS],
            params[P_MUK],
            dt,
            roof_spring,
            roof_stuck,
            roof_face,
            f,
        )
        ground_contact(
            i,
            x,
            v,
            radius,
            mass,
            params[P_GK],
            params[P_GZETA],
            params[P_GMU],
            dt,
            ground_spring,
            f,
        )


@njit(cache=True, parallel=True)
def integrate(
    dt,
    mass,
    inertia,
    force,
    torque,
    x_ref,
    # outputs
    x,
    v,
    omega,
    disp2,
):
    """Semi-implicit (symplectic) Euler; returns the count of non-finite particles.

    disp2 : (N,) squared displacement since the last neighbour build [m^2]
    """
    bad = 0
    for i in prange(x.shape[0]):
        d2 = 0.0
        for a in range(3):
            v[i, a] += force[i, a] / mass[i] * dt
            x[i, a] += v[i, a] * dt
            omega[i, a] += torque[i, a] / inertia[i] * dt
            e = x[i, a] - x_ref[i, a]
            d2 += e * e
        disp2[i] = d2
        if not (math.isfinite(d2) and math.isfinite(v[i, 0] + v[i, 1] + v[i, 2])):
            bad += 1
    return bad


@njit(cache=True)
def advance(
    n_steps,
    params,
    x,
    v,
    omega,
    radius,
    mass,
    inertia,
    adhesion,
    roof_spring,
    roof_stuck,
    roof_face,
    ground_spring,
    force,
    torque,
    x_ref,
    disp2,
    bond_i,
    bond_j,
    rest_length,
    k_n,
    k_s,
    eta_n,
    eta_s,
    limit,
    cohesion,
    shear,
    intact,
    bond_force,
    torque_i,
    torque_j,
    inc_ptr,
    inc_other,
    inc_bond,
    origin,
    up,
    across,
    normal,
    length,
    width,
    nl_ptr,
    nl_j,
    nl_bond,
    nl_hist,
):
    """Run up to ``n_steps`` steps, rebuilding the Verlet lists when needed.

    Stops early when a particle goes non-finite. Returns (steps, status,
    rebuilds, nl_ptr, nl_j, nl_bond, nl_hist): the lists may be new arrays.
    """
    dt = params[P_DT]
    skin = params[P_SKIN]
    limit2 = 0.25 * skin * skin  # rebuild at half the skin
    rebuilds = 0
    for s in range(n_steps):
        bond_pass(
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
            params[P_LAMBDA],
            dt,
            shear,
            intact,
            bond_force,
            torque_i,
            torque_j,
        )
        particle_pass(
            params,
            x,
            v,
            omega,
            radius,
            mass,
            adhesion,
            inc_ptr,
            inc_bond,
            bond_i,
            bond_force,
            torque_i,
            torque_j,
            intact,
            nl_ptr,
            nl_j,
            nl_bond,
            origin,
            up,
            across,
            normal,
            length,
            width,
            nl_hist,
            roof_spring,
            roof_stuck,
            roof_face,
            ground_spring,
            force,
            torque,
        )
        bad = integrate(dt, mass, inertia, force, torque, x_ref, x, v, omega, disp2)
        if bad > 0:
            return s + 1, STATUS_NONFINITE, rebuilds, nl_ptr, nl_j, nl_bond, nl_hist
        worst = 0.0
        for i in range(x.shape[0]):
            worst = max(worst, disp2[i])
        if worst > limit2:
            nl_ptr, nl_j, nl_bond, nl_hist = build_neighbours(
                x, radius, skin, inc_ptr, inc_other, inc_bond, nl_ptr, nl_j, nl_hist
            )
            x_ref[:] = x
            rebuilds += 1
    return n_steps, STATUS_OK, rebuilds, nl_ptr, nl_j, nl_bond, nl_hist


def incidence(n: int, bond_i: np.ndarray, bond_j: np.ndarray):
    """CSR of each particle's bonds sorted by the other particle: (ptr, other, bond)."""
    ends = np.concatenate([bond_i, bond_j])
    other = np.concatenate([bond_j, bond_i])
    ids = np.concatenate([np.arange(len(bond_i)), np.arange(len(bond_i))])
    order = np.lexsort((other, ends))
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(ptr, ends + 1, 1)
    return (np.cumsum(ptr), other[order].astype(np.int32), ids[order].astype(np.int32))
