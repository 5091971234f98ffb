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
    k = chunk_count(n)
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
