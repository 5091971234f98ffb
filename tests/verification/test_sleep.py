"""Sleeping snow (kernels.sleep): what rests sleeps, what is struck wakes, and
a run with sleeping gives what the same run without it gives."""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.lab.specimen import specimen
from snowslide.simulate import Engine
from snowslide.simulate.engine import SleepRule
from snowslide.simulate.timestep import auto_dt

R = 0.05  # [m]
SLAB = 0.2  # [m] the resting slab's depth
BALL = 0.4  # [m] the falling ball's diameter
DROP = 1.2  # [m] from the slab's top to the ball's bottom
RULE = SleepRule(speed=1e-4, force=0.002, steps=10)  # the config's defaults


def slab_and_ball():
    """A 1 m x 1 m slab on the snow cover and, DROP above it, a ball of the
    same snow: two bodies of one lattice, no bond between them. Returns
    (scene, slab mask, ball mask)."""
    sc = Scenario().with_overrides({"snowpack.radius": R})
    centre = np.array([0.5, 0.5, SLAB + DROP + 0.5 * BALL])

    def keep(local):
        local = local - local.min(axis=0)
        slab = local[:, 2] <= SLAB - R
        ball = np.linalg.norm(local - centre, axis=1) <= 0.5 * BALL - R
        inside = (local[:, 0] <= 1.0) & (local[:, 1] <= 1.0)
        return inside & (slab | ball)

    counts = (11, 13, 20)  # 1 m x ~1 m x ~1.6 m of lattice
    scene = specimen(sc, counts, gravity=True, origin=np.zeros(3), keep=keep).scene
    st = scene.state
    st.x[:, 2] += R + 1e-3 - st.x[:, 2].min()  # the slab 1 mm over the cover
    st.x_ref[:] = st.x
    ball = st.x[:, 2] > SLAB + 0.5 * DROP
    return scene, ~ball, ball


def drop_on_slab(rule):
    """Hold the ball while the slab settles (0.8 s), then let it fall onto the
    slab (1.2 s). Returns a dict of what the test reads."""
    scene, slab, ball = slab_and_ball()
    st = scene.state
    dt = auto_dt(scene, 0.9)
    engine = Engine(scene.model, st, dt, sleep=rule)
    held = st.x[ball].copy()
    chunk = max(1, round(0.005 / dt))
    for _ in range(round(0.8 / (chunk * dt))):
        assert engine.advance(chunk) == 0
        st.x[ball], st.v[ball], st.omega[ball] = held, 0.0, 0.0
    slab_z0 = st.x[slab, 2].copy()
    asleep_at_release = float((st.awake[slab] == 0).mean())
    gap_first_woken = None
    deepest = np.zeros(slab.sum())
    for _ in range(round(1.2 / (chunk * dt))):
        assert engine.advance(chunk) == 0
        deepest = np.maximum(deepest, slab_z0 - st.x[slab, 2])
        gap = st.x[ball, 2].min() - st.x[slab, 2].max()
        if gap_first_woken is None and (st.awake[slab] != 0).any():
            gap_first_woken = gap
    return {
        "asleep_at_release": asleep_at_release,
        "gap_first_woken": gap_first_woken,
        "deepest": float(deepest.max()),
        "ball_z": float(st.x[ball, 2].mean()),
        "awake_share": engine.awake_steps / engine.particle_steps,
        "r": R,
    }


@pytest.fixture(scope="module")
def drops():
    return drop_on_slab(None), drop_on_slab(RULE)


def test_a_resting_slab_falls_asleep_and_the_ball_that_strikes_it_wakes_it(drops):
    """The slab settles and sleeps before the ball falls; it stays asleep
    while the ball is in the air (wakes come only from snow that touches, or
    nearly); it wakes as the ball reaches it (within a radius plus the
    Verlet skin) and gives under it as the slab without sleeping does:
    the deepest it is pressed within 10 %, and the ball comes to rest at the
    same height within a tenth of a radius (a slab that stayed asleep would
    not give at all)."""
    off, on = drops
    assert on["asleep_at_release"] == 1.0
    assert on["gap_first_woken"] is not None
    assert on["gap_first_woken"] < 2.0 * R
    assert off["deepest"] > 1e-3  # the strike presses the slab for real
    assert on["deepest"] == pytest.approx(off["deepest"], rel=0.1)
    assert on["ball_z"] == pytest.approx(off["ball_z"], abs=0.1 * R)
    assert on["awake_share"] < 0.9 * off["awake_share"]
