"""The bond law in tiles (kernels.pairs.bond_tile, vectorised) against the
scalar law it calls (physics.bonds.bond_force), and the scalar path of a
particle that owns more bonds than a tile holds.

The tiled pass gave the scalar pass's bits on the benchmark slab and on
violently broken blocks (checked when it was written), but not always: the
default thaw scene had one pair's force 1 ulp apart at its first release
(compiled code may fuse a * b + c differently where the law is inlined
into a larger loop). The tests hold the tiles to rounding: 1e-13 relative.
The default scene's 33 chunks hold ~320 bonds each, so it takes the tiles.
Where every radius is the same the tiles take the spins' sum and give one
torque for both ends, an accepted change of rounding from the general
tiles, held to a shaken run.
"""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.kernels.chunks import chunk, chunk_count
from snowslide.kernels.pairs import (
    IN_DV,
    IN_DX,
    IN_RI,
    IN_RJ,
    IN_WI,
    IN_WJ,
    MIN_TILED,
    OUT_ACTING,
    OUT_COUPLE,
    OUT_DAMAGE,
    OUT_FORCE,
    OUT_SPRING,
    TILE,
    TILE_IN,
    TILE_OUT,
    Own,
    bond_tile,
)
from snowslide.physics.bonds import (
    BondSprings,
    BondStrength,
    bond_force,
    bond_frame,
    damaged_bond_force,
)
from snowslide.physics.kinematics import End
from snowslide.scene.custom import custom_scene
from snowslide.simulate import Engine

RTOL = 1e-13  # rounding of ~100 operations, each to 1.1e-16


def _inputs(rng, m, soft=False):
    """A tile's gathered rows and its bonds' own values (L0, k_n, eta_n,
    limit, F_a, softening ratio, damage, the springs: the slices bond_tile
    reads in place); ``soft``: bonds that soften, some damaged already."""
    T = TILE
    buf = np.zeros(TILE_IN * T)
    d = rng.normal(0.0, 0.06, (3, m))
    rows = buf.reshape(TILE_IN, T)
    rows[IN_DX : IN_DX + 3, :m] = d
    rows[IN_DV : IN_DV + 3, :m] = rng.normal(0.0, 0.5, (3, m))
    rows[IN_WI : IN_WI + 3, :m] = rng.normal(0.0, 3.0, (3, m))
    rows[IN_WJ : IN_WJ + 3, :m] = rng.normal(0.0, 3.0, (3, m))
    rows[IN_RI] = rows[IN_RJ] = 0.03
    u = rng.normal(0.0, 3e-4, (m, 3))  # large turns too: both branches of the turn
    u[rng.uniform(size=m) < 0.1] = 0.0
    rest = np.linalg.norm(d, axis=0) * rng.uniform(0.95, 1.05, m)
    own = Own(
        rest,
        np.full(m, 1e4, dtype=np.float32),
        np.full(m, 2.0, dtype=np.float32),
        rng.uniform(0.0005, 0.1, m).astype(np.float32),  # some break, some hold
        rng.uniform(0.1, 10.0, m).astype(np.float32),
        (rng.uniform(1.5, 30.0, m) if soft else np.ones(m)).astype(np.float32),
        rng.uniform(0.0, 0.9, m) * (rng.uniform(size=m) < 0.5) if soft else np.zeros(m),
        u.reshape(-1),  # the springs' rows of state.shear, flat
    )
    return buf, own


def _scalar(buf, own, k, dt=1e-4, soft=False):
    """The scalar law on tile bond k: its PairForce and damage after."""
    T = TILE
    col = buf.reshape(TILE_IN, T)[:, k]
    rest, k_n, eta_n, limit, cohesion, soften, damage = (float(a[k]) for a in own[:7])
    a = End((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), tuple(col[IN_WI : IN_WI + 3]),
            col[IN_RI], 1.0)  # fmt: skip
    e = End(tuple(col[IN_DX : IN_DX + 3]), tuple(col[IN_DV : IN_DV + 3]),
            tuple(col[IN_WJ : IN_WJ + 3]), col[IN_RJ], 1.0)  # fmt: skip
    springs = BondSprings(k_n, 0.5 * k_n, eta_n, np.sqrt(0.5) * eta_n)
    u = tuple(own.spring[3 * k : 3 * k + 3])
    strength = BondStrength(limit, cohesion, 0.3, soften)
    if not soft:
        return bond_force(a, e, rest, springs, strength, dt, u), damage
    step = damaged_bond_force(a, e, bond_frame(a, e, u), rest, springs, strength, dt,
                              damage, True)  # fmt: skip
    return step.pair, step.damage


