"""The roof interface follows its contact's temperature (State.contact_c), not
the base particle's mean (DESIGN §10; issue 33 item 3)."""

from __future__ import annotations

import numpy as np

from snowslide.config import Scenario
from snowslide.config.weather import AirSeries, Weather
from snowslide.physics.roof import FROZEN, WET
from snowslide.scene import build_scene
from snowslide.simulate.engine import Engine
from snowslide.simulate.thermal import Thermal

# a 1.5 m patch of 0.27 m of snow, r = 7.5 cm: its inner base goes wet
SMALL = {"snowpack.nx": 10, "snowpack.ny": 10, "snowpack.nz": 2,
         "snowpack.radius": 0.075, "snowpack.jitter": 0.0,
         "roof.walls": False, "roof.cold_eave": 0.0}  # fmt: skip


def _scene(air_c: float = -4.0):
    scenario = Scenario().with_overrides(SMALL).resolved()
    scene = build_scene(scenario)
    st, model = scene.state, scene.model
    roof = model.roof
    hgt = (st.x - roof.origin[0]) @ roof.normal[0]
    base = np.abs(hgt - model.radius) < 1e-6
    st.roof_face[base] = 0  # resting on the roof (the engine's contact pass)
    thermal = Thermal(
        model, scenario.thermal, AirSeries(Weather(model="constant", air_c=air_c))
    )
    thermal.start(st)
    return scene, thermal, base


def test_the_freeze_strength_follows_the_contact():
    """freeze_strength_scale is -T / 4 C: a contact at -1 C under a particle
    whose mean is -4 C holds a quarter of the material's strength."""
    scene, _, base = _scene()
    st = scene.state
    st.contact_c[:] = np.where(base, -1.0, st.temperature)
    engine = Engine(scene.model, st, 1e-5, thaw=True)
    np.testing.assert_allclose(engine.constants.freeze_scale[base], 0.25)
    np.testing.assert_allclose(engine.constants.freeze_scale[~base], 1.0)
    assert np.all(st.temperature[base] == -4.0)


def test_a_base_melting_at_its_contact_is_wet_while_its_mean_is_cold():
    """The default roof's heat (U = 0.5 W/m^2 K from 15 C) brings the contact
    to 0 C hours before a whole 7.5 cm particle: the interface is wet (the
    contact makes water) while the particle's mean is still below -1 C."""
    scene, thermal, base = _scene(air_c=-4.0)
    st = scene.state
    assert np.all(st.roof_state[base] == FROZEN)
    assert np.all(st.contact_c == -4.0)
    for k in range(24 * 60):  # a minute a step, up to a day
        thermal.step(st, 60.0 * k, 60.0)
        if (st.roof_state[base] == WET).any():
            break
    wet = base & (st.roof_state == WET)
    assert wet.any()
    assert np.all(st.temperature[wet] < -1.0)
    assert np.all(st.contact_c[wet] == 0.0)
    # an interface colder than FREEZE_BELOW at its contact stays frozen on
    cold = base & (st.contact_c < -0.05)
    assert np.all(st.roof_state[cold] == FROZEN)
