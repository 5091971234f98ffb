"""[[guards]]: validation, defaults, TOML round trip (DESIGN §8, §11)."""

from __future__ import annotations

from pathlib import Path

import pytest

from snowslide.config import Scenario, ScenarioError
from snowslide.config.guards import DEFAULT_HEIGHT


def _resolved(*tables: dict) -> Scenario:
    return Scenario.from_dict({"guards": list(tables)}).resolved()


def test_no_guards_by_default() -> None:
    assert Scenario().guards == ()
    assert Scenario().resolved().guards == ()


@pytest.mark.parametrize("kind", ["rail", "pad", "fence"])
def test_auto_height_resolves_to_the_kinds_default(kind: str) -> None:
    (g,) = _resolved({"kind": kind, "slope_distance": 0.4}).guards
    assert g.height == DEFAULT_HEIGHT[kind]
    assert g.capacity_n == "none" and g.surface == "all"


def test_guards_round_trip_through_toml(tmp_path: Path) -> None:
    r = _resolved(
        {"kind": "rail", "slope_distance": 0.4, "capacity_n": 120.0},
        {"kind": "pad", "slope_distance": 1.0, "surface": "face0", "height": 0.05},
    )
    path = tmp_path / "s.toml"
    path.write_text(r.to_toml(), encoding="utf-8")
    assert "[[guards]]" in path.read_text(encoding="utf-8")
    assert Scenario.from_toml(path) == r
    assert Scenario.from_toml(path).resolved() == r


def test_overrides_keep_the_guards() -> None:
    s = Scenario.from_dict({"guards": [{"slope_distance": 0.4}]})
    assert s.with_overrides({"roof.pitch_deg": 30.0}).guards == s.guards


@pytest.mark.parametrize(
    ("guards", "message"),
    [
        ({"kind": "rail"}, "guards = {'kind': 'rail'}: must be a list of tables"),
        ([{"kind": "net"}], "guards[0].kind = 'net': input should be 'rail'"),
        ([{"heigth": 0.1}], "unknown key 'guards[0].heigth'; did you mean"),
        ([{}, {"slope_distance": 0.0}], "guards[1].slope_distance = 0.0: allowed 0 <"),
        ([{"height": -0.1}], "guards[0].height = -0.1: allowed 'auto' or 0 <"),
        ([{"capacity_n": 0.0}], "guards[0].capacity_n = 0.0: allowed 'none'"),
        ([{"capacity_n": float("inf")}], "guards[0].capacity_n = inf: allowed"),
        ([{"surface": ""}], "guards[0].surface = '': allowed 'all' or"),
        ([{"pad_width": 0.6}], "guards[0].pad_spacing = 0.5: allowed pad_width"),
        ([{"surface": "face1"}], "guards[0].surface = 'face1': allowed 'all' or a"),
        ([{"slope_distance": 9.0}], "guards[0].slope_distance = 9.0: allowed 0 <"),
    ],
)
def test_bad_guards_name_key_value_and_range(guards, message: str) -> None:
    with pytest.raises(ScenarioError) as err:
        Scenario.from_dict({"guards": guards}).resolved()
    text = str(err.value)
    assert text.startswith(message), text
    assert "\n" not in text  # one line


def test_misspelt_guards_section_is_named() -> None:
    with pytest.raises(ScenarioError, match="unknown section 'guard'; did you mean"):
        Scenario.from_dict({"guard": [{}]})


def test_gable_has_a_second_face_to_guard() -> None:
    s = Scenario.from_dict(
        {"roof": {"shape": "gable"}, "guards": [{"surface": "face1"}]}
    )
    assert s.resolved().guards[0].surface == "face1"
