"""The passes' equal-work chunks tile the particles and share the work."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from snowslide.kernels.chunks import chunk, chunk_count


@settings(max_examples=60, deadline=None)
@given(
    counts_a=st.lists(st.integers(0, 12), min_size=1, max_size=400),
    extra=st.integers(0, 5),
    w=st.integers(1, 8),
)
def test_chunks_tile_the_particles_with_equal_work(counts_a, extra, w):
    n = len(counts_a)
    a = np.concatenate([[0], np.cumsum(counts_a)]).astype(np.int64)
    b = np.concatenate([[0], np.cumsum(np.full(n, extra))]).astype(np.int64)
    k = chunk_count(n, int(a[n]))
    bounds = [chunk(c, k, a, b, w) for c in range(k)]
    # consecutive, disjoint, covering [0, n)
    assert bounds[0][0] == 0 and bounds[-1][1] == n
    for (lo, hi), (lo2, _) in zip(bounds, bounds[1:], strict=False):
        assert lo <= hi == lo2
    # each chunk's work is its share, give or take one particle's
    work = a + b + w * np.arange(n + 1)
    share = work[n] / k
    biggest = max(counts_a) + extra + w
    for lo, hi in bounds:
        assert work[hi] - work[lo] <= share + biggest + 1


def test_small_packs_take_fewer_chunks_and_large_ones_n_chunks():
    """A chunk of a small pack holds CHUNK_WORK bonds and particles at least
    (its bond tile then pays for itself); from 256 such chunks up, N_CHUNKS;
    never more chunks than particles, never none; from DEAL up a multiple of
    DEAL, so 2, 4 or 8 threads take equal runs; the threads play no part."""
    from snowslide.kernels.chunks import CHUNK_WORK, DEAL, N_CHUNKS

    assert (1_500 + 7_439) // CHUNK_WORK == 23  # the Table II scene: 23 ...
    assert chunk_count(1_500, 7_439) == 16  # ... taken down to 16
    assert chunk_count(700, 2_700) == 8  # 8 exactly stays
    assert chunk_count(600, 2_300) == 7  # fewer than DEAL stay as they are
    for n in range(1, 3_000, 37):  # every count from DEAL up deals evenly
        k = chunk_count(n, 5 * n)
        assert k % DEAL == 0 if k >= DEAL else 1 <= k < DEAL
    assert chunk_count(48_000, 266_328) == N_CHUNKS
    assert chunk_count(5, 0) == 1  # a handful of grains: one chunk
    assert chunk_count(200_000, 0) == N_CHUNKS  # grains without bonds
    assert chunk_count(3, 10_000) == 3  # never more chunks than particles
