"""Neighbour search: a hashed uniform cell grid and Verlet lists with a skin.

Cells have edge ``2 r_max + skin``; cell coordinates are hashed into a table
of a power of two >= 2 N buckets, so memory stays O(N) however far particles
fly. Each particle's packed cell key is kept, and a cell takes from its bucket
only its own particles: a bucket two nearby cells share is not read twice, and
particles of far cells that hash to the same bucket are skipped. A pair is
tested once, by its lower particle, and written to both rows. Lists hold
only pairs never bonded (a bonded pair, intact or broken, interacts through
its bond's slot), are full (each pair appears in both rows) and sorted by
neighbour index, so every row is written by one thread and the result is the
same for any thread count.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE
from snowslide.kernels.groups import build_groups

_BITS = 21  # per axis in a packed cell key
# neighbours a row keeps from its counting scan (48 B a particle while the
# lists are built); a longer row (rare in bonded snow: its rows hold only the
# pairs never bonded) is scanned a second time
ROW_SCRATCH = 12
_OFF, _LOW = 1 << (_BITS - 1), (1 << _BITS) - 1
# [-] a row's clearance is taken this much smaller, of its pair's reach plus
# the coordinates' size: far more than the rounding of the distances it bounds
# (~1e-16 of them), far less than any skin (kernels.pairs, verlet_clearance)
CLEAR_MARGIN = 1.0e-9


@njit(**JIT_INLINE)
def _hash(cx, cy, cz, mask):
    h = (cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791)
    return h & mask


@njit(**JIT_INLINE)
def _cell_key(cx, cy, cz):
    """A cell's coordinates packed in one int64, 21 bits each. Cells 2^21 apart
    share a key; the distance test tells them apart, and no two of a cell's
    27 neighbours do."""
    return (
        (((cx + _OFF) & _LOW) << (2 * _BITS))
        | (((cy + _OFF) & _LOW) << _BITS)
        | ((cz + _OFF) & _LOW)
    )


@njit(**JIT_INLINE)
def _cell_of(x, i, cell):
    return (
        int(math.floor(x[i, 0] / cell)),
        int(math.floor(x[i, 1] / cell)),
        int(math.floor(x[i, 2] / cell)),
    )


@njit(**JIT)
def bin_particles(x, cell, mask):
    """Counting sort of particles into hash buckets.

    Returns (start, order, key): particles of bucket b are
    order[start[b]:start[b+1]]; key[i] is particle i's packed cell.
    """
    n = x.shape[0]
    nb = mask + 1
    # int32 counts and buckets (n < 2**31): a rebuild's scratch is the peak of
    # a run's memory, and these are its largest (~2 n entries each)
    count = np.zeros(nb + 1, dtype=np.int32)
    bucket = np.empty(n, dtype=np.int32)
    key = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx, cy, cz = _cell_of(x, i, cell)
        bucket[i] = _hash(cx, cy, cz, mask)
        key[i] = _cell_key(cx, cy, cz)
        count[bucket[i] + 1] += 1
    for b in range(nb):
        count[b + 1] += count[b]
    fill = count[:-1].copy()
    order = np.empty(n, dtype=np.int32)
    for i in range(n):
        order[fill[bucket[i]]] = i
        fill[bucket[i]] += 1
    return count, order, key


@njit(**JIT)
def _sort_small(a, n):
    for p in range(1, n):
        v = a[p]
        q = p - 1
        while q >= 0 and a[q] > v:
            a[q + 1] = a[q]
            q -= 1
        a[q + 1] = v


@njit(**JIT_INLINE)
def _find(sorted_keys, lo, hi, key):
    """Index of ``key`` in sorted_keys[lo:hi], or -1."""
    end = hi
    while lo < hi:
        mid = (lo + hi) // 2
        if sorted_keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    if lo < end and sorted_keys[lo] == key:
        return lo
    return -1


@njit(**JIT_INLINE)
def _bonded_above(i, j, bond_ptr, bond_j):
    """Whether a bond (intact or broken) joins i and j > i: bonds are sorted
    by (i, j), so it is in i's row; read in turn, as its few entries are
    found sooner so than by halving."""
    for q in range(bond_ptr[i], bond_ptr[i + 1]):
        b = bond_j[q]
        if b >= j:
            return b == j
    return False


@njit(**JIT)
def _scan_row(x, radius, skin, i, cell, mask, start, order, key, bond_ptr, bond_j, row):
    """Unbonded neighbours j > i of i within r_i + r_j + skin, written to
    ``row``; returns their count. Each of the 27 cells around i takes from its
    bucket only its own particles, so a bucket two cells share is not read
    twice. The test is symmetric (the same d2 and reach either way), so the
    pairs found once make the full rows."""
    i = np.int64(i)  # a prange index may be unsigned
    cx, cy, cz = _cell_of(x, i, cell)
    c = 0
    for dx in range(-1, 2):
        for dy in range(-1, 2):
            for dz in range(-1, 2):
                b = _hash(cx + dx, cy + dy, cz + dz, mask)
                lo, hi = start[b], start[b + 1]
                if lo == hi:
                    continue
                k = _cell_key(cx + dx, cy + dy, cz + dz)
                # a bucket lists its particles in index order (bin_particles):
                # read from its end, it holds j > i until the first j <= i
                for p in range(hi - 1, lo - 1, -1):
                    j = order[p]
                    if j <= i:
                        break
                    if key[j] != k:
                        continue
                    reach = radius[i] + radius[j] + skin
                    d2 = 0.0
                    for a in range(3):
                        t = x[j, a] - x[i, a]
                        d2 += t * t
                    if d2 < reach * reach and not _bonded_above(i, j, bond_ptr, bond_j):
                        if c < row.shape[0]:
                            row[c] = j
                        c += 1
    return c


@njit(**JIT, parallel=True)
def build_neighbours(x, radius, skin, bond_ptr, bond_j, old_ptr, old_j, old_hist):
    """Verlet lists of the unbonded pairs within r_i + r_j + skin, with history.

    x, radius        : (N, 3), (N,) float64 [m]
    skin             : float [m]
    bond_ptr, bond_j : the bonds, sorted by (i, j): i's are bond_ptr[i]:[i + 1].
                       A bonded pair, intact or broken, interacts through its
                       bond's slot (kernels.forces) and is left out here.
    old_ptr/j/hist   : the previous lists; tangential springs of pairs that
                       persist are carried over, new pairs start at zero
    Returns (ptr, nbr, hist): CSR rows sorted by neighbour; hist[p] is (3,) the
    pair's tangential spring.

    Each pair is found once, by its lower particle (half the distance tests
    of a scan of both rows), and written to both rows: row i holds the k < i
    that found i, in the order of k, then its own finds, sorted.
    """
    n = x.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, radius[i])
    cell = 2.0 * rmax + skin
    nb = 1
    while nb < 2 * n:
        nb *= 2
    mask = nb - 1
    start, order, key = bin_particles(x, cell, mask)
    half = np.zeros(n + 1, dtype=np.int64)
    # one scan: a row's first ROW_SCRATCH finds are kept as it is counted
    scratch = np.empty((n, ROW_SCRATCH), dtype=np.int32)
    for i in prange(n):
        half[i + 1] = _scan_row(
            x, radius, skin, i, cell, mask, start, order, key, bond_ptr, bond_j,
            scratch[i],
        )  # fmt: skip
    counts = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        counts[i + 1] = half[i + 1]
        half[i + 1] += half[i]
    upper = np.empty(half[n], dtype=np.int32)
    for i in prange(n):
        lo, hi = half[i], half[i + 1]
        row = upper[lo:hi]
        if hi - lo <= ROW_SCRATCH:
            for p in range(hi - lo):
                row[p] = scratch[i, p]
        else:  # a longer row is scanned again, into its place
            _scan_row(
                x, radius, skin, i, cell, mask, start, order, key, bond_ptr, bond_j,
                row,
            )  # fmt: skip
        _sort_small(row, hi - lo)
    for p in range(half[n]):  # each pair in its upper particle's row too
        counts[upper[p] + 1] += 1
    for i in range(n):
        counts[i + 1] += counts[i]
    total = counts[n]
    nbr = np.empty(total, dtype=np.int32)
    fill = counts[:-1].copy()
    for k in range(n):  # in the order of k: each row's lower part sorted
        for p in range(half[k], half[k + 1]):
            j = upper[p]
            nbr[fill[j]] = k
            fill[j] += 1
    hist = np.zeros((total, 3), dtype=np.float64)
    for i in prange(n):
        lo = fill[i]  # after the row's lower part: its own finds, all > i
        for p in range(half[i], half[i + 1]):
            nbr[lo + p - half[i]] = upper[p]
        for p in range(counts[i], counts[i + 1]):
            q = _find(old_j, old_ptr[i], old_ptr[i + 1], nbr[p])
            if q >= 0:
                for a in range(3):
                    hist[p, a] = old_hist[q, a]
    return counts, nbr, hist


@njit(**JIT_INLINE)
def holds_spring(nl_hist, p):
    """Whether Verlet pair p holds a tangential spring (it touches, or has
    touched and not yet parted): pass 1's contacts and the row test below
    must read this alike."""
    return nl_hist[p, 0] != 0.0 or nl_hist[p, 1] != 0.0 or nl_hist[p, 2] != 0.0


@njit(**JIT, parallel=True)
def verlet_clearance(x_ref, radius, nl_ptr, nl_j, nl_hist, clear):
    """``clear[i]``: the smallest gap d - r_i - r_j of particle i's Verlet row
    at the last build (positions ``x_ref``), less CLEAR_MARGIN of its reach
    and coordinates; +inf for an empty row, -inf for a row holding a spring
    (a pair that touches, or has touched since the build). Pass 1 skips a row
    while no two displacements since the build can have closed its clearance
    (kernels.pairs)."""
    for ii in prange(nl_ptr.shape[0] - 1):
        i = np.uint64(ii)
        size = max(abs(x_ref[i, 0]), abs(x_ref[i, 1]), abs(x_ref[i, 2]))
        g = math.inf
        for q in range(nl_ptr[i], nl_ptr[i + 1]):
            p = np.uint64(q)
            if holds_spring(nl_hist, p):
                g = -math.inf
                break
            j = np.uint64(nl_j[p])
            d2 = 0.0
            for a in range(3):
                t = x_ref[j, a] - x_ref[i, a]
                d2 += t * t
            reach = radius[i] + radius[j]
            g = min(g, math.sqrt(d2) - reach - CLEAR_MARGIN * (reach + size))
        clear[i] = g


@njit(**JIT)
def rebuild(model, params, state):
    """New Verlet lists for the state's positions (tangential springs of pairs
    that persist carried over), the fragments of the rebuild test
    (kernels.groups); the displacement reference reset."""
    ptr, nbr, hist = build_neighbours(
        state.x,
        model.radius,
        params.skin,
        model.bond_ptr,
        model.bond_j,
        state.nl_ptr,
        state.nl_j,
        state.nl_hist,
    )
    state.nl_ptr = ptr
    state.nl_j = nbr
    state.nl_hist = hist
    group, reach2 = build_groups(
        state.x, state.v, model.radius, params.skin, params.dt, model.bond_ptr,
        model.bond_j, state.intact, ptr, nbr,
    )  # fmt: skip
    state.nl_group = group
    state.nl_reach2 = reach2
    state.x_ref[:] = state.x
    state.shift[:] = 0.0
