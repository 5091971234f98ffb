"""The wet interface's two regimes and the roof's restraints, end to end
(DESIGN §4, §10): a pack that nothing but its base holds slides off once
the base is wet, as fast as a body sliding on the wet roof; a cold eave
holds the wet pack above it until the frozen strip gives, block after
block; a gable's wet face hangs from the frozen one by the ridge's bonds
until they break."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snowslide.analysis.eave_speed import eave_crossings
from snowslide.config import Scenario
from snowslide.io import frame_paths, load_frame, load_summary
from snowslide.simulate import run
from snowslide.simulate.engine import Engine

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


# (c) a 20-degree metal gable 1.5 m a face, bonded across the ridge: face 0
# under the warm loft, face 1 a cold strip over its whole slope (no heat from
# inside: its base follows the outside air through the sheet), snow at -3 C
# under air warming from -6 C to +4 C over 5 h and then holding. The pitch and
# face are what the ridge can hold: its bonds' tensile break forces (750 N
# summed at the start, carried unevenly) against face 0's wet pull beyond
# mu_wet and wet_strength, about 250 N at 20 degrees. At 22 degrees the same
# pack has half the bonds across its ridge (27: the two lattices meet
# otherwise) against a pull of about 300 N, and they break within minutes of
# face 0's base going wet (STEEP). eave_gap 0.08 m lays the two packs close
# enough at the ridge to bond (53 bonds cross it at 20 degrees; at 0.10 m none
# do)
FACE, PITCH = 1.5, 20.0
GABLE = {
    "roof.shape": "gable", "roof.length": FACE, "roof.width": 1.0,
    "roof.pitch_deg": PITCH, "roof.material": "metal", "roof.walls": False,
    "roof.cold_eave": {"face1": FACE - 0.01},
    "snowpack.faces": "all", "snowpack.nx": 8, "snowpack.ny": 18, "snowpack.nz": 3,
    "snowpack.radius": 0.05, "snowpack.eave_gap": 0.08,
    "weather.model": "ramp", "weather.air_c_start": -6.0, "weather.air_c_end": 4.0,
    "weather.ramp_hours": 5.0,
    "thermal.snow_initial_c": -3.0, "thermal.roof_u_value": 2.5,
    "thermal.inside_c": 20.0,
    "simulation.duration": 12 * 3600.0, "simulation.threads": 1,
    "output.frame_interval": 0.05, "output.slow_frame_interval": 60.0,
}  # fmt: skip
STEEP_PITCH = 22.0
STEEP = {**GABLE, "roof.pitch_deg": STEEP_PITCH, "simulation.duration": 3600.0}
# face 0's pack alone on the same roof and weather (no snow on face 1, so no
# ridge): 15 rows, the most that stop short of the ridge (the gable's face 0
# is cut from 18 at it)
FACE0_ALONE = {
    **GABLE, "snowpack.faces": "first", "snowpack.ny": 15,
    "simulation.duration": 2 * 3600.0,
}  # fmt: skip


def _ridge_gauge(record):
    """Engine.frame that also appends (t [s], the force [N] of the intact
    bonds across the ridge on face 0's snow along face 0's slope, up-slope
    positive) to ``record``, from the step's bond forces (the engine's
    work["load_j"]: each bond's force on its end j), face 0 being the snow on
    its side of the ridge's vertical plane at the first frame."""
    plain = Engine.frame
    seen: dict[str, np.ndarray] = {}

    def frame(self):
        out = plain(self)
        m, st = self.model, self.state
        if not seen:
            face0 = st.x[:, 1] >= -FACE * np.cos(np.radians(PITCH))
            seen["face0"] = face0
            seen["ridge"] = np.flatnonzero(face0[m.bonds.i] != face0[m.bonds.j])
        r = seen["ridge"]
        on_j = self.work["load_j"][r, :3].astype(np.float64)
        on0 = np.where(seen["face0"][m.bonds.j[r]][:, None], on_j, -on_j)
        hold = on0[st.intact[r]] @ m.roof.up[0]
        record.append((float(self.t), float(hold.sum())))
        return out

    return frame


@pytest.fixture(scope="module")
def gable_runs(tmp_path_factory):
    """The gable (with its ridge gauge's record), face 0 alone, and the
    steeper gable whose ridge gives."""
    root = tmp_path_factory.mktemp("ridge")
    record: list[tuple[float, float]] = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Engine, "frame", _ridge_gauge(record))
        run(Scenario().with_overrides(GABLE), out=root / "gable", progress=False)
    run(Scenario().with_overrides(FACE0_ALONE), out=root / "alone", progress=False)
    run(Scenario().with_overrides(STEEP), out=root / "steep", progress=False)
    return root / "gable", root / "alone", np.array(record), root / "steep"


def _ridge_history(run_dir, pitch: float = PITCH):
    """(face 1 mask, ridge-bond mask, [(t, ridge bonds intact, face 0 on the
    roof, face 1 on the roof)]) of a gable run, face 1 being the snow past the
    ridge's vertical plane at t = 0."""
    frames = frame_paths(run_dir)
    x0 = load_frame(frames[0])["x"]
    face1 = x0[:, 1] < -FACE * np.cos(np.radians(pitch))
    with np.load(run_dir / "bonds.npz") as b:
        ridge = face1[b["bond_i"]] != face1[b["bond_j"]]
    rows = []
    for path in frames:
        f = load_frame(path)
        rows.append((float(f["t"]), int(f["intact"][ridge].sum()),
                     float(f["on_roof"][~face1].mean()),
                     float(f["on_roof"][face1].mean())))  # fmt: skip
    return face1, ridge, rows


