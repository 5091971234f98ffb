"""The State's fields are declared once (snowslide.state, docs/fields.md): the
declarations, the dataclass, the kernels' container, the frames' layout and a
checkpoint's fallbacks agree."""

from __future__ import annotations

import dataclasses
import typing

import numpy as np
import pytest

from snowslide import state as st
from snowslide.constants import FRAME_FIELDS
from snowslide.io.frames import FLAGS, FLOATS
from snowslide.kernels.containers import STATE_FIELDS, KState

COUNTERS = ("step", "rebuilds", "time_base", "step_base")  # in the meta
SIZES = {"N": 5, "B": 7, "G": 2}


def _state() -> st.State:
    rng = np.random.default_rng(3)
    return st.State.at_rest(rng.normal(size=(5, 3)), rng.uniform(100, 400, 5),
                            rng.uniform(0, 0.1, 5), rng.uniform(0.05, 0.07, 7),
                            n_guards=2)  # fmt: skip


def test_every_array_of_the_state_is_declared_and_typed_as_declared():
    """Each dataclass field but the counters carries a Spec, and its
    annotation names the Spec's dtype (F64: NDArray[np.float64])."""
    names = [f.name for f in dataclasses.fields(st.State)]
    assert [n for n in names if n not in st.SPECS] == list(COUNTERS)
    assert list(st.SPECS) == [n for n in names if n in st.SPECS]  # their order
    for f in dataclasses.fields(st.State):
        if f.name in COUNTERS:
            continue
        spec = st.SPECS[f.name]
        # the annotation, resolved in the module: NDArray[np.<dtype>]
        scalar = typing.get_args(typing.get_args(eval(f.type, vars(st)))[1])[0]
        assert scalar is spec.dtype, f.name
        assert spec.unit and spec.doc, f.name
        assert all(d in st.DIMS or isinstance(d, int) for d in spec.shape), f.name


def test_a_state_at_rest_has_the_declared_shapes_dtypes_and_values():
    s = _state()
    sizes = {**SIZES, "N+1": 6, "N?": 0, "P": 0, "F": 0, "C": st.HEAT_CELLS}
    for name, spec in st.SPECS.items():
        a = getattr(s, name)
        assert a.dtype == spec.dtype, name
        assert a.shape == tuple(sizes[d] if isinstance(d, str) else d
                                for d in spec.shape), name  # fmt: skip
        if not isinstance(spec.init, str):
            assert np.array_equal(a, np.full(a.shape, spec.init, spec.dtype),
                                  equal_nan=True), name  # fmt: skip
    assert np.array_equal(s.x_ref, s.x) and s.x_ref is not s.x


def test_the_kernels_container_holds_the_fields_declared_stepped():
    assert tuple(STATE_FIELDS) == st.KERNEL_FIELDS == tuple(KState.FIELDS)
    assert {"x", "v", "omega", "shear", "intact", "nl_hist"} <= set(STATE_FIELDS)
    assert "heat" not in STATE_FIELDS  # the thaw's, stepped in Python


def test_frames_carry_the_fields_declared_framed_in_the_formats_order():
    assert set(st.FRAMED) <= set(FRAME_FIELDS)
    assert FRAME_FIELDS[:11] == ("x", "v", "omega", "radius", "mass", "density",
                                 "moisture", "temperature", "fragment", "on_roof",
                                 "intact")  # fmt: skip  # the format's order
    assert FRAME_FIELDS[-1] == "guards"
    assert set(FLOATS) | set(FLAGS) - {"on_roof"} == set(st.FRAMED)


def test_a_checkpoint_saved_before_a_field_gets_the_declared_value():
    """Each field with an ``older`` value: dropped from the saved arrays, it
    gets that value (a copy of the field it names); a REQUIRED one missing
    is a KeyError, one of another shape a ValueError."""
    saved = {k: v.copy() for k, v in _state().arrays().items()}
    saved["temperature"][:] = -3.0
    saved["nl_group"] = np.arange(5, dtype=np.int32)
    older = {n: s.older for n, s in st.SPECS.items() if s.older != st.REQUIRED}
    assert set(older) == {"damage", "nl_group", "nl_reach2", "heat_cells",
                          "heat_side", "contact_c", "awake", "quiet"}  # fmt: skip
    for name, value in older.items():
        s = _state()
        getattr(s, name)[...] = 7 if getattr(s, name).size else 0
        s.restore({k: v for k, v in saved.items() if k != name})
        got = getattr(s, name)
        if value == st.EMPTY:
            assert got.size == 0, name
        elif isinstance(value, str):
            assert np.array_equal(got, saved[value]), name
        else:
            assert np.all(got == value), name
    for name in ("x", "shear", "guard_load"):
        with pytest.raises(KeyError, match=name):
            _state().restore({k: v for k, v in saved.items() if k != name})
    with pytest.raises(ValueError, match="density"):
        _state().restore({**saved, "density": np.zeros(6)})
    s = _state()
    s.restore(saved)  # the lists take the saved length
    assert np.array_equal(s.nl_group, saved["nl_group"])