@pytest.mark.parametrize("soft", [False, True])
def test_a_tile_is_the_scalar_law_to_rounding(soft):
    rng = np.random.default_rng(5)
    held = broke = grew = 0
    for m in (TILE, TILE - 3, 1):  # the vector body and its scalar remainder
        buf, own = _inputs(rng, m, soft)
        out = np.zeros(TILE_OUT * TILE)
        bond_tile(buf, out, m, own, 0.5, 0.3, 1e-4, False, soft)
        o = out.reshape(TILE_OUT, TILE)
        for k in range(m):
            res, damage = _scalar(buf, own, k, soft=soft)
            assert o[OUT_ACTING, k] == (1.0 if res.acting else 0.0)
            assert o[OUT_DAMAGE, k] == pytest.approx(damage, rel=RTOL, abs=RTOL)
            grew += res.acting and damage > own.damage[k]
            held, broke = held + res.acting, broke + (not res.acting)
            want = np.concatenate([res.force, res.couple, [res.arm_a, res.arm_b],
                                   res.spring])  # fmt: skip
            scale = np.abs(want).max() + 1e-300
            # the rows OUT_FORCE to OUT_SPRING + 2, in the order of want
            got = o[OUT_FORCE : OUT_SPRING + 3, k]
            np.testing.assert_allclose(got, want, rtol=RTOL, atol=RTOL * scale)
    # every outcome was tested: held, broke (softening bonds break late:
    # fewer), and softened further this step
    assert held > 20 and broke > (2 if soft else 20)
    assert grew > 20 or not soft


def test_a_uniform_tile_is_the_scalar_law_to_rounding():
    """With every radius equal the tile takes the contact point at d / 2
    (r / (r + r) is 0.5 exactly), the spins' sum (rows 6-8) for the two
    spins and gives the torque on either end, (d / 2) couple, in rows 3-5;
    it reads no radius row and no far-end spin row. The scalar law on the
    same bonds agrees to rounding: (d / 2)(w_i + w_j) is (d / 2) w_i +
    (d / 2) w_j to ~1e-16 of the spins' terms."""
    rng = np.random.default_rng(7)
    T = TILE
    held = 0
    for m in (TILE, TILE - 5, 1):
        buf, own = _inputs(rng, m)  # radii rows all 0.03
        uni = buf.copy()
        rows, uni_rows = buf.reshape(TILE_IN, T), uni.reshape(TILE_IN, T)
        uni_rows[IN_WI : IN_WI + 3] = rows[IN_WI : IN_WI + 3] + rows[IN_WJ : IN_WJ + 3]
        uni_rows[IN_WJ : IN_RJ + 1] = np.nan  # not read
        out = np.zeros(TILE_OUT * T)
        bond_tile(uni, out, m, own, 0.5, 0.3, 1e-4, True, False)
        o = out.reshape(TILE_OUT, T)
        for k in range(m):
            res, _ = _scalar(buf, own, k)
            assert o[OUT_ACTING, k] == (1.0 if res.acting else 0.0)
            assert res.arm_a == res.arm_b  # d / 2 exactly: one torque for both
            held += res.acting
            tau = res.arm_a * np.asarray(res.couple)
            want = np.concatenate([res.force, tau, res.spring])
            got = np.concatenate([o[OUT_FORCE : OUT_COUPLE + 3, k],
                                  o[OUT_SPRING : OUT_SPRING + 3, k]])  # fmt: skip
            scale = np.abs(want).max() + 1e-300
            np.testing.assert_allclose(got, want, rtol=RTOL, atol=RTOL * scale)
    assert held > 20


def _shaken_cube(uniform: float):
    """A bonded cube of 16^3 equal particles, shaken, whose kernels take the
    uniform tiles (``uniform`` 1) or the general ones (0)."""
    from snowslide.kernels.containers import PARAM_FIELDS, KParams, param_values

    sc = Scenario().with_overrides({"bonds.stiffness": 1.0e4})
    r = 0.03
    g = np.stack(np.meshgrid(*(np.arange(16),) * 3, indexing="ij"), -1).reshape(-1, 3)
    x = 1.98 * r * g + [5.0, 20.0, 50.0]
    rng = np.random.default_rng(7)
    scene = custom_scene(sc, x, v=rng.normal(0.0, 0.6, x.shape),
                         radius=np.full(len(x), r), density=300.0)  # fmt: skip
    scene.state.omega[:] = rng.normal(0.0, 30.0, x.shape)
    eng = Engine(scene.model, scene.state, 1e-4)
    values = param_values(eng.model, eng.dt)
    assert values["radius_uniform"] == 1.0
    values["radius_uniform"] = uniform
    eng._kparams = KParams(*(values[f] for f in PARAM_FIELDS))
    return eng


