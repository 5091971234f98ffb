"""physics.constants.law_constants evaluates the bonds in chunks (its
temporaries bounded, for the peak memory of a large pack): the chunking must
not change a bit."""

from __future__ import annotations

import numpy as np

from snowslide.config import Scenario
from snowslide.physics import constants
from snowslide.scene import build_scene


def test_chunks_give_the_same_bits(monkeypatch):
    scene = build_scene(Scenario())
    m, st = scene.model, scene.state
    rng = np.random.default_rng(3)
    refrozen = rng.uniform(0.0, 0.5, m.n)  # every term of the laws in play
    whole = constants.law_constants(m, st.density, st.moisture, refrozen)
    monkeypatch.setattr(constants, "CHUNK_BONDS", 97)  # ragged last chunk
    assert m.bonds.n > 10 * 97 and m.bonds.n % 97
    parts = constants.law_constants(m, st.density, st.moisture, refrozen)
    for key in constants.LawConstants._fields:
        np.testing.assert_array_equal(getattr(parts, key), getattr(whole, key), key)
