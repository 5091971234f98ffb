"""The report's figures: read from their file by a dotted key, shown rounded
to their digits with their unit, absent ones as "not in this run"; and the
sentence that says which of a code value and a simulated one is conservative."""

from __future__ import annotations

import pytest

from snowslide.report.figures import Fig, Figures, conservative, lookup

HAZARD = {"throw_max_m": 2.6912, "throw_p95_m": None, "landings": 1234}
SUMMARY = {
    "releases": [{"t": 16843.6, "mass": 209.9}],
    "guards": [{"peak_force_n": 812.0}],
}


def test_lookup_follows_dotted_keys_through_lists():
    assert lookup(SUMMARY, "releases.0.mass") == 209.9
    assert lookup(SUMMARY, "releases.3.mass") is None
    assert lookup(SUMMARY, "releases.x") is None
    assert lookup(HAZARD, "throw_from_wall_max_m") is None  # an old run


def test_figures_read_their_file_and_show_units_and_digits():
    f = Figures(HAZARD, SUMMARY)
    fig = f.hazard("throw_max_m", "m")
    assert (fig.value, fig.text, fig.source, fig.key) == (
        2.6912,
        "2.69",
        "hazard.json",
        "throw_max_m",
    )
    assert f.hazard("landings", "").text == "1,234"
    assert f.summary("guards.0.peak_force_n", "kN", 3, 1e-3).text == "0.812"
    assert f.summary("releases.0.t", "h", 2, 1 / 3600).text == "4.68"


def test_an_absent_figure_says_not_in_this_run():
    f = Figures(HAZARD, SUMMARY)
    for fig in (f.hazard("throw_p95_m", "m"), f.hazard("throw_from_wall_p95_m", "m")):
        assert not fig.present and fig.text == "not in this run"


def test_a_figure_that_is_not_a_number_is_an_error():
    with pytest.raises(TypeError, match="releases"):
        Figures(HAZARD, SUMMARY).summary("releases", "")


def test_conservative_names_the_larger():
    code, sim = (
        Fig(2.0, "kN", "EN", "a"),
        Fig(1000.0, "kN", "summary.json", "b", 3, 1e-3),
    )
    assert conservative(code, sim, "force").startswith(
        "the code value is conservative: 2.00x"
    )
    assert conservative(Fig(0.5, "kN", "EN", "a"), sim, "force").startswith(
        "the simulation is the conservative one: the code value is 0.50x"
    )
    assert "not in this run" in conservative(code, Fig(None, "kN", "x", "c"), "force")
    # a lower roof that lost more of its own snow than it caught: no ratio
    lost = conservative(code, Fig(-0.08, "kN", "x", "c"), "catch")
    assert lost == (
        "the code value is conservative: the simulated catch is negative "
        "(less at the end than at the start)"
    )


def test_the_scenario_in_words_says_a_frozen_pack_is_dry(tmp_path):
    """A thaw that starts below 0 C holds no liquid water, whatever the
    moisture field of the snowpack keys (the thermal model starts dry)."""
    from snowslide.config import Scenario
    from snowslide.report.run import scenario_words

    resolved = Scenario.default().resolved().model_dump()
    words = scenario_words({"scenario": resolved, "roof": None, "dir": tmp_path})
    assert "dry (below 0 °C" in words["pack"]
    resolved["weather"]["model"] = "off"
    words = scenario_words({"scenario": resolved, "roof": None, "dir": tmp_path})
    assert "liquid water 0.02–0.1" in words["pack"]
