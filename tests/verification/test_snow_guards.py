"""Snow guards hold the snow's downslope weight less what the roof holds
(DESIGN §11), fail past their capacity, and change nothing when nothing
touches them.

The block: 8 x 6 x 2 hcp particles of r = 4 cm (96 particles, 12.4 kg) on a
40-degree shed roof, its lower edge 5 mm up the slope of a 15 cm rail at 0.5 m
from the eave; no adhesion, no freeze bond, weather off. At rest the forces
along the slope on the whole block are its weight's component W sin(theta),
the roof's tangential (friction) forces and the guard's push (frictionless,
normal to its face, i.e. along the slope): the guard carries W sin(theta) less
the roof's share, exactly in equilibrium.
"""

from __future__ import annotations

import csv
import math

import numba
import numpy as np
import pytest

import snowslide as ss
from snowslide.config import Scenario
from snowslide.scene import build_scene
from snowslide.simulate.engine import Engine
from snowslide.simulate.settle import settle
from snowslide.simulate.timestep import auto_dt

PITCH = 40.0  # [deg]
RAIL = 0.5  # [m] slope distance of the rail from the eave
# DESIGN §11 asks for 10 %; at rest the only other term is the block's
# inertia (kinetic energy < 1e-6 J by then), so 1 % is ample and still
# catches a missed or double-counted row of contacts (each row of the
# block's 6 carries about 1/6 of the load)
REL = 0.01


def block(mu_s: float, settle_first: bool, **guard) -> Scenario:
    return Scenario.from_dict(
        {
            "simulation": {"duration": 0.8, "settle": settle_first, "threads": 1},
            "roof": {"pitch_deg": PITCH, "mu_static": mu_s,
                     "mu_kinetic": 0.8 * mu_s, "adhesion": 0.0,
                     "freeze_strength": 0.0},
            "snowpack": {"nx": 8, "ny": 6, "nz": 2, "radius": 0.04,
                         "eave_gap": RAIL + 0.005},
            "guards": [{"kind": "rail", "slope_distance": RAIL, **guard}],
        }
    )  # fmt: skip


def downslope_weight(mass: np.ndarray) -> float:
    """W sin(theta) [N] of particles of these masses [kg]."""
    return float(mass.sum()) * 9.81 * math.sin(math.radians(PITCH))