def test_the_uniform_tiles_move_a_shaken_pack_as_the_general_ones():
    """The accepted change of rounding, over a violent run: 300 steps of a
    shaken bonded cube (some of its bonds break) through the uniform tiles
    and through the general ones break the same bonds and end within 1e-7
    of the largest velocity. Measured: 1.7e-9, the rounding of the spin sum
    and of the torque's sum (1e-16) grown by the shaken pack's chaos; the
    far ends' float32 slots already round each bond's force by 6e-8 every
    step."""
    runs = {}
    for uniform in (1.0, 0.0):
        eng = _shaken_cube(uniform)
        assert all(_tiled(eng, [0, len(eng.state.x) - 1]))
        eng.advance(300)
        runs[uniform] = (eng.state.intact.copy(), eng.state.v.copy())
    (ia, va), (ib, vb) = runs[1.0], runs[0.0]
    assert (~ia).sum() > 100  # the shaking breaks bonds
    assert np.array_equal(ia, ib)
    np.testing.assert_allclose(va, vb, rtol=0, atol=1e-7 * np.abs(va).max())


def test_radius_uniform_says_whether_every_radius_is_the_same():
    from snowslide.kernels.containers import param_values

    eng, _ = _hub_scene(True)  # a hub of 5 r among particles of r
    assert param_values(eng.model, 1e-4)["radius_uniform"] == 0.0
    sc = Scenario()
    x = np.array([[0.0, 20.0, 50.0], [0.06, 20.0, 50.0]])
    scene = custom_scene(sc, x, radius=np.full(2, 0.03), density=300.0)
    assert param_values(scene.model, 1e-4)["radius_uniform"] == 1.0


def _hub_scene(hub_first: bool):
    """A particle of 5 r with 80 of radius r on its surface, bonded to it,
    numbered first, and a bonded cube of 23^3 (enough bonds per chunk for
    the tiles: kernels.pairs.MIN_TILED) far away."""
    # no random spread of k: a bond's spring does not depend on the numbering
    sc = Scenario().with_overrides({"bonds.stiffness": 1.0e4, "bonds.randomness": 0.0})
    r, big = 0.03, 0.15
    rng = np.random.default_rng(2)
    dirs = rng.normal(size=(80, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    shell = (big + r) * dirs * 0.99 + [0.0, 20.0, 50.0]
    hub = np.concatenate([[[0.0, 20.0, 50.0]], shell])
    order = np.arange(81) if hub_first else np.r_[1:81, 0]
    g = np.stack(np.meshgrid(*(np.arange(23),) * 3, indexing="ij"), -1).reshape(-1, 3)
    cube = 1.98 * r * g + [5.0, 20.0, 50.0]
    x = np.concatenate([hub[order], cube])
    radius = np.concatenate([np.r_[big, np.full(80, r)][order], np.full(len(cube), r)])
    v = rng.normal(0.0, 0.2, x.shape)
    v[:81] = v[:81][order]  # each particle its own velocity, however numbered
    scene = custom_scene(sc, x, v=v, radius=radius, density=300.0)
    return Engine(scene.model, scene.state, 1e-4), order


def _tiled(eng, particles):
    """Whether the chunks of pass 1 that hold these particles use tiles."""
    ptr, nl_ptr = eng.model.bonds.ptr, eng.state.nl_ptr
    n_chunks = chunk_count(len(ptr) - 1, int(ptr[-1]))
    out = []
    for c in range(n_chunks):
        lo, hi = chunk(c, n_chunks, ptr, nl_ptr, 1)
        if any(lo <= p < hi for p in particles):
            out.append(ptr[hi] - ptr[lo] >= MIN_TILED)
    return out


def test_a_particle_with_more_bonds_than_a_tile_takes_the_scalar_law():
    """Hub first: it owns its 80 bonds (> TILE), the scalar path, and the
    shell's bonds among themselves go through tiles. Hub last: every bond
    of the hub is owned by a shell particle, through tiles. One step gives
    the same kicks to the rounding of the far ends' float32 slots (6e-8 of
    a bond's force: which end is far flips with the numbering)."""
    kicks = {}
    for hub_first in (True, False):
        eng, order = _hub_scene(hub_first)
        ptr = eng.model.bonds.ptr
        hub = 0 if hub_first else 80
        assert all(_tiled(eng, [hub, 1 - hub // 80]))  # tiles around the hub
        if hub_first:
            assert ptr[1] - ptr[0] > TILE
        v0, w0 = eng.state.v.copy(), eng.state.omega.copy()
        eng.advance(1)  # the kick of one step: the whole force and torque
        back = np.argsort(order)
        kicks[hub_first] = (
            (eng.state.v - v0)[:81][back],
            (eng.state.omega - w0)[:81][back],
        )
    g_kick = 9.81 * 1e-4
    for a, b in zip(kicks[True], kicks[False], strict=True):
        assert np.abs(a).max() > 10 * g_kick  # the bonds act: not gravity alone
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6 * np.abs(a).max())
