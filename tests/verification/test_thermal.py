"""Heat and water of the pack against closed forms (DESIGN §10, simulate.thermal)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.config.lattice import pack_extent
from snowslide.config.weather import AirSeries, Weather
from snowslide.physics import thermal as th
from snowslide.scene import build_scene
from snowslide.simulate.thermal import Thermal


def _scene(nx, ny, nz, lattice="hcp", radius=0.01, **thermal):
    scenario = Scenario().with_overrides(
        {
            "snowpack.nx": nx, "snowpack.ny": ny, "snowpack.nz": nz,
            "snowpack.radius": radius, "snowpack.lattice": lattice,
            "snowpack.jitter": 0.0, "snowpack.density_min": 350.0,
            "snowpack.density_max": 350.0, "snowpack.eave_gap": 0.1,
            "roof.length": 4.0, "roof.width": 4.0,
        }
    )  # fmt: skip
    scene = build_scene(scenario.resolved())
    cfg = scenario.thermal.model_copy(update=thermal)
    return scene, cfg


def _thermal(scene, cfg, weather):
    thermal = Thermal(scene.model, cfg, AirSeries(weather))
    thermal.start(scene.state)
    return thermal


def test_column_conducts_as_the_heat_equation():
    """The fundamental mode of an insulated column of N sites decays at
    kappa (pi / L)^2 with L = N a (kappa = k / rho c): the bond conductance
    6 V k / (n a^2) is the continuum's. The lattice's own rate is
    (2 G / C)(1 - cos(pi / N)), (pi / N)^2 / 12 = 0.3 % below the continuum at
    N = 16; explicit sub-steps add < 0.1 %: 1 % covers both."""
    n = 16
    scene, cfg = _scene(1, 1, n, lattice="cubic", exchange_w_m2k=0.0, roof_u_value=0.0)
    st, model = scene.state, scene.model
    thermal = _thermal(scene, cfg, Weather(model="constant", air_c=0.0))
    roof = model.roof
    h = (st.x - roof.origin[0]) @ roof.normal[0]
    order = np.argsort(h)
    a = 2.0 * model.radius[0]
    z = (np.arange(n) + 0.5) * a
    profile = np.empty(n)
    profile[order] = np.cos(math.pi * z / (n * a))
    temp = -5.0 + 2.0 * profile
    st.heat[:] = th.heat_of(temp, 0.0, st.snow_mass)
    hours = 6.0
    for _ in range(36):
        thermal.step(st, 0.0, hours * 3600.0 / 36)
    t_now = th.temperature_of(st.heat, st.snow_mass)
    amp = float(((t_now + 5.0) * profile).sum() / (profile**2).sum())
    kappa = th.sturm_conductivity(350.0) / (350.0 * th.C_ICE)
    expected = 2.0 * math.exp(-kappa * (math.pi / (n * a)) ** 2 * hours * 3600.0)
    assert amp == pytest.approx(expected, rel=0.01)
    assert expected < 1.9  # the test sees a real decay (not a constant)


def test_energy_and_water_conserved_through_melt_and_refreeze():
    """Six hours at +5 C melt the surface; six at -10 C refreeze it. Every
    flux is booked on both sides, so the budget closes to rounding (1e-9 of
    the heat that moved)."""
    scene, cfg = _scene(6, 6, 3, radius=0.03)
    st = scene.state
    thermal = _thermal(scene, cfg, Weather(model="constant", air_c=5.0))
    e0, m0 = thermal.energy(st), thermal.water(st)
    for k in range(72):
        thermal.step(st, k * 300.0, 300.0)
    wet = float(st.moisture.max())
    thermal.air = AirSeries(Weather(model="constant", air_c=-10.0))
    for k in range(72):
        thermal.step(st, 21600.0 + k * 300.0, 300.0)
    assert wet > 0.01  # it melted
    assert float(st.refrozen.max()) > 0.0  # and refroze
    assert float(st.moisture.max()) < wet  # the water froze again
    moved = abs(st.water_totals[0])
    assert moved > 0.0
    assert abs(thermal.energy(st) - e0) <= 1e-9 * moved
    assert thermal.water(st) == pytest.approx(m0, rel=1e-12)


def test_degree_day_melt_total():
    """Snow at 0 C under air at +4 C for two hours melts h T t / L_f per m^2 of
    free surface (4 mm w.e./C/day at h = 15.5). The free surface the model
    finds from the missing bonds (simulate.thermal) is exact on flat faces
    (FACE_AREA): the slab's two plan faces are a lower bound. Its edge sites
    count the norm of their faces' missing-bond vectors, less than the sum,
    so the sides add less than their geometric area: the plan faces plus
    the sides is an upper bound (a known under-count at edges and corners,
    docs/thaw.md)."""
    nx, ny, nz, r = 12, 12, 2, 0.03
    scene, cfg = _scene(nx, ny, nz, radius=r, roof_u_value=0.0, snow_initial_c=0.0)
    st = scene.state
    st.moisture[:] = 0.0
    thermal = _thermal(scene, cfg, Weather(model="constant", air_c=4.0))
    for k in range(24):
        thermal.step(st, k * 300.0, 300.0)
    melt = st.water_totals[3]
    along, across = pack_extent("hcp", r, nx, ny, nz)
    depth = 2.0 * r + (nz - 1) * 2.0 * r * math.sqrt(2.0 / 3.0)
    per_m2 = cfg.exchange_w_m2k * 4.0 * 7200.0 / th.L_FUSION  # [kg/m^2]
    # each plan face: one hcp cell (2 sqrt 3 r^2) per site of a layer
    plan = 2.0 * nx * ny * th.FACE_AREA["hcp"] * r * r
    sides = 2.0 * (along + across) * depth
    assert per_m2 * (plan + sides) < 0.2 * st.snow_mass.sum()  # far from gone
    # 1e-3: rounding of the sites' positions (jitter 0)
    assert per_m2 * plan * (1 - 1e-3) <= melt <= per_m2 * (plan + sides)
    # the degree-day factor the coefficient stands for
    ddf = cfg.exchange_w_m2k * 86400.0 / th.L_FUSION  # [kg/m^2 per C day] = mm
    assert ddf == pytest.approx(4.0, rel=0.01)


def test_drainage_mass_balance_and_holding():
    """Water poured on top drains down to what each particle can hold
    (Coléou-Lesaffre) and the rest runs off: held + run off = poured."""
    scene, cfg = _scene(8, 8, 3, radius=0.03, exchange_w_m2k=0.0, roof_u_value=0.0,
                        snow_initial_c=0.0)  # fmt: skip
    st, model = scene.state, scene.model
    st.moisture[:] = 0.0
    thermal = _thermal(scene, cfg, Weather(model="constant", air_c=0.0))
    m0 = thermal.water(st)
    top = st.x[:, 2] > np.quantile(st.x[:, 2], 0.8)
    poured = 0.5 * st.snow_mass[top]
    st.snow_mass[top] += poured
    st.heat[top] += th.L_FUSION * poured
    for k in range(200):
        thermal.step(st, k * 60.0, 60.0)
    assert thermal.water(st) == pytest.approx(m0 + poured.sum(), rel=1e-12)
    liquid = th.liquid_of(st.heat, st.snow_mass)
    hold = th.irreducible_water(st.density) * st.snow_mass
    assert np.all(liquid <= hold * (1 + 1e-9) + 1e-15)
    assert st.water_totals[1] > 0.1 * poured.sum()  # some ran off
    del model


def test_coleou_lesaffre_and_sturm_values():
    """Published values: Sturm's k at 0.3 g/cm^3 is 0.126 W/m K; Coléou &
    Lesaffre's irreducible content at 400 kg/m^3 is 0.091 of the mass."""
    assert th.sturm_conductivity(300.0) == pytest.approx(0.126, abs=1e-3)
    assert th.irreducible_water(400.0) == pytest.approx(
        0.017 + 0.057 * 517 / 400, rel=1e-6
    )