def test_c_the_ridge_holds_the_wet_face(gable_runs):
    """(c) Face 0 goes wet first (its base holds water within 10 min, while
    every particle of face 1 is below 0 C), and its wet pull is more than
    its base holds; the ridge's bonds hold it: nothing leaves the roof and
    no ridge bond breaks in 12 h, through the air's passing 0 C. Face 0 alone
    on the same roof lets go within half an hour of its base going wet
    (measured 4 min). The 12 h are the run's; melt weakens the ridge's bonds
    slowly (wet-snow factor): the first 15 of 53 broke at 22.8 h in a 30 h
    run."""
    gable, alone, _, _ = gable_runs
    summary = load_summary(gable)
    assert summary["timeline"][0]["fragments"] == 1  # one pack over the ridge
    face1, ridge, rows = _ridge_history(gable)
    assert ridge.sum() >= 8  # every column tied over the ridge
    wet = _first_water(summary)
    assert wet <= 600.0
    at_wet = next(p for p in frame_paths(gable) if float(load_frame(p)["t"]) >= wet)
    assert load_frame(at_wet)["temperature"][face1].max() < 0.0
    assert not summary["releases"]
    assert all(k == ridge.sum() and on0 == 1.0 and on1 == 1.0
               for _, k, on0, on1 in rows)  # fmt: skip
    assert max(e["air_c"] for e in summary["timeline"]) > 0.0
    lone = load_summary(alone)
    lone_release = min(r["t"] for r in lone["releases"])
    assert lone_release - _first_water(lone) <= 1800.0


def test_c_the_ridge_bonds_take_the_wet_face_in_tension(gable_runs):
    """(c) What holds face 0 moves from its base to the ridge as the base
    goes wet: once it is wet (an hour on) the bonds across the ridge pull it
    up its slope with more than its base could hold if wholly wet leaves
    (mu_wet N plus wet_strength over its base contacts: 0.4 of its weight
    down the slope, so the ridge must carry at least 0.6 of it less what dry
    base contacts still hold)."""
    gable, _, gauge, _ = gable_runs
    summary = load_summary(gable)
    face1, _, _ = _ridge_history(gable)
    f0 = load_frame(frame_paths(gable)[0])
    weight = 9.81 * f0["mass"][~face1].sum() * np.sin(np.radians(PITCH))
    t, hold = gauge.T
    wet = _first_water(summary)
    before = hold[t < wet]
    after = hold[(t > wet + 3600.0)]
    print("ridge hold / weight down the slope: before", before.max() / weight,
          "after", after.min() / weight, after.max() / weight)  # fmt: skip
    assert before.max() < 0.25 * weight
    assert after.min() > 0.5 * weight


def test_c_a_pull_beyond_the_ridge_breaks_it(gable_runs):
    """(c) At 22 degrees face 0's wet pull exceeds what its ridge's bonds
    hold: they break within minutes of its base going wet, and face 0
    slides off whole, cut at the ridge, while face 1 (frozen on) stays."""
    _, _, _, steep = gable_runs
    summary = load_summary(steep)
    face1, ridge, rows = _ridge_history(steep, STEEP_PITCH)
    assert summary["timeline"][0]["fragments"] == 1
    assert ridge.sum() >= 8
    wet = _first_water(summary)
    first_break = next(t for t, k, _, _ in rows if k < ridge.sum())
    assert wet <= first_break <= wet + 1800.0
    release = min(r["t"] for r in summary["releases"])
    sizes = [r["particles"] for r in summary["releases"] if r["t"] == release]
    assert int((~face1).sum()) in sizes  # all of face 0, cut at the ridge
    t_end, k, on0, on1 = rows[-1]
    assert k == 0 and on0 <= 0.1 and on1 == 1.0


@pytest.mark.slow  # 5-10 minutes: 5,984 particles for 8 h of thaw
def test_dormer_house_lets_go_block_after_block(tmp_path):
    """A house whose faces differ lets go block after block: the gable with a
    dormer (scenarios/gable_dormer.toml), whose south face's snow the dormer
    and its two valleys cut and hold. Nothing is off the roof at t = 0 or
    before the first release; the releases come at >= 3 distinct seconds
    (measured: the north face whole at 5.17 h, the south face in 15 blocks
    at 5.38 h, the dormer's last snow at 6.58 h) and the first of them takes
    less than 60 % of the snow (51 %: the north face); >= 80 % is off the
    roof at 8 h."""
    root = Path(__file__).resolve().parents[2]
    scenario = Scenario.from_toml(root / "scenarios" / "gable_dormer.toml")
    summary = run(scenario.with_overrides({"simulation.threads": 1}),
                  out=tmp_path / "run")  # fmt: skip
    first = load_frame(frame_paths(tmp_path / "run")[0])
    assert first["on_roof"].all()
    releases = summary["releases"]
    assert len({round(r["t"]) for r in releases}) >= 3, releases
    mass = float(first["mass"].sum())
    assert releases[0]["mass"] < 0.6 * mass
    before = [e for e in summary["timeline"] if e["t"] < releases[0]["t"]]
    assert before[-1]["released_kg"] <= 0.3 * mass  # the first block leaving
    assert summary["fraction_off_roof"] >= 0.8
