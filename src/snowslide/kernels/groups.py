"""The rebuild test by groups that move together: a block far from other snow
may move far between Verlet builds.

The Verlet lists (kernels.grid) hold every unbonded pair within
r_i + r_j + skin at the last build; a pair left out had a clearance
d0 - r_i - r_j > skin then. Its gap has closed at most by |dx_i - dx_j|, the
difference of the two displacements since the build, so the lists stay
complete while every such difference is below the pair's clearance.

The global test of kernels.step bounds that difference by one shared shift c:
|dx_i - dx_j| <= |dx_i - c| + |dx_j - c| <= skin. A block falling past snow
at rest trips it every few steps, though it is far from everything. Here the
particles are split, at each build, into groups that move together (joined
by intact bonds, or touching at nearly the same velocity: any split is valid,
the motion only makes it useful), and:

- a pair of one group: |dx_i - dx_j| <= the diagonal of the group's box of
  displacements, which must stay <= skin (a block that translates or spins a
  little has a small box however far it goes);
- a pair of groups f and g: clearance >= G_f and >= G_g, where G_f is the
  larger of skin and the distance from f's box of centres at the build to
  any other group's, less 2 r_max. With |dx_i - c| <= G_f / 2 for every
  particle of every group f, |dx_i - dx_j| <= (G_f + G_g) / 2 <=
  max(G_f, G_g) <= clearance.

A group near others has G = skin and the global test; a block in free fall
may move G / 2 before the next build (G is capped at REACH_CAP skins, which
bounds the search for it). Only fast groups are given a G > skin: the others
would not use it before the next build, and their search would cost more
than it saves where a pack has shattered into many pieces. Rebuilding later
never changes a result: the lists are complete either way, sorted, and carry
each pair's spring.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from snowslide._jitcache import JIT, JIT_INLINE

REACH_CAP = 8.0  # [skins] the largest clearance G a group is given
FAST_STEPS = 32  # a group is fast when it would cover half the skin in these steps
MAX_FAST = 64  # the fastest groups given a G of their own


@njit(**JIT)
def _root(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]  # path halving
        a = parent[a]
    return a


@njit(**JIT)
def motion_labels(v, bond_ptr, bond_j, intact, nl_ptr, nl_j, together):
    """(labels (N,) int32, count): the groups of particles that move together,
    numbered by their lowest particle: joined by an intact bond, or a pair of
    the Verlet lists whose relative speed is at most ``together`` [m/s] (a
    block and the crumbs falling with it)."""
    n = v.shape[0]
    parent = np.arange(n)
    limit = together * together
    for i in range(n):
        for b in range(bond_ptr[i], bond_ptr[i + 1]):
            if intact[b]:
                _join(parent, i, bond_j[b])
        for p in range(nl_ptr[i], nl_ptr[i + 1]):
            j = nl_j[p]
            if j > i:
                w2 = 0.0
                for a in range(3):
                    w2 += (v[j, a] - v[i, a]) ** 2
                if w2 <= limit:
                    _join(parent, i, j)
    labels = np.empty(n, dtype=np.int32)
    count = 0
    for i in range(n):
        r = _root(parent, i)
        if r == i:
            labels[i] = count
            count += 1
        else:
            labels[i] = labels[r]  # r < i: labelled already
    return labels, count


@njit(**JIT)
def _join(parent, a, b):
    ra, rb = _root(parent, a), _root(parent, b)
    if ra != rb:
        parent[max(ra, rb)] = min(ra, rb)


@njit(**JIT)
def group_reach(x, v, radius, skin, dt, labels, count):
    """(count,) float64: (G_f / 2)^2 of each group, the bound on |dx - c|^2 of
    its particles (module docstring), or an empty array when no group is fast.

    Only a fast group (one whose fastest particle covers half the skin in
    FAST_STEPS steps; the MAX_FAST fastest of them) gets G_f from the boxes
    of centres ``x``: it is compared with every box not apart from it along x
    by more than its cap. The rest keep G = skin, always valid, and cost
    nothing: the search is O(MAX_FAST F) however the pack has shattered."""
    lo = np.full((count, 3), np.inf)
    hi = np.full((count, 3), -np.inf)
    speed2 = np.zeros(count)
    rmax = 0.0
    for i in range(x.shape[0]):
        g = labels[i]
        rmax = max(rmax, radius[i])
        speed2[g] = max(speed2[g], v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
        for a in range(3):
            lo[g, a] = min(lo[g, a], x[i, a])
            hi[g, a] = max(hi[g, a], x[i, a])
    fast = (0.5 * skin / (FAST_STEPS * dt)) ** 2
    cap = REACH_CAP * skin
    span = 2.0 * rmax + cap  # boxes further apart give G_f = cap
    reach2 = np.full(count, 0.25 * skin * skin)
    order = np.argsort(lo[:, 0])
    sorted_lo = lo[order, 0]
    by_speed = np.argsort(-speed2, kind="mergesort")  # ties by index
    if speed2[by_speed[0]] <= fast:
        return np.zeros(0)
    for p in range(min(count, MAX_FAST)):
        f = by_speed[p]
        if speed2[f] <= fast:
            break
        gap = np.inf  # to the nearest other box within reach
        end = np.searchsorted(sorted_lo, hi[f, 0] + span, side="right")
        for q in range(end):  # boxes that start further along x are apart enough
            g = order[q]
            if g == f or hi[g, 0] < lo[f, 0] - span:
                continue
            d2 = 0.0
            for a in range(3):
                t = max(lo[g, a] - hi[f, a], lo[f, a] - hi[g, a], 0.0)
                d2 += t * t
            gap = min(gap, math.sqrt(d2))
        clear = max(skin, min(cap, gap - 2.0 * rmax))
        reach2[f] = 0.25 * clear * clear
    return reach2


@njit(**JIT)
def build_groups(x, v, radius, skin, dt, bond_ptr, bond_j, intact, nl_ptr, nl_j):
    """(nl_group (N,) int32, nl_reach2 (F,) float64) for the lists ``nl_ptr``,
    ``nl_j`` built at ``x``, with velocities ``v``; both empty when one group
    holds every particle or no group is fast (the global test is then the
    whole test)."""
    speed = 0.5 * skin / (FAST_STEPS * dt)  # half the skin in FAST_STEPS steps
    labels, count = motion_labels(v, bond_ptr, bond_j, intact, nl_ptr, nl_j, speed)
    if count > 1:
        reach2 = group_reach(x, v, radius, skin, dt, labels, count)
        if reach2.shape[0] > 0:
            return labels, reach2
    return np.zeros(0, dtype=np.int32), np.zeros(0)


@njit(**JIT)
def groups_moved(x, x_ref, shift, group, reach2, skin):
    """The groups' test (module docstring): (stale, c0, c1, c2). Stale: a
    particle of group f with |dx - shift|^2 > reach2[f], or a group whose box
    of displacements has a diagonal > skin. c: the next step's shift, the
    middle of the box of the displacements of the groups at G = skin (a block
    far from everything must not drag the reference of the snow at rest), or
    of all of them when every group is far. Serial, O(N), in runs of one
    group (a group's particles mostly follow one another): a run's box is
    kept in registers and merged into its group's when the run ends, so
    consecutive particles do not wait on each other's stores (the boxes are
    minima and maxima, the same in any order)."""
    count = reach2.shape[0]
    lo = np.full((count, 3), np.inf)
    hi = np.full((count, 3), -np.inf)
    stale = False
    s0, s1, s2 = shift[0], shift[1], shift[2]
    run = -1  # the group of the run so far, its box and reach2
    lo0 = lo1 = lo2 = math.inf
    hi0 = hi1 = hi2 = -math.inf
    limit = 0.0
    for i in range(x.shape[0]):
        g = group[i]
        if g != run:
            if run >= 0:
                _merge(lo, hi, run, (lo0, lo1, lo2), (hi0, hi1, hi2))
            run = g
            lo0 = lo1 = lo2 = math.inf
            hi0 = hi1 = hi2 = -math.inf
            limit = reach2[g]
        e0 = x[i, 0] - x_ref[i, 0]
        e1 = x[i, 1] - x_ref[i, 1]
        e2 = x[i, 2] - x_ref[i, 2]
        lo0, lo1, lo2 = min(lo0, e0), min(lo1, e1), min(lo2, e2)
        hi0, hi1, hi2 = max(hi0, e0), max(hi1, e1), max(hi2, e2)
        far2 = (e0 - s0) ** 2 + (e1 - s1) ** 2 + (e2 - s2) ** 2
        stale = stale or far2 > limit
    if run >= 0:
        _merge(lo, hi, run, (lo0, lo1, lo2), (hi0, hi1, hi2))
    tight = 0.25 * skin * skin
    near_lo = np.full(3, np.inf)
    near_hi = np.full(3, -np.inf)
    all_lo = np.full(3, np.inf)
    all_hi = np.full(3, -np.inf)
    for g in range(count):
        d2 = 0.0
        for a in range(3):
            d2 += (hi[g, a] - lo[g, a]) ** 2
            all_lo[a] = min(all_lo[a], lo[g, a])
            all_hi[a] = max(all_hi[a], hi[g, a])
            if reach2[g] <= tight:
                near_lo[a] = min(near_lo[a], lo[g, a])
                near_hi[a] = max(near_hi[a], hi[g, a])
        stale = stale or d2 > skin * skin
    if near_lo[0] > near_hi[0]:  # every group is far from the others
        near_lo, near_hi = all_lo, all_hi
    return (stale, 0.5 * (near_lo[0] + near_hi[0]), 0.5 * (near_lo[1] + near_hi[1]),
            0.5 * (near_lo[2] + near_hi[2]))  # fmt: skip


@njit(**JIT_INLINE)
def _merge(lo, hi, g, run_lo, run_hi):
    """Group g's box of displacements, widened to a run's (3-tuples)."""
    for a in range(3):
        lo[g, a] = min(lo[g, a], run_lo[a])
        hi[g, a] = max(hi[g, a], run_hi[a])
