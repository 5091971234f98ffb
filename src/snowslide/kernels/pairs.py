"""Pass 1 of a step: the forces of pairs, scatter-free and race-free.

Bonds are sorted by (i, j) with i < j, so particle i owns the bonds
``bond_ptr[i]:bond_ptr[i + 1]``. Pass 1 runs over particles; each evaluates
its own bonds (physics.bonds), adds their force and torque on itself directly,
and leaves the force and torque on the other end j in that bond's slot for
pass 2 to gather. A broken bond's pair touches through the unbonded contact
law (physics.contact), with the bond's shear slot as its tangential spring,
so breaking never forces a Verlet rebuild; the Verlet rows hold only pairs
that were never bonded. Every iteration writes its own particle's row and its
own bonds' slots, so the result is the same for any thread count.

The bond law runs in tiles of TILE bonds (:func:`bond_tile`): the bonds of a
few consecutive particles are gathered into a small buffer, the law runs over
the buffer in a loop LLVM vectorises (4 bonds per AVX2 instruction), and each
particle then adds its bonds' forces from the tile in bond order, as the
scalar path (:func:`own_bonds`) does. The tiles depend only on the chunks,
which do not depend on the thread count. A chunk of few bonds (a small pack)
and a particle owning more bonds than a tile holds take the scalar path.

A particle's Verlet row is skipped while none of its pairs can touch
(:func:`row_idle`): the row's least gap at the last build against twice the
farthest any particle has moved since, less the rebuild test's shift
(kernels.step.advance keeps both). Such a row would add no force and change
no spring, so skipping it gives the same bits; in a bonded pack at rest or
sliding as one that is nearly every row, so the pass need not loop over them.

The pass reads its containers' fields once, before the parallel loop (see
kernels.containers), and hands the arrays to the row helpers by keyword.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE
from snowslide.kernels.chunks import chunk, chunk_count
from snowslide.kernels.grid import holds_spring
from snowslide.physics.bonds import (
    BondSprings,
    BondStrength,
    Frame,
    bond_frame,
    damaged_bond_force,
)
from snowslide.physics.contact import ContactLaw, contact_force
from snowslide.physics.kinematics import End, PairForce
from snowslide.physics.vector import add, row, scale, set_row


@njit(**JIT_INLINE)
def _end(x, v, omega, radius, mass, i):
    """Particle i of the arrays as an End: gathered once for all its pairs."""
    return End(row(x, i), row(v, i), row(omega, i), radius[i], mass[i])


# force [N] and torque [N m] summed on one particle (3-tuples)
Load = namedtuple("Load", ["force", "torque"])
# the columns of a bond's row of work.load_j (B, 6): the force [N] and the
# torque [N m] on its far end j, which pass 2 gathers (kernels.step)
LOAD_FORCE = 0  # (3)
LOAD_TORQUE = 3  # (3)


@njit(**JIT_INLINE)
def take_pair(b, res, load, shear, load_j):
    """Bond b's pair force ``res`` (:data:`PairForce`) on its owner: the new
    spring to its slot, the far end's force and torque to its slots, and
    ``load`` (:data:`Load`) plus the owner's share. The far end's force
    crosses to pass 2 in float32: the owner takes the same rounded value, so
    the pair's forces stay exactly opposite."""
    set_row(shear, b, res.spring)
    g0, g1, g2 = (np.float32(res.force[0]), np.float32(res.force[1]),
                  np.float32(res.force[2]))  # fmt: skip
    F, T = LOAD_FORCE, LOAD_TORQUE
    load_j[b, F], load_j[b, F + 1], load_j[b, F + 2] = -g0, -g1, -g2
    f = add(load.force, (np.float64(g0), np.float64(g1), np.float64(g2)))
    t = add(load.torque, scale(res.arm_a, res.couple))
    t0, t1, t2 = scale(res.arm_b, res.couple)
    load_j[b, T], load_j[b, T + 1], load_j[b, T + 2] = t0, t1, t2
    return Load(f, t)


