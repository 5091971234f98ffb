"""Neighbour search: the cell grid against brute force, and the Verlet skin as
a pure speed knob (it must never change a trajectory)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import lattice_block, make_engine
from snowslide.config import Scenario
from snowslide.kernels.grid import build_neighbours

R = 0.03


def brute_rows(x, radius, skin, bonded):
    """Full rows of the never-bonded pairs within r_i + r_j + skin, O(N^2)."""
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    near = d < radius[:, None] + radius[None, :] + skin
    np.fill_diagonal(near, False)
    for i, j in bonded:
        near[i, j] = near[j, i] = False
    return [np.flatnonzero(row) for row in near]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_grid_rows_equal_brute_force(seed):
    """A dense cloud, a sparse one and far-flung particles (their cells hash
    into buckets shared with near cells), radii from 0.5 r to r, some bonds."""
    rng = np.random.default_rng(seed)
    x = np.concatenate(
        [
            rng.uniform(0.0, 0.3, (150, 3)),
            rng.uniform(-2.0, 2.0, (100, 3)),
            rng.uniform(-1e4, 1e4, (20, 3)),
            [[1e4 + 0.01, 0.0, 0.0], [1e4 + 0.05, 0.0, 0.0]],  # a far pair
        ]
    )
    n = len(x)
    radius = rng.uniform(0.5 * R, R, n)
    skin = 0.3 * R
    pairs = {(int(i), int(j)) for i, j in rng.integers(0, 150, (60, 2)) if i < j}
    bonds = sorted(pairs)
    bond_i = np.array([b[0] for b in bonds], dtype=np.int64)
    bond_j = np.array([b[1] for b in bonds], dtype=np.int32)
    bond_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(bond_i, minlength=n), out=bond_ptr[1:])
    ptr, nbr, hist = build_neighbours(
        x,
        radius,
        skin,
        bond_ptr,
        bond_j,
        np.zeros(n + 1, dtype=np.int64),
        np.zeros(0, dtype=np.int32),
        np.zeros((0, 3)),
    )
    expected = brute_rows(x, radius, skin, bonds)
    assert sum(len(r) for r in expected) > 100  # the test sees many pairs
    assert len(expected[-1]) == 1  # and the far pair
    for i in range(n):
        np.testing.assert_array_equal(nbr[ptr[i] : ptr[i + 1]], expected[i])
    assert hist.shape == (len(nbr), 3) and not hist.any()


def test_long_rows_equal_brute_force_and_keep_their_springs():
    """A clump where every pair is in reach (rows of 40, far past the scan's
    ROW_SCRATCH, each pair found once by its lower particle and written to
    both rows), beside a loose cloud; rebuilt from its own lists, each pair
    keeps its spring, and a pair new to the lists starts at zero."""
    from snowslide.kernels.grid import ROW_SCRATCH

    rng = np.random.default_rng(7)
    x = np.concatenate(
        [rng.uniform(0.0, 0.02, (41, 3)), rng.uniform(-0.5, 0.5, (60, 3))]
    )
    n = len(x)
    radius = np.full(n, R)
    skin = 0.3 * R
    bond_j = np.array([3, 9], dtype=np.int32)  # 0-3 and 2-9 are bonded
    bond_ptr = np.zeros(n + 1, dtype=np.int64)
    bond_ptr[1:] = 1
    bond_ptr[3:] = 2
    none = (np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int32),
            np.zeros((0, 3)))  # fmt: skip
    ptr, nbr, hist = build_neighbours(x, radius, skin, bond_ptr, bond_j, *none)
    expected = brute_rows(x, radius, skin, [(0, 3), (2, 9)])
    assert max(len(r) for r in expected) > 3 * ROW_SCRATCH
    for i in range(n):
        np.testing.assert_array_equal(nbr[ptr[i] : ptr[i + 1]], expected[i])
    # each entry's spring names its pair; particle 5's row is left out of the
    # old lists, so the pairs it holds are new to it and start at zero
    rows = np.repeat(np.arange(n), np.diff(ptr))
    old_hist = np.stack([rows, nbr, np.ones(len(nbr))], axis=1).astype(float)
    keep = rows != 5
    old_ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows[keep], minlength=n), out=old_ptr[1:])
    ptr2, nbr2, hist2 = build_neighbours(
        x, radius, skin, bond_ptr, bond_j, old_ptr, nbr[keep], old_hist[keep]
    )
    np.testing.assert_array_equal(ptr2, ptr)
    np.testing.assert_array_equal(nbr2, nbr)
    np.testing.assert_array_equal(hist2[keep], old_hist[keep])
    assert not hist2[~keep].any() and (~keep).sum() > ROW_SCRATCH


def _violent_scene(skin: float):
    """Two bonded blocks thrown at each other and at the ground, plus loose
    grains: bonds break, broken pairs touch, grains collide and rebound."""
    sc = Scenario().with_overrides(
        {
            "contact.skin": skin,
            "bonds.stiffness": 1.0e4,
            "bonds.tensile_scale": 0.05,
        }
    )
    a = lattice_block(3, 3, 3, R, (0.0, 20.0, 0.2))
    b = lattice_block(3, 3, 3, R, (0.25, 20.0, 0.2))
    rng = np.random.default_rng(4)
    grains = rng.uniform([-0.1, 19.9, 0.3], [0.35, 20.1, 0.5], (30, 3))
    x = np.concatenate([a, b, grains])
    v = np.zeros_like(x)
    v[: len(a)] = [2.0, 0.0, -1.0]
    v[len(a) : 2 * len(a)] = [-2.0, 0.0, -1.0]
    v[2 * len(a) :] = rng.normal(0.0, 1.0, (len(grains), 3))
    return make_engine(sc, x, v=v, density=300.0, moisture=0.05)


def test_skin_changes_speed_never_the_trajectory():
    """The rebuild test (a displacement less the box middle past half the skin)
    must rebuild before any pair not in the lists can touch: then the lists'
    extra far pairs add nothing, and any skin gives the same bits."""
    runs = {}
    for skin in (0.05, 0.3, 1.5):
        eng = _violent_scene(skin)
        assert eng.advance(3000) == 0
        runs[skin] = eng
    a = runs[0.3].state.arrays()
    assert (~a["intact"]).sum() > 10  # bonds broke
    assert len(a["nl_j"]) > 0  # never-bonded pairs came near
    for skin, eng in runs.items():
        for key in ("x", "v", "omega", "shear", "intact"):
            np.testing.assert_array_equal(
                getattr(eng.state, key), a[key], err_msg=f"{key}, skin {skin}"
            )
    # and the skin does what it is for
    assert runs[0.05].state.rebuilds > 3 * runs[1.5].state.rebuilds > 0


def test_a_pack_moving_as_one_never_rebuilds():
    """A bonded block flying at 20 m/s moves 10 skins in 500 steps but no pair
    comes nearer: no rebuild (a plain displacement test would rebuild ~20
    times)."""
    sc = Scenario().with_overrides({"contact.skin": 0.3})
    x = lattice_block(4, 4, 4, R, (0.0, 20.0, 50.0))
    v = np.broadcast_to([20.0, 0.0, 0.0], x.shape).copy()
    eng = make_engine(sc, x, v=v, gravity=False, density=300.0)
    assert eng.advance(500) == 0
    assert np.allclose(eng.state.x[:, 0] - x[:, 0], 20.0 * 500 * eng.dt)
    assert eng.state.rebuilds == 0


def _block_falling_by_a_pack(skin: float, dx: float):
    """A bonded block dropped from 1 m beside (``dx`` = 0.5 m) or onto (0) a
    bonded slab at rest on the ground: two fragments, one fast."""
    sc = Scenario().with_overrides({"contact.skin": skin})
    pack = lattice_block(6, 6, 2, R, (0.0, 20.0, 2.0 * R))
    block = lattice_block(3, 3, 3, R, (dx, 20.0, 1.0))
    x = np.concatenate([pack, block])
    return make_engine(sc, x, dt=2e-4, density=300.0, moisture=0.05)


@pytest.mark.parametrize("dx", [0.5, 0.0], ids=["beside", "onto"])
def test_a_falling_block_rebuilds_by_its_own_reach(dx):
    """The rebuild test by fragments (kernels.groups): the falling block is
    its own fragment, far from the slab, and may fall half its clearance
    (up to 4 skins) between builds instead of half a skin. The frames are the
    same bits as with a skin of 0.05 r, which rebuilds every few steps, and
    with lists built every step, so no pair was ever missed."""
    steps = 2600  # 0.52 s: the fall (0.45 s) and the landing
    runs = {}
    for skin in (0.05, 0.3):
        eng = _block_falling_by_a_pack(skin, dx)
        assert eng.advance(steps) == 0
        runs[skin] = eng
    every = _block_falling_by_a_pack(0.3, dx)
    for _ in range(steps):
        assert every.advance(1) == 0
        every.rebuild_lists()
    a = runs[0.3].state
    # the block landed: on the ground (bottom ~0) or on the slab (~4 R)
    assert a.x[-27:, 2].min() < 5.0 * R
    for eng in (runs[0.05], every):
        for key in ("x", "v", "omega", "shear", "intact"):
            np.testing.assert_array_equal(getattr(eng.state, key), getattr(a, key),
                                          err_msg=key)  # fmt: skip
    # the global test alone: a rebuild per half skin (4.5 mm) of the fall
    fall = 1.0 - a.x[-27:, 2].min()
    global_rebuilds = fall / (0.5 * 0.3 * R)
    assert a.rebuilds < 0.3 * global_rebuilds


def test_pass_one_skips_only_rows_whose_pairs_cannot_touch():
    """Pass 1 skips a Verlet row whose clearance at the build exceeds twice
    the farthest displacement from the shift (kernels.pairs.row_idle). After
    every step of a violent scene, each row it would skip next holds only
    pairs apart (d >= r_i + r_j, by a margin) with no spring, so skipping it
    changes nothing; both kinds of row occur, so the test can fail."""
    eng = _violent_scene(0.3)
    skipped = evaluated = touching = 0
    for _ in range(1500):
        assert eng.advance(1) == 0
        st, r = eng.state, eng.model.radius
        clear, slack = eng.work["verlet_clear"], eng.work["verlet_slack"][0]
        rows = np.repeat(np.arange(eng.model.n), np.diff(st.nl_ptr))
        d = np.linalg.norm(st.x[st.nl_j] - st.x[rows], axis=1)
        gap = d - r[rows] - r[st.nl_j]
        idle = (clear > slack)[rows]
        assert np.all(gap[idle] > 0.0)
        assert not st.nl_hist[idle].any()
        # the bound: no gap closed by more than the slack since the build
        built = np.linalg.norm(st.x_ref[st.nl_j] - st.x_ref[rows], axis=1)
        assert np.all(built - d <= slack + 1e-12)
        skipped += int(idle.sum())
        evaluated += int((~idle).sum())
        touching += int((gap < 0.0).sum())
    assert skipped > 1000 and evaluated > 1000 and touching > 100