def test_draining_water_leaves_the_slabs_that_held_it():
    """A profiled particle (the slabs of kernels.heat) whose far slab holds
    water and whose slabs at the roof are cold drains some of that water: the
    heat the water takes away leaves the wet slab alone, and the cold slabs
    keep their temperature (spread over every slab, it cooled the dry ones of
    a wet grain step after step, to -127 degC in a 12 h house thaw). Heat
    that comes in (water from above) is spread evenly, as before."""
    from types import SimpleNamespace

    m = np.array([1.0])
    n_cells = 4
    cold = th.heat_of(-2.0, 0.0, m / n_cells)[0]
    wet = th.L_FUSION * 0.05  # 50 g of water in the far slab
    cells = np.array([[cold, cold, cold, wet]])
    drained = 0.5 * wet
    state = SimpleNamespace(heat_cells=cells.copy(), heat_side=np.array([1], np.int8),
                            heat=np.array([cells.sum() - drained]))  # fmt: skip
    thermal = Thermal.__new__(Thermal)
    thermal._profiles(state, np.array([1], np.int8))
    assert np.array_equal(state.heat_cells[0, :3], cells[0, :3])
    assert state.heat_cells[0, 3] == pytest.approx(wet - drained)
    state.heat = np.array([state.heat_cells.sum() + 400.0])  # water from above
    before = state.heat_cells.copy()
    thermal._profiles(state, np.array([1], np.int8))
    assert np.allclose(state.heat_cells - before, 100.0)
