"""Ground plane z = 0, rigid and snow-covered: restitution, friction and the
snow cover's plastic compaction (DESIGN §5)."""

from __future__ import annotations

import math

import pytest

from conftest import G, make_engine
from snowslide.config import Scenario

R = 0.03  # [m]


def dropped(overrides: dict, v_in: float, dt: float = 1e-5, steps: int = 2000):
    """One particle hitting the ground at v_in [m/s], gravity off."""
    sc = Scenario().with_overrides(overrides)
    eng = make_engine(
        sc, [5.0, 10.0, R + 1e-3], v=[0.0, 0.0, -v_in], dt=dt, gravity=False,
        bonded=False,
    )  # fmt: skip
    eng.advance(steps)
    return eng


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_rigid_ground_rebounds_at_e_times_impact_speed(e):
    eng = dropped({"ground.kind": "rigid", "ground.restitution": e}, 3.0)
    # 20 ms >> contact time pi sqrt(m/k) ~ 2 ms (200 steps)
    assert eng.state.x[0, 2] > R
    # linear spring-dashpot, unclamped: exact up to the step's O(dt) error
    assert eng.state.v[0, 2] == pytest.approx(e * 3.0, rel=5e-3)


def test_snow_cover_compacts_plastically_and_keeps_the_dent():
    """At 5 m/s the particle's kinetic energy exceeds what the cover stores
    elastically up to yield, so it dents the snow by about the energy over the
    yield force and barely springs back."""
    p_y = 1.0e4  # [Pa] the default yield stress of a snow cover
    eng = dropped({"ground.kind": "snow"}, 5.0, steps=4000)
    m = eng.model.mass[0]
    f_y = p_y * math.pi * R**2
    k = eng.model.ground.k
    # energy: 1/2 m v^2 = F_y (dent) + F_y^2 / (2 k) (elastic, given back) + the
    # dashpot's small share: the dent is at most the plastic work over F_y
    dent_max = 0.5 * m * 5.0**2 / f_y
    dent = float(eng.state.ground_dent[0])
    assert 0.5 * dent_max < dent <= dent_max
    # no spring-back beyond the elastic part: the rebound carries at most the
    # elastic energy at yield, F_y^2 / (2 k), of the impact's 1/2 m v^2
    rebound = 0.5 * m * eng.state.v[0, 2] ** 2
    assert rebound <= f_y**2 / (2.0 * k) * 1.01  # 1 %: the step's O(dt) error
    assert eng.state.x[0, 2] < R  # it stays sunk in its dent


def test_a_slab_resting_on_snow_does_not_yield():
    """Weight alone (4 layers of snow on a particle's footprint, ~1 kPa) is far
    below the cover's 10 kPa: elastic, no dent."""
    sc = Scenario().with_overrides({"ground.kind": "snow"})
    m = 4 * 300.0 * 4.0 * math.sqrt(2.0) * R**3  # four particles' mass [kg]
    eng = make_engine(sc, [5.0, 10.0, R], dt=5e-5, bonded=False, mass=m)
    eng.advance(4000)
    assert float(eng.state.ground_dent[0]) == 0.0
    assert R - eng.state.x[0, 2] == pytest.approx(m * G / eng.model.ground.k, rel=0.02)


@pytest.mark.parametrize("kind", ["rigid", "snow"])
def test_ground_friction_stops_a_sliding_particle(kind):
    mu = 0.5
    sc = Scenario().with_overrides({"ground.friction": mu, "ground.kind": kind})
    eng = make_engine(sc, [5.0, 10.0, R], v=[1.0, 0.0, 0.0], dt=5e-5, bonded=False)
    eng.advance(8000)
    # Coulomb deceleration mu g: stops after v^2 / (2 mu g) = 0.102 m
    assert eng.state.v[0, 0] == pytest.approx(0.0, abs=1e-3)
    # rel 3 %: the normal contact settles during the first milliseconds
    assert eng.state.x[0, 0] - 5.0 == pytest.approx(1.0 / (2 * mu * 9.81), rel=0.03)


def test_a_shard_sunk_into_the_snow_ploughs_to_a_stop():
    """A particle sunk h into the cover (its dent) sliding along it meets
    p_y times its section below the surface (the circular segment of height
    h) besides Coulomb friction: it decelerates at mu g + p_y A(h) / m and
    stops after v^2 / (2 a), the closed form with h constant (it rests in a
    preset dent, h = the dent plus its weight's elastic give m g / k)."""
    from snowslide.physics.ground import segment_area

    p_y, mu, v0, dt = 1.0e4, 0.3, 3.0, 2e-5  # [Pa], [-], [m/s], [s]
    sc = Scenario().with_overrides({"ground.kind": "snow", "ground.friction": mu})
    dent = 0.4 * R
    probe = make_engine(sc, [5.0, 10.0, R], dt=dt, bonded=False)
    m, k = probe.model.mass[0], probe.model.ground.k
    z = R - dent - m * G / k
    eng = make_engine(sc, [5.0, 10.0, z], v=[v0, 0.0, 0.0], dt=dt, bonded=False)
    eng.state.ground_dent[0] = dent
    a = mu * G + p_y * segment_area(R, R - z) / m
    eng.advance(int(2.0 * v0 / a / dt))
    assert eng.state.v[0, 0] == pytest.approx(0.0, abs=1e-3)
    assert float(eng.state.ground_dent[0]) == pytest.approx(dent)  # no new yield
    # 3 %: the Coulomb spring's start (as the friction test's) and the step
    assert eng.state.x[0, 0] - 5.0 == pytest.approx(v0**2 / (2 * a), rel=0.03)
    # the plough, not the friction, stops it: 0.46 m on friction alone
    assert eng.state.x[0, 0] - 5.0 < 0.5 * v0**2 / (2 * mu * G)


def test_the_plough_force_is_the_yield_stress_over_the_sunk_section():
    from snowslide.physics.ground import plough_force, segment_area

    r = 0.05
    assert segment_area(r, 0.0) == 0.0
    assert segment_area(r, r) == pytest.approx(0.5 * math.pi * r * r)
    assert segment_area(r, 2 * r) == pytest.approx(math.pi * r * r)
    assert segment_area(r, 3 * r) == pytest.approx(math.pi * r * r)  # buried
    # a shallow cap: 4/3 sqrt(2 r h) h to first order
    h = 1e-4
    assert segment_area(r, h) == pytest.approx(4 / 3 * math.sqrt(2 * r * h) * h,
                                               rel=1e-3)  # fmt: skip
    fx, fy = plough_force(3.0, 4.0, r, 1.0, r, 1.0e4, 1e-3)
    f = 1.0e4 * 0.5 * math.pi * r * r
    assert (fx, fy) == pytest.approx((-0.6 * f, -0.8 * f))
    assert plough_force(0.0, 0.0, r, 1.0, r, 1.0e4, 1.0) == (0.0, 0.0)
    # never more than stops it in the step
    fx, _ = plough_force(1e-3, 0.0, r, 1.0, r, 1.0e4, 1e-2)
    assert fx == pytest.approx(-1e-3 / 1e-2)
