"""The slow clock labels the fragments only when a bond has changed
(simulate.slow.FragmentLabels, issue 36 item 2): one labelling serves the
step's length, the glide and the motion check of every slow step until a bond
breaks, and the steps are the same, bit for bit, as with a labelling each."""

from __future__ import annotations

import numpy as np
import pytest

import snowslide.simulate.slow as slow
from snowslide.analysis.blocks import fragments
from snowslide.config import Scenario
from snowslide.physics.roof import WET
from snowslide.scene import build_scene
from snowslide.simulate import Engine
from snowslide.simulate.timestep import auto_dt


def _engine():
    """A 6 x 6 x 2 pack come to rest on a 10 degree shed roof, its interface
    then wet and strong enough (5 kPa; the default's 50 Pa lets go) that its
    one fragment glides (the glide reads the labels) and rests."""
    sc = Scenario().with_overrides({
        "snowpack.nx": 6, "snowpack.ny": 6, "snowpack.nz": 2,
        "snowpack.eave_gap": 0.1, "roof.pitch_deg": 10.0,
        "roof.wet_strength": 5000.0,
    }).resolved()  # fmt: skip
    scene = build_scene(sc)
    scene.state.v[:] = 0.0
    engine = Engine(scene.model, scene.state, auto_dt(scene, 0.9))
    slow.relax(engine, 2000)
    scene.state.roof_state[:] = WET
    return engine


@pytest.fixture()
def counted(monkeypatch):
    """slow.fragments, counting its calls."""
    calls = []

    def labelling(*args):
        calls.append(1)
        return fragments(*args)

    monkeypatch.setattr(slow, "fragments", labelling)
    return calls


def test_labels_once_until_a_bond_breaks(counted):
    engine = _engine()
    model, state = engine.model, engine.state
    labels = slow.FragmentLabels(model)
    first = labels(state)
    assert labels(state) is first and len(counted) == 1
    assert first.max() == 0  # one fragment
    assert not first.flags.writeable  # shared: no caller may change it
    # cut the bonds of particle 0: it is a fragment of its own
    state.intact[(model.bonds.i == 0) | (model.bonds.j == 0)] = False
    again = labels(state)
    assert len(counted) == 2
    np.testing.assert_array_equal(
        again, fragments(model.n, model.bonds.i, model.bonds.j, state.intact)
    )
    assert again.max() == 1


def test_slow_steps_label_once_and_step_the_same(counted):
    eng_a, eng_b = _engine(), _engine()
    a, b = eng_a.state, eng_b.state
    kept = slow.FragmentLabels(eng_a.model)
    counted.clear()
    for _ in range(3):
        lim_a = slow.glide_step_limit(eng_a.model, a, eng_a.constants, kept(a))
        lim_b = slow.glide_step_limit(eng_b.model, b, eng_b.constants)
        assert lim_a == lim_b
        res_a = slow.slow_step(eng_a, 60.0, labels=kept)
        res_b = slow.slow_step(eng_b, 60.0)  # a labelling of its own
        assert res_a == res_b
        assert not res_a.event and res_a.glide > 0.0  # at rest, gliding
    # the kept labels once; b's twice a step: its step length's, and its slow
    # step's own (FragmentLabels of its own: the glide's serves roof_motion)
    assert len(counted) == 1 + 3 * 2
    for key in ("x", "v", "bond_rest", "shear", "intact"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
