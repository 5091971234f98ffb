"""kernels.groups.groups_moved, the rebuild test by groups, against a plain
NumPy statement of the same test (kernels/groups.py's docstring): the same
verdict and the same shift, bit for bit, whatever the order of the groups'
particles (the kernel keeps each run of one group's particles in registers)."""

import numpy as np
import pytest

from snowslide.kernels.groups import groups_moved

SKIN = 0.024  # [m] 0.8 r at r = 3 cm, the default skin


def reference(x, x_ref, shift, group, reach2, skin):
    """The test as the docstring states it, one group at a time."""
    e = x - x_ref
    far2 = ((e - shift) ** 2).sum(axis=1)
    stale = bool((far2 > reach2[group]).any())
    count = reach2.shape[0]
    lo = np.full((count, 3), np.inf)
    hi = np.full((count, 3), -np.inf)
    for g in range(count):
        mine = e[group == g]
        if len(mine):
            lo[g], hi[g] = mine.min(axis=0), mine.max(axis=0)
    diag2 = ((hi - lo) ** 2).sum(axis=1)
    stale = stale or bool((diag2 > skin * skin).any())
    near = reach2 <= 0.25 * skin * skin
    pick = near if near.any() else np.ones(count, dtype=bool)
    c = 0.5 * (lo[pick].min(axis=0) + hi[pick].max(axis=0))
    return (stale, *c)


def scene(rng, n, count, order, spread):
    """n displaced particles in ``count`` groups; ``order``: 'runs' (each
    group's particles together, as a pack's fragments mostly are), or
    'mixed' (every particle's group drawn at random)."""
    x_ref = rng.uniform(-1.0, 1.0, (n, 3))
    group = rng.integers(0, count, n).astype(np.int32)
    group[:count] = np.arange(count)  # no group empty (as motion_labels makes them)
    if order == "runs":
        group = np.sort(group)
    motion = rng.normal(0.0, 0.002, (count, 3))  # each group's own drift [m]
    x = x_ref + motion[group] + rng.normal(0.0, spread, (n, 3))
    shift = rng.normal(0.0, 0.002, 3)
    reach2 = np.full(count, 0.25 * SKIN * SKIN)
    reach2[: count // 2] = rng.uniform(1.0, 16.0, count // 2) * 0.25 * SKIN**2
    return x, x_ref, shift, group, reach2


@pytest.mark.parametrize("order", ["runs", "mixed"])
def test_groups_moved_matches_the_stated_test(order):
    rng = np.random.default_rng(7)
    verdicts = {}
    # the particles' spread about their group's drift [m]: from far inside the
    # half skin (0.012 m) to past it, so both verdicts occur
    for spread in (1e-4, 1e-3, 3e-3, 2e-2):
        for trial in range(20):
            args = scene(rng, 500, 1 + trial % 9, order, spread)
            got = groups_moved(*args, SKIN)
            want = reference(*args, SKIN)
            assert got[0] == want[0], (spread, trial)
            # minima and maxima are exact, so the shift is the same bits
            assert got[1:] == want[1:], (spread, trial)
            verdicts.setdefault(spread, set()).add(got[0])
    assert False in verdicts[1e-4] and True in verdicts[2e-2]
