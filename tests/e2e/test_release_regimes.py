"""The wet interface's two regimes and the roof's restraints, end to end
(DESIGN §4, §10): a pack that nothing but its base holds slides off once
the base is wet, as fast as a body sliding on the wet roof; a cold eave
holds the wet pack above it until the frozen strip gives, block after
block; a gable's wet face hangs from the frozen one by the ridge's bonds
until they break."""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.analysis.eave_speed import eave_crossings
from snowslide.config import Scenario
from snowslide.io import frame_paths, load_frame, load_summary
from snowslide.simulate import run

pytestmark = pytest.mark.heavy  # minutes: ./dev test --quick skips it

# a warm 40-degree metal shed roof under a warm loft (U = 2.5 W/m^2 K, the
# uninsulated bound of the research file §7) and air at +2 C: snow at
# -0.3 C frozen on, 0.26 m deep (3 layers of r = 5 cm, hcp)
WARM = {
    "snowpack.nx": 8, "snowpack.ny": 16, "snowpack.nz": 3,
    "snowpack.radius": 0.05, "snowpack.eave_gap": 0.1,
    "roof.length": 2.0, "roof.width": 1.0, "roof.pitch_deg": 40.0,
    "roof.walls": False,  # the roof alone (a 1 m roof leaves no room for a house)
    "roof.material": "metal",
    "weather.model": "constant", "weather.air_c": 2.0,
    "thermal.snow_initial_c": -0.3, "thermal.roof_u_value": 2.5,
    "thermal.inside_c": 20.0,
    "simulation.duration": 3600.0, "simulation.threads": 1,
    "output.frame_interval": 0.05, "output.slow_frame_interval": 60.0,
}  # fmt: skip


def _first_water(summary) -> float:
    return min(e["t"] for e in summary["timeline"] if e["interface_water_kg"] > 0.0)


def _off_at(summary, t: float) -> float:
    entries = [e for e in summary["timeline"] if e["t"] <= t]
    return entries[-1]["off_roof"] if entries else 0.0


@pytest.fixture(scope="module")
def warm_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("regimes") / "warm"
    run(Scenario().with_overrides(WARM), out=out, progress=False)
    return out


def test_a_wet_base_alone_lets_the_pack_slide_off_at_sliding_speed(warm_run):
    """(a) Nothing but the base holds the snow: within a minute of the base's
    first water most of the pack is off the roof, and it crosses the eave
    at >= 0.7 of a point mass sliding from where it lay on mu_wet (the
    0.3 spares the pack's internal work and its slower last rows)."""
    summary = load_summary(warm_run)
    wet = _first_water(summary)
    assert _off_at(summary, 0.0) == 0.0
    assert _off_at(summary, wet + 60.0) >= 0.5
    mu_wet = Scenario().with_overrides(WARM).resolved().roof.mu_wet
    crossings = eave_crossings(warm_run, mu_wet)
    assert len(crossings.speed) > 0.5 * len(load_frame(frame_paths(warm_run)[0])["x"])
    assert crossings.median_ratio() >= 0.7, crossings.median_ratio()


def test_a_released_block_accelerates_as_a_body_on_the_wet_roof(warm_run):
    """While it slides, the pack's centre of mass accelerates at
    g (sin t - mu_wet cos t) within 5 % (DESIGN §4: Coulomb friction and at
    most a water film's drag, which over the first 0.4 s, under 2.2 m/s,
    takes < 3 % of it), measured over the first 0.4 s after it starts to
    move on the roof."""
    mu_wet = Scenario().with_overrides(WARM).resolved().roof.mu_wet
    theta = np.radians(WARM["roof.pitch_deg"])
    down = np.array([0.0, np.cos(theta), -np.sin(theta)])
    rows = []
    for path in frame_paths(warm_run):
        f = load_frame(path)
        on = f["on_roof"]
        if on.sum() < 0.8 * len(on):
            break
        m = f["mass"][on]
        v = (m[:, None] * f["v"][on]).sum(axis=0) / m.sum()
        rows.append((float(f["t"]), float(v @ down)))
    t, v = np.array(rows).T
    moving = np.flatnonzero(v > 0.05)
    assert len(moving), "the pack never slid"
    start = moving[0]
    window = (t >= t[start]) & (t <= t[start] + 0.4)
    slope = np.polyfit(t[window], v[window], 1)[0]
    expected = 9.81 * (np.sin(theta) - mu_wet * np.cos(theta))
    assert slope == pytest.approx(expected, rel=0.05)
