"""The step loop in compiled code: many steps per call (DESIGN §7).

Two parallel passes per step: :func:`kernels.pairs.pair_pass` (gravity, the
bonds each particle owns, its Verlet contacts) and :func:`finish_pass` (the
bonds of which it is the far end, roof, guards, ground, integration), then,
with guards, the serial sum of the force on each (:func:`guard_loads`), and
the neighbour lists are rebuilt when a particle has moved far enough (by the
global test of :func:`finish_pass`, or by fragments, kernels.groups). Every
function takes the containers of kernels.containers.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE
from snowslide.kernels.chunks import chunk, chunk_count
from snowslide.kernels.grid import rebuild, verlet_clearance
from snowslide.kernels.groups import groups_moved
from snowslide.kernels.pairs import LOAD_FORCE, LOAD_TORQUE, Load, pair_pass
from snowslide.kernels.sleep import apply_wakes, count_awake, quiet_now, wake_neighbours
from snowslide.kernels.surfaces import (
    Guards,
    Mesh,
    Plates,
    Surfaces,
    ground_contact,
    guard_contact,
    roof_contact,
)
from snowslide.physics.ground import GroundLaw
from snowslide.physics.roof import RoofLaw

STATUS_OK, STATUS_NONFINITE = 0, 1

# steps taken, status, neighbour rebuilds, the (possibly new) Verlet lists
# and fragments of the rebuild test (a rebuild replaces the state's arrays),
# and the particle-steps taken awake (kernels.sleep; every one without it)
Advanced = namedtuple("Advanced", ["steps", "status", "rebuilds", "nl_ptr", "nl_j",
                                   "nl_hist", "nl_group", "nl_reach2",
                                   "awake"])  # fmt: skip
# pass 2's count of non-finite particles and of particles that moved past the
# rebuild limit, and the box [lo, hi] [m] of the displacements since the last
# neighbour build (scalars, not 3-tuples: numba's parallel array analysis
# misreads a tuple assigned in its loop as an array shape)
Finished = namedtuple("Finished", ["bad", "moved", "lo0", "lo1", "lo2", "hi0",
                                   "hi1", "hi2"])  # fmt: skip


@njit(**JIT_INLINE)
def gather_far_ends(i, force, torque, in_ptr, in_bond, load_j):
    """Force and torque on particle i from pass 1 plus the bonds whose far
    end it is (through the CSR in_ptr / in_bond, in bond order; the columns
    LOAD_FORCE, LOAD_TORQUE of load_j)."""
    F, T = LOAD_FORCE, LOAD_TORQUE
    f0, f1, f2 = force[i, 0], force[i, 1], force[i, 2]
    t0, t1, t2 = torque[i, 0], torque[i, 1], torque[i, 2]
    for q in range(in_ptr[i], in_ptr[i + 1]):
        b = np.uint64(in_bond[np.uint64(q)])  # unsigned: no negative-index fix-up
        f0 += np.float64(load_j[b, F])
        f1 += np.float64(load_j[b, F + 1])
        f2 += np.float64(load_j[b, F + 2])
        t0 += np.float64(load_j[b, T])
        t1 += np.float64(load_j[b, T + 1])
        t2 += np.float64(load_j[b, T + 2])
    return Load((f0, f1, f2), (t0, t1, t2))


@njit(**JIT_INLINE)
def integrate(i, f, t, mass, inertia, dt, drag, n, x, v, omega):
    """Semi-implicit (symplectic) Euler: v += F dt/m, x += v dt, w += T dt/I;
    a drag ``drag`` [N s/m] (a sliding wet contact's meltwater film) acts
    implicitly on the velocity tangential to the roof normal n (the roof is
    still): v_t <- v_t / (1 + drag dt / m), stable however stiff."""
    m, inert = mass[i], inertia[i]
    dt_m, dt_inert = dt / m, dt / inert  # one division each, not one a component
    for a in range(3):
        v[i, a] += f[a] * dt_m
        omega[i, a] += t[a] * dt_inert
    if drag > 0.0:
        vn = v[i, 0] * n[0] + v[i, 1] * n[1] + v[i, 2] * n[2]
        keep = 1.0 / (1.0 + drag * dt_m)
        for a in range(3):
            v[i, a] = vn * n[a] + keep * (v[i, a] - vn * n[a])
    for a in range(3):
        x[i, a] += v[i, a] * dt


@njit(**JIT, parallel=True)
def finish_pass(model, params, laws, state, work, limit2):
    """Pass 2: gather, roof, guards, ground, integrate; each particle reads
    only its own state and the bond slots, so it updates x, v, omega in
    place. Without guards their contact is skipped (the same arithmetic, bit
    for bit, as before guards existed). A particle asleep (kernels.sleep) is
    not stepped; an awake one then takes the sleep test, and falls asleep or
    marks its neighbours to wake.

    A particle counts as moved when its displacement since the last neighbour
    build, less ``state.shift`` (c), exceeds sqrt(limit2). Any c is valid: two
    particles' distance changes by at most |dx_i - c| + |dx_j - c|, so a pack
    sliding as one never counts.
    Returns :data:`Finished`: the counts and the box of the displacements,
    whose middle is the next step's c.
    """
    x = state.x
    v = state.v
    omega = state.omega
    x_ref = state.x_ref
    shift = state.shift
    roof_spring = state.roof_spring
    roof_stuck = state.roof_stuck
    roof_face = state.roof_face
    roof_state = state.roof_state
    ground_spring = state.ground_spring
    ground_dent = state.ground_dent
    radius = model.radius
    mass = model.mass
    inertia = model.inertia
    in_ptr = model.in_ptr
    in_bond = model.in_bond
    origin = model.roof_origin
    up = model.roof_up
    across = model.roof_across
    normal = model.roof_normal
    length = model.roof_length
    width = model.roof_width
    surf_mu_s = model.surf_mu_s
    surf_mu_k = model.surf_mu_k
    surf_mu_wet = model.surf_mu_wet
    surf_freeze = model.surf_freeze
    surf_wet_strength = model.surf_wet_strength
    surf_adhesion = model.surf_adhesion
    tri = model.roof_tri
    tri_face = model.roof_tri_face
    tri_normal = model.roof_tri_normal
    glo = model.tgrid_lo
    gshape = model.tgrid_shape
    gptr = model.tgrid_ptr
    gtri = model.tgrid_tri
    ginv = params.tgrid_inv_cell
    g_origin = model.guard_origin
    g_up = model.guard_up
    g_across = model.guard_across
    g_normal = model.guard_normal
    g_length = model.guard_length
    g_width = model.guard_width
    plate_guard = model.plate_guard
    plate_ptr = model.guard_plate_ptr
    guard_intact = state.guard_intact
    guard_force = work.guard_force
    guard_hit = work.guard_hit
    has_guards = g_origin.shape[0] > 0
    roof_k = params.roof_k
    roof_zeta = params.roof_zeta
    adhesion = laws.adhesion
    freeze_scale = laws.freeze_scale
    force = work.force
    torque = work.torque
    load_j = work.load_j
    dt = params.dt
    awake = state.awake
    quiet = state.quiet
    wake = work.wake
    nl_ptr = state.nl_ptr
    nl_j = state.nl_j
    intact = state.intact
    bond_ptr = model.bond_ptr
    bond_j = model.bond_j
    bond_i = model.bond_i
    skin = params.skin
    sleep_speed = params.sleep_speed
    sleep_force = params.sleep_force
    sleep_steps = np.int32(params.sleep_steps)
    sleeping = sleep_speed > 0.0
    weight_g = abs(params.gz)
    roof_law = RoofLaw(
        params.roof_k,
        params.roof_zeta,
        params.roof_kt_ratio,
        params.mu_static,
        params.mu_kinetic,
    )
    ground_law = GroundLaw(
        params.ground_k,
        params.ground_zeta,
        params.ground_mu,
        params.ground_yield,
        params.ground_max_dent,
    )
    bad = 0
    moved = 0
    c0 = shift[0]
    c1 = shift[1]
    c2 = shift[2]
    lo0 = lo1 = lo2 = math.inf
    hi0 = hi1 = hi2 = -math.inf
    n_chunks = chunk_count(x.shape[0], in_ptr[in_ptr.shape[0] - 1])
    for c in prange(n_chunks):  # equal work: its far-end bonds + 8 per particle
        # the contacts' views of the arrays read above (kernels.surfaces), made
        # here in the loop's body: a parallel loop takes arrays, not tuples
        # of them (numba's gufunc refuses a tuple of arrays as an argument)
        faces = Plates(origin, up, across, normal, length, width)
        mesh = Mesh(tri, tri_face, tri_normal, glo, gshape, ginv, gptr, gtri)
        surfaces = Surfaces(surf_mu_s, surf_mu_k, surf_mu_wet, surf_freeze,
                            surf_wet_strength, surf_adhesion)  # fmt: skip
        guards = Guards(Plates(g_origin, g_up, g_across, g_normal, g_length, g_width),
                        plate_guard, plate_ptr, guard_intact)  # fmt: skip
        lo, hi = chunk(c, n_chunks, in_ptr, in_ptr, 8)
        # two loops, so that without sleeping the loop is the one it was
        # before sleeping existed (a test in the loop slowed it: benchmarks/LOG.md)
        if sleeping:
            for ii in range(lo, hi):
                i = np.uint64(ii)  # unsigned: no negative-index fix-up
                if awake[i] != 0:  # asleep: it stands still
                    load = gather_far_ends(i, force, torque, in_ptr, in_bond, load_j)
                    touch = roof_contact(
                        i, load.force, x=x, v=v, radius=radius, mass=mass,
                        adhesion=adhesion, freeze_scale=freeze_scale, faces=faces,
                        mesh=mesh, surfaces=surfaces, law=roof_law, dt=dt,
                        roof_spring=roof_spring, roof_stuck=roof_stuck,
                        roof_face=roof_face, roof_state=roof_state,
                    )  # fmt: skip
                    f = touch.force
                    if has_guards:
                        f = guard_contact(
                            i, f, x=x, v=v, radius=radius, mass=mass, guards=guards,
                            k=roof_k, zeta=roof_zeta, guard_force_out=guard_force,
                            guard_hit=guard_hit,
                        )  # fmt: skip
                    f = ground_contact(
                        i, f, x=x, v=v, radius=radius, mass=mass, law=ground_law,
                        dt=dt, ground_spring=ground_spring, ground_dent=ground_dent,
                    )  # fmt: skip
                    integrate(i, f, load.torque, mass, inertia, dt, touch.drag,
                              touch.normal, x=x, v=v, omega=omega)  # fmt: skip
                    if quiet_now(v, omega, f, i, radius, mass[i] * weight_g,
                                 sleep_speed, sleep_force):  # fmt: skip
                        q = min(quiet[i] + 1, sleep_steps)
                        quiet[i] = q
                        if q >= sleep_steps:
                            awake[i] = 0
                            for a in range(3):
                                v[i, a] = 0.0
                                omega[i, a] = 0.0
                    else:
                        quiet[i] = 0
                        wake_neighbours(
                            i, x, radius, skin, bond_ptr, bond_j, bond_i, in_ptr,
                            in_bond, intact, nl_ptr, nl_j, wake,
                        )  # fmt: skip
                e0 = x[i, 0] - x_ref[i, 0]
                e1 = x[i, 1] - x_ref[i, 1]
                e2 = x[i, 2] - x_ref[i, 2]
                lo0, lo1, lo2 = min(lo0, e0), min(lo1, e1), min(lo2, e2)
                hi0, hi1, hi2 = max(hi0, e0), max(hi1, e1), max(hi2, e2)
                d2 = (e0 - c0) ** 2 + (e1 - c1) ** 2 + (e2 - c2) ** 2
                vs = v[i, 0] + v[i, 1] + v[i, 2]
                if not (math.isfinite(d2) and math.isfinite(vs)):
                    bad += 1
                elif d2 > limit2:
                    moved += 1
        else:
            for ii in range(lo, hi):
                i = np.uint64(ii)  # unsigned: no negative-index fix-up
                load = gather_far_ends(i, force, torque, in_ptr, in_bond, load_j)
                touch = roof_contact(
                    i, load.force, x=x, v=v, radius=radius, mass=mass,
                    adhesion=adhesion, freeze_scale=freeze_scale, faces=faces,
                    mesh=mesh, surfaces=surfaces, law=roof_law, dt=dt,
                    roof_spring=roof_spring, roof_stuck=roof_stuck,
                    roof_face=roof_face, roof_state=roof_state,
                )  # fmt: skip
                f = touch.force
                if has_guards:
                    f = guard_contact(
                        i, f, x=x, v=v, radius=radius, mass=mass, guards=guards,
                        k=roof_k, zeta=roof_zeta, guard_force_out=guard_force,
                        guard_hit=guard_hit,
                    )  # fmt: skip
                f = ground_contact(
                    i, f, x=x, v=v, radius=radius, mass=mass, law=ground_law,
                    dt=dt, ground_spring=ground_spring, ground_dent=ground_dent,
                )  # fmt: skip
                integrate(i, f, load.torque, mass, inertia, dt, touch.drag,
                          touch.normal, x=x, v=v, omega=omega)  # fmt: skip
                e0 = x[i, 0] - x_ref[i, 0]
                e1 = x[i, 1] - x_ref[i, 1]
                e2 = x[i, 2] - x_ref[i, 2]
                lo0, lo1, lo2 = min(lo0, e0), min(lo1, e1), min(lo2, e2)
                hi0, hi1, hi2 = max(hi0, e0), max(hi1, e1), max(hi2, e2)
                d2 = (e0 - c0) ** 2 + (e1 - c1) ** 2 + (e2 - c2) ** 2
                vs = v[i, 0] + v[i, 1] + v[i, 2]
                if not (math.isfinite(d2) and math.isfinite(vs)):
                    bad += 1
                elif d2 > limit2:
                    moved += 1
    return Finished(bad, moved, lo0, lo1, lo2, hi0, hi1, hi2)


@njit(**JIT)
def guard_loads(model, state, work, step):
    """The force of the snow on each guard: minus the sum of its pushes on the
    particles of this step (serial, in particle order: the same sums for any
    thread count). Keeps each guard's peak |F|; a holding guard whose |F|
    passes its capacity fails (it stops acting from the next step),
    ``work.guard_broke`` gets ``step``, the step of this call it failed in,
    and the particles it held are marked to wake (kernels.sleep)."""
    load = state.guard_load
    peak = state.guard_peak
    intact = state.guard_intact
    capacity = model.guard_capacity
    hit = work.guard_hit
    push = work.guard_force
    broke = work.guard_broke
    wake = work.wake
    load[:] = 0.0
    for i in range(hit.shape[0]):
        g = hit[i]
        if g >= 0:
            for a in range(3):
                load[g, a] -= push[i, a]
    for g in range(load.shape[0]):
        mag = math.sqrt(load[g, 0] ** 2 + load[g, 1] ** 2 + load[g, 2] ** 2)
        peak[g] = max(peak[g], mag)
        if intact[g] and mag > capacity[g]:
            intact[g] = False
            broke[g] = step
            for i in range(hit.shape[0]):
                if hit[i] == g:
                    wake[i] = 1


@njit(**JIT_INLINE)
def rebuild_limit2(skin):
    """finish_pass's threshold [m^2]: rebuild once a displacement (less the
    shift) passes half the skin, as two particles can then have closed it."""
    return 0.25 * skin * skin


@njit(**JIT)
def farthest_shifted(x, x_ref, shift):
    """max |x_i - x_ref_i - shift| [m] over the particles (serial, O(N))."""
    far2 = 0.0
    for i in range(x.shape[0]):
        d2 = 0.0
        for a in range(3):
            d2 += (x[i, a] - x_ref[i, a] - shift[a]) ** 2
        far2 = max(far2, d2)
    return math.sqrt(far2)


@njit(**JIT_INLINE)
def box_reach(lo0, lo1, lo2, hi0, hi1, hi2, c0, c1, c2):
    """The farthest a point of the box [lo, hi] lies from c [m]."""
    r2 = (max(c0 - lo0, hi0 - c0) ** 2 + max(c1 - lo1, hi1 - c1) ** 2
          + max(c2 - lo2, hi2 - c2) ** 2)  # fmt: skip
    return math.sqrt(r2)


@njit(**JIT)
def verlet_reference(model, state, work):
    """Pass 1's test of the Verlet rows for the lists as they are now (a call
    may start from lists put back by a resume): each row's clearance, and
    twice the farthest displacement since the build from the shift."""
    verlet_clearance(state.x_ref, model.radius, state.nl_ptr, state.nl_j,
                     state.nl_hist, work.verlet_clear)  # fmt: skip
    work.verlet_slack[0] = 2.0 * farthest_shifted(state.x, state.x_ref, state.shift)


@njit(**JIT)
def advance(n_steps, model, params, laws, state, work):
    """Run up to ``n_steps`` steps, rebuilding the Verlet lists when needed.

    Stops early when a particle goes non-finite. Returns :data:`Advanced`.
    Pass 1 skips a Verlet row none of whose pairs can touch: each row's
    clearance at the build (``work.verlet_clear``) against twice the farthest
    any displacement since the build lies from the shift
    (``work.verlet_slack``), kept here (kernels.pairs).
    """
    limit2 = rebuild_limit2(params.skin)
    rebuilds = 0
    sleeping = params.sleep_speed > 0.0
    # awake for the coming step: kernels.sleep's marks are applied at the end
    # of each step, so none waits outside the State between calls
    awake_now = count_awake(state) if sleeping else state.x.shape[0]
    n_awake = 0
    has_guards = model.guard_capacity.shape[0] > 0
    verlet_reference(model, state, work)
    for s in range(n_steps):
        n_awake += awake_now
        pair_pass(model, params, laws, state, work)
        done = finish_pass(model, params, laws, state, work, limit2)
        if has_guards:
            guard_loads(model, state, work, s + 1)
        if sleeping:
            awake_now = apply_wakes(state, work)
        if done.bad > 0:
            return Advanced(s + 1, STATUS_NONFINITE, rebuilds, state.nl_ptr,
                            state.nl_j, state.nl_hist, state.nl_group,
                            state.nl_reach2, n_awake)  # fmt: skip
        # the middle of the displacements' box: the smallest max |dx - c|
        c0 = 0.5 * (done.lo0 + done.hi0)
        c1 = 0.5 * (done.lo1 + done.hi1)
        c2 = 0.5 * (done.lo2 + done.hi2)
        stale = done.moved > 0
        if state.nl_reach2.shape[0] > 0:  # by groups that move together
            stale, c0, c1, c2 = groups_moved(state.x, state.x_ref, state.shift,
                                             state.nl_group, state.nl_reach2,
                                             params.skin)  # fmt: skip
        if stale:
            rebuild(model, params, state)
            rebuilds += 1
            verlet_reference(model, state, work)  # slack 0: x_ref = x, shift 0
        else:
            state.shift[0] = c0
            state.shift[1] = c1
            state.shift[2] = c2
            # every displacement lies in the box, so within this of the shift
            work.verlet_slack[0] = 2.0 * box_reach(done.lo0, done.lo1, done.lo2,
                                                   done.hi0, done.hi1, done.hi2,
                                                   c0, c1, c2)  # fmt: skip
    return Advanced(n_steps, STATUS_OK, rebuilds, state.nl_ptr, state.nl_j,
                    state.nl_hist, state.nl_group, state.nl_reach2,
                    n_awake)  # fmt: skip


@njit(**JIT)
def rebuild_now(model, params, state):
    """One rebuild, whatever the test says: :data:`Advanced` of no steps."""
    rebuild(model, params, state)
    return Advanced(0, STATUS_OK, 1, state.nl_ptr, state.nl_j, state.nl_hist,
                    state.nl_group, state.nl_reach2, 0)  # fmt: skip