def test_rail_carries_the_whole_downslope_weight_on_a_frictionless_roof(tmp_path):
    """Released from rest 5 mm above the rail: it slides, strikes, rebounds
    and settles; the roof (mu = 0) holds nothing along the slope."""
    out = tmp_path / "run"
    sc = block(0.0, settle_first=False).with_overrides({"simulation.duration": 1.2})
    summary = ss.run(sc, out=out)  # at rest from about 1 s on
    (g,) = summary["guards"]
    frame0 = ss.io.load_frame(out / "frames" / "frame_00000.npz")
    w_sin = downslope_weight(frame0["mass"])
    assert g["rest_force_n"] == pytest.approx(w_sin, rel=REL)
    assert g["rest_downslope_n"] == pytest.approx(w_sin, rel=REL)
    assert g["rest_spread_n"] < REL * w_sin  # at rest over the window
    assert g["peak_force_n"] > 1.5 * w_sin  # the strike: 5 mm of free slide
    assert (g["kind"], g["face"], g["failed"], g["failed_t"]) == ("rail", 0, False,
                                                                  None)  # fmt: skip
    assert summary["fraction_off_roof"] == 0.0
    with open(out / "guards.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == summary["frames"]  # one guard, one row per frame
    assert float(rows[0]["force_n"]) == 0.0  # released 5 mm above it
    last = summary["timeline"][-1]
    assert float(rows[-1]["force_n"]) == last["guard_force_n"][0]


@pytest.mark.parametrize("kind", ["pad", "fence"])
def test_pads_and_fences_carry_it_too(tmp_path, kind: str):
    """Quiet start against the guard (frictionless roof): two 15 cm pads
    under the 0.6 m wide block hold it by its bonds, a 40 cm fence as a rail."""
    summary = ss.run(block(0.0, settle_first=True, kind=kind), out=tmp_path / "r")
    (g,) = summary["guards"]
    frame0 = ss.io.load_frame(tmp_path / "r" / "frames" / "frame_00000.npz")
    assert g["kind"] == kind
    assert g["rest_force_n"] == pytest.approx(downslope_weight(frame0["mass"]),
                                              rel=REL)  # fmt: skip
    assert summary["fraction_off_roof"] == 0.0


def test_rail_carries_the_weight_less_the_roofs_friction():
    """mu_s = 0.3 < tan 40 deg = 0.84: the roof cannot hold the block, which
    settles (quiet start) against the rail with its stick springs loaded.
    The roof's share is summed from those springs, independently of the
    guard: it is large (about 30 % of W sin theta), bounded by mu_s W cos
    theta, and the rail carries the rest."""
    scene = build_scene(block(0.3, settle_first=True).resolved())
    model, state = scene.model, scene.state
    dt = auto_dt(scene, 0.9)
    assert settle(model, state, dt).still
    engine = Engine(model, state, dt)
    engine.advance(1000)  # the run's steps after the quiet start: still at rest
    assert engine.kinetic_energy() < 1e-9  # [J]
    roof = model.roof
    on = state.roof_face == 0
    kt = model.roof_law.kt_ratio * model.roof_law.k  # [N/m] the stick spring
    # at rest the stick spring's force is k_t u (its dashpot sees no motion)
    roof_share = kt * float((state.roof_spring[on] @ roof.up[0]).sum())  # [N]
    w = float(model.mass.sum()) * 9.81
    w_sin = downslope_weight(model.mass)
    theta = math.radians(PITCH)
    assert 0.1 * w_sin < roof_share <= 0.3 * w * math.cos(theta) * (1 + 1e-9)
    guard = float(state.guard_load[0] @ model.guards.downslope[0])
    assert guard == pytest.approx(w_sin - roof_share, rel=REL)
    assert guard < (1.0 - 2 * REL) * w_sin  # the roof's share matters here
    # the guard is frictionless: its force is along the slope only
    assert float(np.linalg.norm(state.guard_load[0])) == pytest.approx(guard)


@pytest.mark.parametrize(("capacity", "fails"), [(60.0, True), (100.0, False)])
def test_a_guard_past_its_capacity_fails_and_the_snow_goes(
    tmp_path, capacity: float, fails: bool
):
    """Frictionless roof, quiet start against the rail: it carries W sin
    theta = 78.4 N. Capacity 60 N: it fails in the first step and the block
    slides off the roof (0.5 m at 6.3 m/s^2: 0.4 s); 100 N: it holds."""
    sc = block(0.0, settle_first=True, capacity_n=capacity).with_overrides(
        {"simulation.duration": 1.0}
    )
    summary = ss.run(sc, out=tmp_path / "run")
    (g,) = summary["guards"]
    assert g["capacity_n"] == capacity
    assert g["failed"] is fails
    if fails:
        assert 0.0 < g["failed_t"] <= 2.0 * summary["dt"]  # its first steps
        assert g["rest_force_n"] == 0.0
        assert summary["fraction_off_roof"] == 1.0
    else:
        assert g["failed_t"] is None
        assert g["peak_force_n"] < capacity
        assert summary["fraction_off_roof"] == 0.0


def _stepped(guards: list[dict], steps: int = 300) -> dict[str, np.ndarray]:
    sc = Scenario.from_dict(
        {
            "simulation": {"settle": False},
            "roof": {"pitch_deg": PITCH, "length": 2.0},
            "snowpack": {"nx": 5, "ny": 4, "nz": 2, "eave_gap": 0.2},
            "guards": guards,
        }
    ).resolved()
    scene = build_scene(sc)
    engine = Engine(scene.model, scene.state, auto_dt(scene, 0.9))
    engine.advance(steps)
    return engine.state.arrays()


def test_guards_nothing_touches_change_nothing_bit_for_bit():
    """No guards, an empty [[guards]] list and a rail near the ridge that the
    snow never reaches give the same state to the bit: the guard contact
    adds nothing where it does not touch, and is skipped without guards."""
    ref = _stepped([])
    far = _stepped([{"kind": "fence", "slope_distance": 1.9}])
    for name in ("x", "v", "omega", "shear", "roof_spring", "intact"):
        np.testing.assert_array_equal(far[name], ref[name], err_msg=name)
    assert np.all(far["guard_load"] == 0.0) and far["guard_intact"].all()
    assert ref["guard_load"].shape == (0, 3)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="one core")
def test_guard_loads_are_the_same_for_any_thread_count():
    """Each particle writes its own push; the sum per guard is serial, in
    particle order: one thread and two give the same bits (strike included)."""
    before = numba.get_num_threads()
    states = []
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            scene = build_scene(block(0.0, settle_first=False).resolved())
            engine = Engine(scene.model, scene.state, auto_dt(scene, 0.9))
            engine.advance(600)  # past the strike (~0.04 s = 180 steps)
            states.append(engine.state)
    finally:
        numba.set_num_threads(before)
    one, two = states
    assert one.guard_peak[0] > 0.0
    for name in ("guard_load", "guard_peak", "x", "v"):
        np.testing.assert_array_equal(getattr(two, name), getattr(one, name))