@njit(**JIT_INLINE)
def take_tau(b, force, tau, spring, load, shear, load_j):
    """:func:`take_pair` of a bond between equal radii: its contact point
    halves it (arm_a = arm_b = d / 2 exactly), so the couple turns both ends
    alike and the tile gives the torque ``tau`` = arm * couple itself."""
    set_row(shear, b, spring)
    g0, g1, g2 = np.float32(force[0]), np.float32(force[1]), np.float32(force[2])
    F, T = LOAD_FORCE, LOAD_TORQUE
    load_j[b, F], load_j[b, F + 1], load_j[b, F + 2] = -g0, -g1, -g2
    load_j[b, T], load_j[b, T + 1], load_j[b, T + 2] = tau
    f = add(load.force, (np.float64(g0), np.float64(g1), np.float64(g2)))
    return Load(f, add(load.torque, tau))


@njit(**JIT_INLINE)
def own_bonds(i, a, load, x, v, omega, radius, mass, bond_ptr, bond_j, rest_length,
              k_n, eta_n, limit, cohesion, soften, shear_ratio, bond_friction,
              contact, dt, shear, intact, damage, load_j, soft):  # fmt: skip
    """``load`` (:data:`Load`) plus the bonds particle i (End ``a``) owns;
    their far ends' force and torque go to the bonds' slots (load_j,
    float32), their damage to ``damage`` where it grew. A broken bond's pair
    meets through ``contact``."""
    for q in range(bond_ptr[i], bond_ptr[i + 1]):
        load = _own_bond(
            np.uint64(q), a, load, x=x, v=v, omega=omega, radius=radius, mass=mass,
            bond_j=bond_j, rest_length=rest_length, k_n=k_n, eta_n=eta_n,
            limit=limit, cohesion=cohesion, soften=soften, shear_ratio=shear_ratio,
            bond_friction=bond_friction, contact=contact, dt=dt, shear=shear,
            intact=intact, damage=damage, load_j=load_j, soft=soft,
        )  # fmt: skip
    return load


