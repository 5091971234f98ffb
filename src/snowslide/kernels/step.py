"""The step loop in compiled code: many steps per call (DESIGN §7).

Two parallel passes per step: :func:`kernels.forces.pair_pass` (gravity, the
bonds each particle owns, its Verlet contacts) and :func:`finish_pass` (the
bonds of which it is the far end, roof, ground, integration). Scalars travel
in one ``params`` array indexed by the ``P_*`` constants of kernels.params.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE
from snowslide.kernels.chunks import chunk, chunk_count
from snowslide.kernels.forces import pair_pass
from snowslide.kernels.grid import build_neighbours
from snowslide.kernels.params import (  # noqa: F401  (re-exported for callers)
    N_PARAMS,
    P_CK,
    P_CKT,
    P_CMU,
    P_CZETA,
    P_DT,
    P_GK,
    P_GMU,
    P_GZ,
    P_GZETA,
    P_LAMBDA,
    P_MUK,
    P_MUS,
    P_RK,
    P_RKT,
    P_RZETA,
    P_SHEAR_RATIO,
    P_SKIN,
)
from snowslide.kernels.surfaces import ground_contact, roof_contact

STATUS_OK, STATUS_NONFINITE = 0, 1


@njit(**JIT, parallel=True)
def finish_pass(
    params,
    limit2,
    mass,
    inertia,
    radius,
    adhesion,
    in_ptr,
    in_bond,
    force_j,
    torque_j,
    origin,
    up,
    across,
    normal,
    length,
    width,
    x_ref,
    shift,
    # in/out
    force,
    torque,
    roof_spring,
    roof_stuck,
    roof_face,
    ground_spring,
    x,
    v,
    omega,
):
    """Pass 2: gather, roof, ground, then semi-implicit (symplectic) Euler.

    Adds to each particle's pass-1 force the bonds it is the j end of (through
    the CSR ``in_ptr``/``in_bond``), the roof and the ground, and moves it: it
    reads only its own state and the bond slots, so it updates x, v, omega in
    place.

    shift : (3,) a displacement c [m]; a particle counts as moved when its
            displacement since the last neighbour build, less c, exceeds
            sqrt(limit2). Any c is valid: two particles' distance changes by at
            most |dx_i - c| + |dx_j - c|, so a pack sliding as one never counts.
    Returns (non-finite count, moved count, lo0, lo1, lo2, hi0, hi1, hi2): the
    box of the displacements, whose middle is the next step's c.
    """
    dt = params[P_DT]
    bad = 0
    moved = 0
    c0, c1, c2 = shift[0], shift[1], shift[2]
    lo0 = lo1 = lo2 = math.inf
    hi0 = hi1 = hi2 = -math.inf
    n_chunks = chunk_count(x.shape[0])
    for c in prange(n_chunks):  # equal work: its far-end bonds + 4 per particle
        lo, hi = chunk(c, n_chunks, in_ptr, in_ptr, 8)
        for ii in range(lo, hi):
            i = np.uint64(ii)  # unsigned: no negative-index fix-up
            f = force[i]  # row views: accumulate in place, no allocation per particle
            t = torque[i]
            for q in range(in_ptr[i], in_ptr[i + 1]):
                b = np.uint64(in_bond[q])  # unsigned: no negative-index fix-up
                f[0] += np.float64(force_j[b, 0])
                f[1] += np.float64(force_j[b, 1])
                f[2] += np.float64(force_j[b, 2])
                t[0] += np.float64(torque_j[b, 0])
                t[1] += np.float64(torque_j[b, 1])
                t[2] += np.float64(torque_j[b, 2])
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
            for a in range(3):
                v[i, a] += f[a] / mass[i] * dt
                x[i, a] += v[i, a] * dt
                omega[i, a] += t[a] / inertia[i] * dt
            e0 = x[i, 0] - x_ref[i, 0]
            e1 = x[i, 1] - x_ref[i, 1]
            e2 = x[i, 2] - x_ref[i, 2]
            lo0, lo1, lo2 = min(lo0, e0), min(lo1, e1), min(lo2, e2)
            hi0, hi1, hi2 = max(hi0, e0), max(hi1, e1), max(hi2, e2)
            d2 = (e0 - c0) ** 2 + (e1 - c1) ** 2 + (e2 - c2) ** 2
            if not (math.isfinite(d2) and math.isfinite(v[i, 0] + v[i, 1] + v[i, 2])):
                bad += 1
            elif d2 > limit2:
                moved += 1
    return bad, moved, lo0, lo1, lo2, hi0, hi1, hi2


@njit(**JIT_INLINE)
def rebuild_limit2(skin):
    """finish_pass's threshold [m^2]: rebuild once a displacement (less the
    shift) passes half the skin, as two particles can then have closed it."""
    return 0.25 * skin * skin


@njit(**JIT)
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
    shift,
    bond_ptr,
    bond_j,
    rest_length,
    k_n,
    eta_n,
    limit,
    cohesion,
    shear,
    intact,
    force_j,
    torque_j,
    in_ptr,
    in_bond,
    origin,
    up,
    across,
    normal,
    length,
    width,
    nl_ptr,
    nl_j,
    nl_hist,
):
    """Run up to ``n_steps`` steps, rebuilding the Verlet lists when needed.

    Stops early when a particle goes non-finite. Returns (steps, status,
    rebuilds, nl_ptr, nl_j, nl_hist): the lists may be new arrays.
    """
    skin = params[P_SKIN]
    limit2 = rebuild_limit2(skin)
    rebuilds = 0
    for s in range(n_steps):
        pair_pass(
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
            shear,
            intact,
            nl_hist,
            force,
            torque,
            force_j,
            torque_j,
        )
        bad, moved, lo0, lo1, lo2, hi0, hi1, hi2 = finish_pass(
            params,
            limit2,
            mass,
            inertia,
            radius,
            adhesion,
            in_ptr,
            in_bond,
            force_j,
            torque_j,
            origin,
            up,
            across,
            normal,
            length,
            width,
            x_ref,
            shift,
            force,
            torque,
            roof_spring,
            roof_stuck,
            roof_face,
            ground_spring,
            x,
            v,
            omega,
        )
        if bad > 0:
            return s + 1, STATUS_NONFINITE, rebuilds, nl_ptr, nl_j, nl_hist
        if moved > 0:
            nl_ptr, nl_j, nl_hist = build_neighbours(
                x, radius, skin, bond_ptr, bond_j, nl_ptr, nl_j, nl_hist
            )
            x_ref[:] = x
            shift[:] = 0.0
            rebuilds += 1
        else:  # the middle of the displacements' box: the smallest max |dx - c|
            shift[0] = 0.5 * (lo0 + hi0)  # along each axis
            shift[1] = 0.5 * (lo1 + hi1)
            shift[2] = 0.5 * (lo2 + hi2)
    return n_steps, STATUS_OK, rebuilds, nl_ptr, nl_j, nl_hist


def bond_layout(n: int, bond_i: np.ndarray, bond_j: np.ndarray):
    """The bond tables of the passes: (bond_ptr, in_ptr, in_bond).

    Bonds must be sorted by (i, j) with i < j (``scene.build_bonds`` makes them
    so): particle i owns bonds ``bond_ptr[i]:bond_ptr[i + 1]``, and
    ``in_bond[in_ptr[j]:in_ptr[j + 1]]`` are the bonds whose end j it is, in
    bond order.
    """
    i = np.asarray(bond_i, dtype=np.int64)
    j = np.asarray(bond_j, dtype=np.int64)
    if len(i) and not (
        np.all(i < j)
        and np.all((i[1:] > i[:-1]) | ((i[1:] == i[:-1]) & (j[1:] > j[:-1])))
    ):
        raise ValueError("bonds must be sorted by (i, j), unique, with i < j")
    bond_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(i, minlength=n), out=bond_ptr[1:])
    in_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(j, minlength=n), out=in_ptr[1:])
    in_bond = np.argsort(j, kind="stable").astype(np.int32)
    return bond_ptr, in_ptr, in_bond
