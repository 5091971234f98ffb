"""roof.cold_eave: no heat from inside within the strip above each eave
(simulate.thermal.ColdStrips, research file §7)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.config.weather import AirSeries, Weather
from snowslide.errors import ScenarioError
from snowslide.physics.roof import FROZEN, WET
from snowslide.roof.faces import planar_roof
from snowslide.scene import build_scene
from snowslide.simulate.thermal import Thermal, cold_strips

STRIP = 0.6  # [m]


def _scene():
    scenario = Scenario().with_overrides(
        {
            "snowpack.nx": 6, "snowpack.ny": 14, "snowpack.nz": 3,
            "snowpack.radius": 0.05, "snowpack.jitter": 0.0,
            "snowpack.density_min": 350.0, "snowpack.density_max": 350.0,
            "snowpack.eave_gap": 0.1,
            "roof.length": 2.0, "roof.width": 1.0, "roof.walls": False,
        }
    )  # fmt: skip
    scenario = scenario.resolved()
    # a warm loft (U = 2.5, the uninsulated bound of research §7) under
    # air at -4 C: the base above the strip thaws within hours
    cfg = scenario.thermal.model_copy(
        update={"roof_u_value": 2.5, "inside_c": 20.0, "snow_initial_c": -4.0}
    )
    scene = build_scene(scenario)
    rest_on_roof(scene)
    return scene, cfg


def rest_on_roof(scene) -> None:
    """The base layer touches the face it lies on (State.roof_face, which the
    engine's contact pass would set)."""
    st, roof, r = scene.state, scene.model.roof, scene.model.radius
    for f in range(roof.n_faces):
        h = (st.x - roof.origin[f]) @ roof.normal[f]
        s = (st.x - roof.origin[f]) @ roof.up[f]
        st.roof_face[(np.abs(h - r) < 1e-3 * r) & (s > 0.0) & (s < roof.length[f])] = f


def test_cold_eave_strip_stays_frozen_while_the_base_above_goes_wet():
    """A heated roof under air at -4 C, in 5 min steps: when every base
    particle above the strip (but the pack's edges, which lose heat to the
    air at their sides) is wet, every one in the strip short of its top two
    rows (and of the pack's lower edge) is below 0 C and frozen on. The top
    rows are where the meltwater from above refreezes (the ice dam, whose
    latent heat takes them to 0 C).
    Without the strip the same particles are wet by then or within as long
    again: the test sees the strip."""
    scene, cfg = _scene()
    st, model = scene.state, scene.model
    air = AirSeries(Weather(model="constant", air_c=-4.0))
    thermal = Thermal(model, cfg, air, cold_eave=STRIP)
    thermal.start(st)
    free = Thermal(model, cfg, air)
    st_free = dataclasses.replace(st, **{k: v.copy() for k, v in st.arrays().items()})
    free.start(st_free)
    roof, r = model.roof, model.radius
    on = roof.touches_roof(st.roof_face)
    fc = np.where(on, st.roof_face, 0)
    s = np.einsum("ij,ij->i", st.x - roof.origin[fc], roof.up[fc])
    xs, top = st.x[:, 0], s[on].max()
    inner = on & (np.abs(xs) < np.abs(xs[on]).max() - r)
    strip = inner & (s < STRIP - 3.0 * r) & (s > s[on].min() + r)
    above = inner & (s > STRIP + 2.0 * r) & (s < top - r)
    assert strip.sum() >= 12 and above.sum() >= 12
    steps = 0
    while not np.all(st.roof_state[above] == WET):
        thermal.step(st, steps * 300.0, 300.0)
        free.step(st_free, steps * 300.0, 300.0)
        steps += 1
        assert steps < 144, "the base above the strip did not thaw in 12 h"
    assert np.all(st.temperature[strip] < -0.05)
    assert np.all(st.roof_state[strip] == FROZEN)
    for k in range(steps):
        if np.all(st_free.roof_state[strip] == WET):
            break
        free.step(st_free, (steps + k) * 300.0, 300.0)
    assert np.all(st_free.roof_state[strip] == WET)


def _on_face(roof, f, s, r=0.05):
    """A point r over face ``f``, ``s`` [m] up the slope from its eave's middle."""
    return (
        roof.origin[f]
        + 0.5 * roof.width[f] * roof.across[f]
        + s * roof.up[f]
        + (r * roof.normal[f])
    )


def test_strips_lie_at_each_faces_eave():
    """A gable's two faces each have their strip at their own eave; a mesh
    roof's faces (the example house with a dormer) at their eave segments,
    walls none."""
    from mesh_helpers import example_geometry

    gable = cold_strips(planar_roof("gable", 40.0, 2.0, 1.0, 3.0), 0.5)
    for geo, strips in ((gable.roof, gable), (None, None)):
        if geo is None:
            geo = example_geometry("gable_dormer")
            strips = cold_strips(geo, {"roof": 0.5, "dormer": 0.3})
        for f in geo.roof_faces:
            width = strips.width[f]
            assert width > 0.0
            near = _on_face(geo, f, 0.8 * width)[None]
            far = _on_face(geo, f, 1.2 * width)[None]
            assert strips.covers(near, np.array([f]))[0], f
            assert not strips.covers(far, np.array([f]))[0], f
        assert not np.any(strips.width[~geo.face_is_roof])


def test_cold_eave_bad_values_are_one_line_errors():
    roof = planar_roof("gable", 40.0, 2.0, 1.0, 3.0)
    assert cold_strips(roof, 0.0) is None
    assert cold_strips(roof, {"face1": 0.5}).width.tolist() == [0.0, 0.5]
    with pytest.raises(ScenarioError, match="allowed 0 <= metres < its length"):
        cold_strips(roof, 2.0)
    with pytest.raises(ScenarioError, match="no surface 'porch'"):
        cold_strips(roof, {"porch": 0.5})
    with pytest.raises(ValueError, match="roof.cold_eave"):
        Scenario().with_overrides({"roof.cold_eave": -0.1})