@njit(**JIT_INLINE)
def sleeper_bonds(i, a, x, v, omega, radius, mass, bond_ptr, bond_j, rest_length,
                  k_n, eta_n, limit, cohesion, soften, shear_ratio, bond_friction,
                  contact, dt, shear, intact, damage, load_j, soft,
                  awake):  # fmt: skip
    """The bonds that particle i, asleep (kernels.sleep), owns with an awake
    far end, as :func:`own_bonds` evaluates them: their far ends need the
    force in their slots. The owner's share is not used (it does not move)."""
    load = Load((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for q in range(bond_ptr[i], bond_ptr[i + 1]):
        b = np.uint64(q)
        if awake[np.uint64(bond_j[b])] != 0:
            load = _own_bond(
                b, a, load, x=x, v=v, omega=omega, radius=radius, mass=mass,
                bond_j=bond_j, rest_length=rest_length, k_n=k_n, eta_n=eta_n,
                limit=limit, cohesion=cohesion, soften=soften,
                shear_ratio=shear_ratio, bond_friction=bond_friction,
                contact=contact, dt=dt, shear=shear, intact=intact, damage=damage,
                load_j=load_j, soft=soft,
            )  # fmt: skip


@njit(**JIT_INLINE)
def _own_bond(b, a, load, x, v, omega, radius, mass, bond_j, rest_length, k_n, eta_n,
              limit, cohesion, soften, shear_ratio, bond_friction, contact, dt,
              shear, intact, damage, load_j, soft):  # fmt: skip
    """``load`` plus bond b of the owner End ``a`` (:func:`own_bonds`)."""
    e = _end(x, v, omega, radius, mass, np.uint64(bond_j[b]))
    reach = min(rest_length[b], a.radius + e.radius)  # physics.contact
    if intact[b]:
        kn, en = np.float64(k_n[b]), np.float64(eta_n[b])  # stored float32
        springs = BondSprings(kn, shear_ratio * kn, en, math.sqrt(shear_ratio) * en)
        strength = BondStrength(np.float64(limit[b]), np.float64(cohesion[b]),
                                bond_friction, np.float64(soften[b]))  # fmt: skip
        frame = bond_frame(a, e, row(shear, b))
        step = damaged_bond_force(a, e, frame, rest_length[b], springs, strength,
                                  dt, damage[b], soft)  # fmt: skip
        _keep_damage(damage, b, step.damage)
        res = step.pair
        if not res.acting:  # broken now: from this step on the pair only touches
            intact[b] = False
            shear[b, 0] = shear[b, 1] = shear[b, 2] = 0.0
            res = contact_force(a, e, contact, dt, row(shear, b), reach)
    else:
        res = contact_force(a, e, contact, dt, row(shear, b), reach)
    return take_pair(b, res, load, shear, load_j)


@njit(**JIT_INLINE)
def _keep_damage(damage, b, new):
    """Bond b's damage after the step, stored only where it changed (the
    brittle law never changes it: no stores)."""
    if new != damage[b]:
        damage[b] = new


@njit(**JIT_INLINE)
def verlet_contacts(i, a, load, x, v, omega, radius, mass, nl_ptr, nl_j, contact, dt,
                    nl_hist, clear):  # fmt: skip
    """``load`` plus the unbonded contacts of particle i's Verlet row (full
    rows: each pair appears in both, each side takes its own force). A row
    with a pair that touches is marked in ``clear`` (-inf): it holds a
    spring, so pass 1 evaluates it at every step until the next build."""
    f, t = load.force, load.torque
    touched = False
    for q in range(nl_ptr[i], nl_ptr[i + 1]):
        p = np.uint64(q)
        e = _end(x, v, omega, radius, mass, np.uint64(nl_j[p]))
        res = contact_force(a, e, contact, dt, row(nl_hist, p), a.radius + e.radius)
        if res.acting:
            set_row(nl_hist, p, res.spring)
            f = add(f, res.force)
            t = add(t, scale(res.arm_a, res.couple))
            touched = True
        elif holds_spring(nl_hist, p):
            nl_hist[p, 0] = nl_hist[p, 1] = nl_hist[p, 2] = 0.0  # apart
    if touched:
        clear[i] = -math.inf
    return Load(f, t)


@njit(**JIT_INLINE)
def row_idle(nl_ptr, clear, slack, i):
    """Whether no pair of particle i's Verlet row can touch, nor holds a
    spring (verlet_contacts would add nothing and change nothing): a pair
    whose gap at the build was g has closed it by at most |dx_i - dx_j| <=
    |dx_i - c| + |dx_j - c| <= ``slack`` since (c the rebuild test's shift),
    and ``clear[i]`` is the least g of the row, less a margin for rounding
    (kernels.grid.verlet_clearance). NaN: not idle. An empty row is idle
    without a load of ``clear`` (most rows of a bonded pack are empty)."""
    return nl_ptr[i] == nl_ptr[i + 1] or clear[i] > slack


# Bonds per tile of the vectorised bond law: the tile's inputs and outputs
# (TILE_IN + TILE_OUT rows of float64) stay in L1 (18 KB)
TILE = 64
# The rows of a tile's inputs (``buf``; a vector's components in consecutive
# rows from the one named): what gather_tile gathers, then the frame
# bond_tile computes. The bonds' own L0, k_n, eta_n, limit, F_a, softening
# ratio, damage and spring it reads from their arrays' slices (:data:`Own`).
IN_DX = 0  # (3) x_j - x_i
IN_DV = 3  # (3) v_j - v_i
IN_WI = 6  # (3) omega_i; a uniform tile: omega_i + omega_j
IN_WJ = 9  # (3) omega_j (not in a uniform tile)
IN_RI = 12  # r_i (not in a uniform tile)
IN_RJ = 13  # r_j (not in a uniform tile)
IN_D = 14  # the frame (physics.bonds.Frame): d
IN_N = 15  # (3) n
IN_ARM_A = 18
IN_ARM_B = 19
IN_U = 20  # (3) the spring turned with the bond
TILE_IN = 23
# The rows of its outputs (``out``)
OUT_FORCE = 0  # (3) on the owner i
OUT_COUPLE = 3  # (3) the couple; a uniform tile: the torque on either end,
# (d / 2) couple (bond_tile's docstring)
OUT_ARM_A = 6  # (not in a uniform tile)
OUT_ARM_B = 7  # (not in a uniform tile)
OUT_SPRING = 8  # (3) the new spring
OUT_ACTING = 11  # 1.0: the bond holds
OUT_DAMAGE = 12  # its damage after the step
TILE_OUT = 13
MIN_TILED = 2 * TILE  # bonds of a chunk that pay for its tile's allocation

# The slices, from a tile's first bond, of the bonds' own arrays that
# bond_tile reads in place: L0 (state.bond_rest), the law constants k_n,
# eta_n, limit, cohesion F_a, soften (kernels.containers LAW_FIELDS), the
# damage, and the springs' rows of state.shear, flat (B * 3,)
Own = namedtuple("Own", ["rest", "k_n", "eta_n", "limit", "cohesion", "soften",
                         "damage", "spring"])  # fmt: skip


@njit(**JIT_INLINE)
def _at(r, k):
    """Row r, bond k of a tile: unsigned, so numba adds no negative-index
    fix-up (a compare and a select on every access of a signed k)."""
    return np.uint64(r * TILE + k)


@njit(**JIT_INLINE)
def _out_vec(out, r, k):
    """The 3-vector of tile bond k in rows r to r + 2 (unsigned, as _at)."""
    return (out[_at(r, k)], out[_at(r + 1, k)], out[_at(r + 2, k)])


@njit(**JIT_INLINE)
def _vec(buf, r, k):
    """The 3-vector of tile bond k in rows r to r + 2 (bond_tile's loops,
    whose signed k LLVM vectorises as it is)."""
    T = TILE
    return (buf[r * T + k], buf[(r + 1) * T + k], buf[(r + 2) * T + k])


@njit(**JIT_INLINE)
def _set_vec(buf, r, k, value):
    """Rows r to r + 2 of tile bond k = the 3-vector ``value``."""
    T = TILE
    buf[r * T + k], buf[(r + 1) * T + k], buf[(r + 2) * T + k] = value


@njit(**JIT_INLINE)
def _tile_frame(buf, k, r_a, r_b, u_flat):
    """physics.bonds.bond_frame of tile bond k, its ends' radii r_a, r_b, its
    spring from ``u_flat`` (the tile's bonds' rows of state.shear, flat), to
    rows IN_D to IN_U + 2 of ``buf``."""
    T = TILE
    a = End((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), r_a, 1.0)
    e = End(_vec(buf, IN_DX, k), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), r_b, 1.0)
    u = (u_flat[3 * k], u_flat[3 * k + 1], u_flat[3 * k + 2])
    fr = bond_frame(a, e, u)
    buf[IN_D * T + k] = fr.d
    _set_vec(buf, IN_N, k, fr.n)
    buf[IN_ARM_A * T + k] = fr.arm_a
    buf[IN_ARM_B * T + k] = fr.arm_b
    _set_vec(buf, IN_U, k, fr.u)


@njit(**JIT_INLINE)
def _tile_law(buf, k, a, e, own, shear_ratio, bond_friction, dt, soft):
    """The BondStep of tile bond k between ends a and e (End a at the
    origin at rest): its frame from rows IN_D to IN_U + 2 of ``buf``, its L0,
    constants and damage from ``own`` (:data:`Own`);
    physics.bonds.damaged_bond_force."""
    T = TILE
    fr = Frame(buf[IN_D * T + k], _vec(buf, IN_N, k), buf[IN_ARM_A * T + k],
               buf[IN_ARM_B * T + k], _vec(buf, IN_U, k))  # fmt: skip
    kn, en = np.float64(own.k_n[k]), np.float64(own.eta_n[k])
    springs = BondSprings(kn, shear_ratio * kn, en, math.sqrt(shear_ratio) * en)
    strength = BondStrength(np.float64(own.limit[k]), np.float64(own.cohesion[k]),
                            bond_friction, np.float64(own.soften[k]))  # fmt: skip
    return damaged_bond_force(a, e, fr, own.rest[k], springs, strength, dt,
                              own.damage[k], soft)  # fmt: skip


@njit(**JIT_INLINE)
def _uniform_law(buf, out, m, own, shear_ratio, bond_friction, dt, soft):
    """bond_tile's law where every radius is the same: the contact point
    halves each bond, so both ends' spins turn it alike and the tile holds
    their sum (rows IN_WI: the spin term is (d / 2)(w_i + w_j) x n), and the
    torque on either end is (d / 2) couple (rows OUT_COUPLE); rows IN_WJ to
    IN_RJ in and OUT_ARM_A, OUT_ARM_B out of the general tile are not used."""
    T = TILE
    zero = (0.0, 0.0, 0.0)
    for k in range(m):
        a = End(zero, zero, _vec(buf, IN_WI, k), 1.0, 1.0)
        e = End(_vec(buf, IN_DX, k), _vec(buf, IN_DV, k), zero, 1.0, 1.0)
        step = _tile_law(buf, k, a, e, own, shear_ratio, bond_friction, dt, soft)
        res = step.pair
        _set_vec(out, OUT_FORCE, k, res.force)
        _set_vec(out, OUT_COUPLE, k, scale(res.arm_a, res.couple))
        _set_vec(out, OUT_SPRING, k, res.spring)
        out[OUT_ACTING * T + k] = 1.0 if res.acting else 0.0
        out[OUT_DAMAGE * T + k] = step.damage


@njit(**JIT, fastmath={"contract"})
def bond_tile(buf, out, m, own, shear_ratio, bond_friction, dt, uniform, soft):
    """physics.bonds.damaged_bond_force on the ``m`` bonds of a tile: inputs
    ``buf`` (rows IN_*) and ``own`` (:data:`Own`: the slices, from the tile's
    first bond, of the bonds' L0, k_n, eta_n, limit, F_a, softening ratio and
    damage, and of state.shear's rows, flat: the springs before the step),
    outputs ``out`` (rows OUT_*)
    (1-D, row r of bond k at r * TILE + k). Each loop stores into one array
    only, at constant row offsets, so LLVM vectorises it (4 bonds per AVX2
    instruction) behind a few runtime checks that it overlaps none it reads;
    it does not where the loop reads the state's many arrays inlined into the
    pass (the checks would be too many). ``own`` is read in place, not copied into the
    tile: a copy is one more pass through memory for the same bits. End a
    is at the origin at rest: bond_force uses only b.x - a.x and b.v - a.v,
    which the gather made, so the arithmetic is the scalar law's, bit for bit.
    The frames of all the tile's bonds come first, in a loop of their own
    (physics.bonds.bond_frame: every square root and division of the law);
    the rest of the law is then products and sums that wait on no long chain
    of their own bond. ``soft``: some bond may soften past its peak (else every
    one takes the brittle law). ``uniform``: every radius of the pack is the
    same, so each contact point halves its bond (r / (r + r) is 0.5 exactly) and
    the tile is smaller (:func:`_uniform_law`): no radius rows, the spins' sum
    for the two spins, and one torque for both ends in place of the couple and
    its two arms. That changes the rounding of the spin term and of the owner's
    torque sum (~1e-16 of their terms; tests/unit/test_bond_tiles.py holds a
    shaken run to it) for a smaller tile (benchmarks/LOG.md)."""
    T = TILE
    u_flat = own.spring
    if uniform:  # the frames first: their roots and divisions overlap
        for k in range(m):  # equal radii: r / (r + r) = 1 / (1 + 1) = 0.5 exactly
            _tile_frame(buf, k, 1.0, 1.0, u_flat)
    else:
        for k in range(m):
            _tile_frame(buf, k, buf[IN_RI * T + k], buf[IN_RJ * T + k], u_flat)
    if uniform:
        _uniform_law(buf, out, m, own, shear_ratio, bond_friction, dt, soft)
        return
    zero = (0.0, 0.0, 0.0)
    for k in range(m):
        a = End(zero, zero, _vec(buf, IN_WI, k), buf[IN_RI * T + k], 1.0)
        e = End(_vec(buf, IN_DX, k), _vec(buf, IN_DV, k), _vec(buf, IN_WJ, k),
                buf[IN_RJ * T + k], 1.0)  # fmt: skip
        step = _tile_law(buf, k, a, e, own, shear_ratio, bond_friction, dt, soft)
        res = step.pair
        _set_vec(out, OUT_FORCE, k, res.force)
        _set_vec(out, OUT_COUPLE, k, res.couple)
        out[OUT_ARM_A * T + k] = res.arm_a
        out[OUT_ARM_B * T + k] = res.arm_b
        _set_vec(out, OUT_SPRING, k, res.spring)
        out[OUT_ACTING * T + k] = 1.0 if res.acting else 0.0
        out[OUT_DAMAGE * T + k] = step.damage


@njit(**JIT_INLINE)
def gather_tile(p0, p1, buf, x, v, omega, radius, bond_ptr, bond_j, uniform):
    """The inputs of bond_tile for the bonds particles p0..p1 - 1 own: each
    bond's far-end values, all loaded before any is stored (the stores into
    ``buf`` could alias the state's arrays for all LLVM knows: loads after a
    store would be made again), and i's once for all its bonds.
    ``uniform``: the rows of _uniform_law (the spins' sum; no far-end spin,
    no radii). The bonds' own L0, constants and springs are not copied:
    bond_tile reads them from their arrays (``own``)."""
    b0 = bond_ptr[p0]
    for ii in range(p0, p1):
        i = np.uint64(ii)
        xi0, xi1, xi2 = x[i, 0], x[i, 1], x[i, 2]
        vi0, vi1, vi2 = v[i, 0], v[i, 1], v[i, 2]
        wi0, wi1, wi2 = omega[i, 0], omega[i, 1], omega[i, 2]
        ri = radius[i]
        for q in range(bond_ptr[i], bond_ptr[i + 1]):
            b = np.uint64(q)
            j = np.uint64(bond_j[b])
            dx0, dx1, dx2 = x[j, 0] - xi0, x[j, 1] - xi1, x[j, 2] - xi2
            dv0, dv1, dv2 = v[j, 0] - vi0, v[j, 1] - vi1, v[j, 2] - vi2
            wj0, wj1, wj2 = omega[j, 0], omega[j, 1], omega[j, 2]
            k = q - b0
            buf[_at(IN_DX, k)] = dx0
            buf[_at(IN_DX + 1, k)] = dx1
            buf[_at(IN_DX + 2, k)] = dx2
            buf[_at(IN_DV, k)] = dv0
            buf[_at(IN_DV + 1, k)] = dv1
            buf[_at(IN_DV + 2, k)] = dv2
            if uniform:  # equal radii: the spins' sum (_uniform_law)
                buf[_at(IN_WI, k)] = wi0 + wj0
                buf[_at(IN_WI + 1, k)] = wi1 + wj1
                buf[_at(IN_WI + 2, k)] = wi2 + wj2
            else:
                buf[_at(IN_WI, k)] = wi0
                buf[_at(IN_WI + 1, k)] = wi1
                buf[_at(IN_WI + 2, k)] = wi2
                buf[_at(IN_WJ, k)] = wj0
                buf[_at(IN_WJ + 1, k)] = wj1
                buf[_at(IN_WJ + 2, k)] = wj2
                buf[_at(IN_RI, k)] = ri
                buf[_at(IN_RJ, k)] = radius[j]


@njit(**JIT_INLINE)
def _holds(intact, out, q, b0):
    """Whether bond q, intact before the step, holds by its tile's law."""
    return intact[np.uint64(q)] and out[_at(OUT_ACTING, q - b0)] != 0.0


@njit(**JIT_INLINE)
def _held(out, k):
    """The PairForce of tile bond k, which holds."""
    force = _out_vec(out, OUT_FORCE, k)
    couple = _out_vec(out, OUT_COUPLE, k)
    spring = _out_vec(out, OUT_SPRING, k)
    return PairForce(True, force, couple, out[_at(OUT_ARM_A, k)],
                     out[_at(OUT_ARM_B, k)], spring)  # fmt: skip


@njit(**JIT_INLINE)
def _take_held_tau(b, k, out, load, shear, load_j):
    """take_tau of tile bond k (bond b), which holds, of a uniform tile."""
    force = _out_vec(out, OUT_FORCE, k)
    tau = _out_vec(out, OUT_COUPLE, k)
    spring = _out_vec(out, OUT_SPRING, k)
    return take_tau(b, force, tau, spring, load, shear, load_j)


@njit(**JIT_INLINE)
def tile_bonds(i, a, load, b0, out, x, v, omega, radius, mass, bond_ptr, bond_j,
               rest_length, contact, dt, shear, intact, damage, load_j,
               uniform):  # fmt: skip
    """:func:`own_bonds` with each intact bond's law read from its tile
    (``out``, bond q at q - b0): the same arithmetic in the same order (a
    ``uniform`` tile: its torque row, :func:`take_tau`). A particle all of
    whose bonds hold (the common case) takes a loop without the contact
    law, whose registers then hold its sums."""
    lo, hi = bond_ptr[i], bond_ptr[i + 1]
    holds = True
    for q in range(lo, hi):
        holds &= _holds(intact, out, q, b0)
        if intact[np.uint64(q)]:  # the damage of a bond intact before the step
            _keep_damage(damage, np.uint64(q), out[_at(OUT_DAMAGE, q - b0)])
    if holds and uniform:
        for q in range(lo, hi):
            load = _take_held_tau(np.uint64(q), q - b0, out, load, shear, load_j)
        return load
    if holds:
        for q in range(lo, hi):
            load = take_pair(np.uint64(q), _held(out, q - b0), load, shear, load_j)
        return load
    for q in range(lo, hi):
        b = np.uint64(q)
        k = q - b0
        if _holds(intact, out, q, b0) and uniform:
            load = _take_held_tau(b, k, out, load, shear, load_j)
            continue
        if _holds(intact, out, q, b0):
            res = _held(out, k)
        else:
            e = _end(x, v, omega, radius, mass, np.uint64(bond_j[b]))
            reach = min(rest_length[b], a.radius + e.radius)  # physics.contact
            if intact[b]:  # broken now: from this step on the pair only touches
                intact[b] = False
                shear[b, 0] = shear[b, 1] = shear[b, 2] = 0.0
            res = contact_force(a, e, contact, dt, row(shear, b), reach)
        load = take_pair(b, res, load, shear, load_j)
    return load


@njit(**JIT, parallel=True, fastmath={"contract"})
def pair_pass(model, params, laws, state, work):
    """Gravity, own bonds and Verlet contacts of every particle (pass 1).

    Writes work.force, work.torque (N, 3): on each particle from gravity, the
    bonds it owns and its unbonded contacts [N], [N m]; work.load_j (B, 6)
    float32: the force [N] and torque [N m] of bond b on its end j, in one row
    (one stream of stores here and one row to load in pass 2; float32:
    relative rounding 6e-8, half the memory and traffic of float64);
    state.shear, intact, damage, nl_hist; work.verlet_clear of a row that touches
    (-inf: evaluated until the next build). Reads work.verlet_slack
    (:func:`row_idle`). A particle asleep (state.awake 0, kernels.sleep)
    evaluates only its bonds to awake far ends (:func:`sleeper_bonds`).
    fastmath "contract" only fuses a * b + c into one instruction: the same
    code runs every particle, so results do not depend on the thread count.
    """
    x = state.x
    v = state.v
    omega = state.omega
    shear = state.shear
    intact = state.intact
    nl_ptr = state.nl_ptr
    nl_j = state.nl_j
    nl_hist = state.nl_hist
    radius = model.radius
    mass = model.mass
    bond_ptr = model.bond_ptr
    bond_j = model.bond_j
    rest_length = state.bond_rest
    k_n = laws.k_n
    eta_n = laws.eta_n
    limit = laws.limit
    cohesion = laws.cohesion
    soften = laws.soften
    damage = state.damage
    force = work.force
    torque = work.torque
    load_j = work.load_j
    clear = work.verlet_clear
    slack = work.verlet_slack[0]
    awake = state.awake
    sleeping = params.sleep_speed > 0.0  # kernels.sleep: some particle may sleep
    shear_flat = shear.reshape(-1)  # (B * 3,): its rows, flat, for the tiles
    dt = params.dt
    gz = params.gz
    shear_ratio = params.shear_ratio
    bond_friction = params.bond_friction
    uniform = params.radius_uniform != 0.0
    soft = params.bond_softening != 0.0  # any bond softens (physics.fracture)
    contact = ContactLaw(
        params.contact_k,
        params.contact_zeta,
        params.contact_mu,
        params.contact_kt_ratio,
    )
    n_chunks = chunk_count(x.shape[0], bond_ptr[bond_ptr.shape[0] - 1])
    for c in prange(n_chunks):  # equal work: owned bonds + Verlet row + 1
        lo, hi = chunk(c, n_chunks, bond_ptr, nl_ptr, 1)
        # a chunk of few bonds (a small pack) takes the scalar law: its tile's
        # allocation would cost more than the tile saves
        tiled = bond_ptr[hi] - bond_ptr[lo] >= MIN_TILED
        tile = np.empty((TILE_IN + TILE_OUT) * TILE if tiled else 0)
        buf = tile[: TILE_IN * TILE]
        out = tile[TILE_IN * TILE :]
        p0 = lo
        while p0 < hi:
            if sleeping and awake[p0] == 0:  # asleep: the bonds to awake ends only
                i = np.uint64(p0)
                sleeper_bonds(
                    i, _end(x, v, omega, radius, mass, i), x=x, v=v, omega=omega,
                    radius=radius, mass=mass, bond_ptr=bond_ptr, bond_j=bond_j,
                    rest_length=rest_length, k_n=k_n, eta_n=eta_n, limit=limit,
                    cohesion=cohesion, soften=soften, shear_ratio=shear_ratio,
                    bond_friction=bond_friction, contact=contact, dt=dt,
                    shear=shear, intact=intact, damage=damage, load_j=load_j,
                    soft=soft, awake=awake,
                )  # fmt: skip
                p0 += 1
                continue
            b0 = bond_ptr[p0]
            p1 = p0 + 1  # one particle, by the scalar law, unless a tile is filled:
            if tiled and bond_ptr[p1] - b0 <= TILE:  # with the awake particles
                while (p1 < hi and bond_ptr[p1 + 1] - b0 <= TILE  # whose bonds fit
                       and (not sleeping or awake[p1] != 0)):  # fmt: skip
                    p1 += 1
                gather_tile(
                    p0, p1, buf, x=x, v=v, omega=omega, radius=radius,
                    bond_ptr=bond_ptr, bond_j=bond_j, uniform=uniform,
                )  # fmt: skip
                b1 = bond_ptr[p1]
                own = Own(rest_length[b0:b1], k_n[b0:b1], eta_n[b0:b1],
                          limit[b0:b1], cohesion[b0:b1], soften[b0:b1],
                          damage[b0:b1], shear_flat[3 * b0 : 3 * b1])  # fmt: skip
                bond_tile(buf, out, b1 - b0, own, shear_ratio, bond_friction, dt,
                          uniform, soft)  # fmt: skip
                for ii in range(p0, p1):
                    i = np.uint64(ii)  # unsigned: no negative-index fix-up
                    a = _end(x, v, omega, radius, mass, i)
                    load = Load((0.0, 0.0, mass[i] * gz), (0.0, 0.0, 0.0))
                    load = tile_bonds(
                        i, a, load, b0, out, x=x, v=v, omega=omega, radius=radius,
                        mass=mass, bond_ptr=bond_ptr, bond_j=bond_j,
                        rest_length=rest_length, contact=contact, dt=dt, shear=shear,
                        intact=intact, damage=damage, load_j=load_j, uniform=uniform,
                    )  # fmt: skip
                    if not row_idle(nl_ptr, clear, slack, i):
                        load = verlet_contacts(
                            i, a, load, x=x, v=v, omega=omega, radius=radius,
                            mass=mass, nl_ptr=nl_ptr, nl_j=nl_j, contact=contact,
                            dt=dt, nl_hist=nl_hist, clear=clear,
                        )  # fmt: skip
                    set_row(force, i, load.force)
                    set_row(torque, i, load.torque)
            else:
                i = np.uint64(p0)
                a = _end(x, v, omega, radius, mass, i)
                load = Load((0.0, 0.0, mass[i] * gz), (0.0, 0.0, 0.0))
                load = own_bonds(
                    i, a, load, x=x, v=v, omega=omega, radius=radius, mass=mass,
                    bond_ptr=bond_ptr, bond_j=bond_j, rest_length=rest_length,
                    k_n=k_n, eta_n=eta_n, limit=limit, cohesion=cohesion,
                    soften=soften, shear_ratio=shear_ratio,
                    bond_friction=bond_friction, contact=contact, dt=dt,
                    shear=shear, intact=intact, damage=damage, load_j=load_j,
                    soft=soft,
                )  # fmt: skip
                if not row_idle(nl_ptr, clear, slack, i):
                    load = verlet_contacts(
                        i, a, load, x=x, v=v, omega=omega, radius=radius, mass=mass,
                        nl_ptr=nl_ptr, nl_j=nl_j, contact=contact, dt=dt,
                        nl_hist=nl_hist, clear=clear,
                    )  # fmt: skip
                set_row(force, i, load.force)
                set_row(torque, i, load.torque)
            p0 = p1
