"""EDEM bonds, Eqs. (2)-(6): oscillation, scission thresholds, stiffness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import make_engine, shear_stiffness
from snowslide.config import Scenario
from snowslide.physics.bonds import (
    bond_stiffness,
    breaks_in_shear,
    breaks_in_shear_squared,
    breaks_in_tension,
)
from snowslide.physics.kinematics import turn_into_plane

R = 0.03
FAR = np.array([0.0, 20.0, 50.0])  # far from roof and ground [m]


def pair(sc: Scenario, gap_along=(1.0, 0.0, 0.0), v=None, dt=1e-5):
    axis = np.asarray(gap_along, float)
    x = np.stack([FAR, FAR + 2.0 * R * axis])
    return make_engine(sc, x, v=v, dt=dt, gravity=False, density=300.0)


def undamped(**extra) -> Scenario:
    base = {"bonds.damping_ratio": 0.0, "bonds.randomness": 0.0}
    base.update(extra)
    return Scenario().with_overrides(base)


def test_two_bonded_particles_oscillate_with_their_spring_period():
    sc = undamped(**{"bonds.elastic_limit": 1.0})
    v = np.array([[-0.01, 0, 0], [0.01, 0, 0]])  # small symmetric stretch
    eng = pair(sc, v=v, dt=1e-5)
    k = eng.constants.k_n[0]
    m = eng.model.mass[0]
    period = 2.0 * math.pi * math.sqrt(m / (2.0 * k))  # two equal masses, one spring
    ds, ts = [], []
    for s in range(int(3.2 * period / eng.dt)):
        eng.advance(1)
        ds.append(eng.state.x[1, 0] - eng.state.x[0, 0] - 2 * R)
        ts.append((s + 1) * eng.dt)
    ds = np.array(ds)
    up = np.where((ds[:-1] < 0) & (ds[1:] >= 0))[0]  # upward zero crossings
    measured = np.diff(np.array(ts)[up]).mean()
    # symplectic Euler shifts the period by O((w dt)^2) ~ 1e-5 here
    assert measured == pytest.approx(period, rel=2e-3)


def test_bond_breaks_exactly_past_the_elastic_limit():
    limit = 0.01
    sc = undamped(**{"bonds.elastic_limit": limit})
    # 2 m/s apart: the spring alone would stop them at ~4 mm, far past 0.6 mm
    v = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    eng = pair(sc, v=v, dt=1e-5)
    l0 = eng.model.bonds.rest_length[0]
    for _ in range(10000):
        stretch = np.linalg.norm(eng.state.x[1] - eng.state.x[0]) - l0
        eng.advance(1)
        if stretch <= limit * l0:
            assert eng.state.intact[0], f"broke at strain {stretch / l0}"
        else:
            assert not eng.state.intact[0], f"held at strain {stretch / l0}"
            break
    else:
        raise AssertionError("the bond never reached its elastic limit")


def test_bond_breaks_in_shear_exactly_when_eq5_is_violated():
    cohesion_stress = 50.0  # [Pa] -> F_a = 50 (2r)^2 = 0.18 N
    sc = undamped(
        **{
            "bonds.shear_strength": cohesion_stress,
            "bonds.shear_scale": 1.0,
            "bonds.elastic_limit": 1.0,
        }
    )
    v = np.array(
        [[0, 0, -0.02], [0, 0, 0.02]]
    )  # slide tangentially (z) past each other
    eng = pair(sc, v=v, dt=1e-5)
    f_a = eng.constants.cohesion[0]
    assert f_a == pytest.approx(cohesion_stress * (2 * R) ** 2)
    broke = False
    for _ in range(20000):
        u_before = eng.state.shear[0].copy()
        eng.advance(1)
        if not eng.state.intact[0]:
            broke = True
            break
        fs = shear_stiffness(eng)[0] * np.linalg.norm(eng.state.shear[0])
        assert fs <= f_a * (1 + 1e-12)
    assert broke
    # the step that broke it took k_s |u_s| past F_a (normal force is tensile here)
    k_s = shear_stiffness(eng)[0]
    assert k_s * np.linalg.norm(u_before) <= f_a * (1 + 1e-12)


@pytest.mark.parametrize(
    "fn,lam,broken",
    [(-10.0, 0.5, False), (-1.0, 0.5, True), (10.0, 0.5, True), (-10.0, 0.0, True)],
)
def test_eq5_counts_only_compression(fn, lam, broken):
    # |F_s| = 5 N against F_a = 1 N + lambda |F_n| when compressive
    assert breaks_in_shear(5.0, fn, 1.0, lam) == broken
    assert breaks_in_shear.py_func(5.0, fn, 1.0, lam) == broken
    # the kernels' form compares squares: the same verdict
    assert breaks_in_shear_squared(25.0, fn, 1.0, lam) == broken


@pytest.mark.parametrize("angle", [1e-6, 1e-3, 0.3, 1.2])
def test_shear_spring_turns_into_the_new_plane_at_its_length(angle):
    """The spring, tangent to the old normal, ends tangent to the new one (the
    bond turned by ``angle``) with its length kept: the series branch for
    small turns (q < 1e-4) and the exact one beyond, to rounding."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        n_old = rng.normal(size=3)
        n_old /= np.linalg.norm(n_old)
        u = np.cross(n_old, rng.normal(size=3)) * 1e-4  # tangent, ~0.1 mm
        axis = np.cross(n_old, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        n = n_old * math.cos(angle) + np.cross(axis, n_old) * math.sin(angle)
        t = np.array(turn_into_plane(tuple(u), tuple(n)))
        assert abs(t @ n) <= 1e-12 * np.linalg.norm(u)
        assert np.linalg.norm(t) == pytest.approx(np.linalg.norm(u), rel=1e-12)


def test_tension_threshold_is_strict():
    assert not breaks_in_tension(0.01, 1.0, 0.01)
    assert breaks_in_tension(0.01 + 1e-12, 1.0, 0.01)


@pytest.mark.parametrize(
    "rho_i,rho_j,w_i,w_j",
    [(300, 300, 0, 0), (150, 450, 0.1, 0.0), (500, 100, 0.3, 0.5)],
)
def test_eq6_stiffness_uses_grams_per_cubic_centimetre(rho_i, rho_j, w_i, w_j):
    k = 2.0e4
    expected = k / (abs(rho_i - rho_j) / 1000.0 + 1.0) * (1.0 - (w_i + w_j) / 2.0)
    assert bond_stiffness(k, rho_i, rho_j, w_i, w_j) == pytest.approx(
        expected, rel=1e-14
    )


def test_bonds_built_with_eq6_and_shear_ratio():
    sc = undamped(**{"bonds.shear_ratio": 0.4})
    x = np.stack([FAR, FAR + [2 * R, 0, 0]])
    eng = make_engine(
        sc, x, gravity=False, density=[200.0, 400.0], moisture=[0.1, 0.05]
    )
    k_ij = 2.0e4 / (0.2 + 1.0) * (1.0 - 0.075)
    # k_n is stored in float32: rounded once, within 2^-24 (physics.constants);
    # k_s is a float64 product of it (one more rounding, 1.1e-16)
    assert eng.constants.k_n[0] == pytest.approx(k_ij, rel=2.0**-24)
    assert shear_stiffness(eng)[0] == pytest.approx(0.4 * k_ij, rel=2.0**-24 + 1e-15)


def test_broken_pair_never_bonds_again_and_repels_by_contact():
    sc = undamped(**{"bonds.elastic_limit": 0.001})
    v = np.array([[-0.5, 0, 0], [0.5, 0, 0]])
    eng = pair(sc, v=v, dt=1e-5)
    eng.advance(200)
    assert not eng.state.intact[0]
    # send them back into each other: contact pushes them apart again, no bond
    eng.state.v[:] = -eng.state.v
    eng.advance(2000)
    assert not eng.state.intact[0]
    assert eng.state.v[0, 0] < 0 < eng.state.v[1, 0]
