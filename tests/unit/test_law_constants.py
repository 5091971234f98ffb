"""physics.constants.law_constants evaluates the bonds in chunks (its
temporaries bounded, for the peak memory of a large pack): the chunking must
not change a bit. It stores the bonds' constants in float32: each must be the
float64 law's value rounded once, and the kernels must take them as stored."""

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


def test_bond_constants_are_the_float64_laws_rounded_once(monkeypatch):
    scene = build_scene(Scenario())
    m, st = scene.model, scene.state
    stored = constants.law_constants(m, st.density, st.moisture)
    monkeypatch.setattr(constants, "BOND_DTYPE", np.float64)
    exact = constants.law_constants(m, st.density, st.moisture)
    for key in constants.BOND_CONSTANTS:
        got, want = getattr(stored, key), getattr(exact, key)
        assert got.dtype == np.float32, key
        assert want.dtype == np.float64, key
        # float32 rounds to nearest: at most half an ulp, 2^-24 relative
        np.testing.assert_array_equal(got, want.astype(np.float32), key)
        assert np.all(np.abs(got - want) <= 2.0**-24 * np.abs(want)), key
    np.testing.assert_array_equal(stored.adhesion, exact.adhesion)  # float64


def test_kernels_take_one_dtype_whatever_the_caller_made():
    from snowslide.kernels.containers import law_arrays

    scene = build_scene(Scenario())
    m, st = scene.model, scene.state
    laws = constants.law_constants(m, st.density, st.moisture)
    wide = laws._replace(**{k: getattr(laws, k).astype(float)
                            for k in constants.BOND_CONSTANTS})  # fmt: skip
    for given in (laws, wide):
        k = law_arrays(given)
        for key in constants.BOND_CONSTANTS:
            assert k[key].dtype == np.float32, key
            np.testing.assert_array_equal(k[key], getattr(laws, key), key)
        assert k["adhesion"].dtype == np.float64
    assert law_arrays(laws)["k_n"] is laws.k_n  # no copy where none is needed
