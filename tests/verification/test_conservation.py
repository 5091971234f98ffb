"""A free bonded block: energy, linear and angular momentum; rigid rotation."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import G, arrays, lattice_block, make_engine, shear_stiffness
from snowslide.config import Scenario

R = 0.03


def block_engine(v=None, omega=None, dt=2e-5, gravity=True):
    sc = Scenario().with_overrides(
        {
            "bonds.damping_ratio": 0.0,
            "bonds.elastic_limit": 1.0,
            "bonds.shear_scale": 100.0,
            "bonds.extension": 1.5,
        }
    )
    x = lattice_block(3, 3, 2, R, (0.0, 20.0, 50.0))
    return make_engine(sc, x, v=v, omega=omega, dt=dt, gravity=gravity, density=300.0)


def energies(eng):
    a = arrays(eng)
    ke = 0.5 * np.sum(a["mass"] * np.sum(a["v"] ** 2, axis=1))
    ke += 0.5 * np.sum(a["inertia"] * np.sum(a["omega"] ** 2, axis=1))
    d = np.linalg.norm(a["x"][a["bond_j"]] - a["x"][a["bond_i"]], axis=1)
    elastic = 0.5 * np.sum(a["k_n"] * (d - a["rest_length"]) ** 2)
    elastic += 0.5 * np.sum(shear_stiffness(eng) * np.sum(a["shear"] ** 2, axis=1))
    pe = np.sum(a["mass"] * G * a["x"][:, 2])
    return ke + elastic + pe, ke


def angular_momentum(eng):
    a = arrays(eng)
    c = np.average(a["x"], axis=0, weights=a["mass"])
    vc = np.average(a["v"], axis=0, weights=a["mass"])
    orb = np.cross(a["x"] - c, (a["v"] - vc) * a["mass"][:, None]).sum(axis=0)
    return orb + (a["inertia"][:, None] * a["omega"]).sum(axis=0)


def test_undamped_block_conserves_energy_and_momenta():
    rng = np.random.default_rng(1)
    n = 18
    v = rng.normal(0, 0.05, (n, 3)) + [0.3, 0.0, 0.0]  # vibrating, drifting block
    omega = rng.normal(0, 1.0, (n, 3))
    eng = block_engine(v=v, omega=omega)
    assert eng.state.intact.all() and len(eng.state.intact) > 20
    e0, ke0 = energies(eng)
    p0 = (eng.model.mass[:, None] * eng.state.v).sum(axis=0)
    l0 = angular_momentum(eng)
    steps = 5000  # 0.1 s, ~10 periods of the stiffest mode
    eng.advance(steps)
    e1, _ = energies(eng)
    t = steps * eng.dt
    m = eng.model.mass.sum()
    p1 = (eng.model.mass[:, None] * eng.state.v).sum(axis=0)
    assert eng.state.intact.all()
    # symplectic Euler: bounded energy error of order (w dt) x vibration energy
    assert abs(e1 - e0) < 0.02 * ke0
    # bond forces cancel pairwise; only gravity changes the momentum
    assert p1 == pytest.approx(p0 + m * np.array([0, 0, -G]) * t, abs=1e-10)
    # bond torques balance (lever arms sum to the bond length): L about the centre
    assert angular_momentum(eng) == pytest.approx(
        l0, abs=1e-5 * np.linalg.norm(l0) + 1e-12
    )


def test_rigid_rotation_produces_no_bond_force():
    omega = np.array([0.3, -1.2, 2.0])  # [rad/s]
    x = lattice_block(3, 3, 2, R, (0.0, 20.0, 50.0))
    c = x.mean(axis=0)
    v = np.cross(omega, x - c)
    eng = block_engine(v=v, omega=np.broadcast_to(omega, x.shape).copy(), gravity=False)
    eng.advance(1)
    a = arrays(eng)
    scale = a["k_n"].max() * R  # a force of 1 r of stretch
    assert np.abs(a["load_j"][:, :3]).max() < 1e-9 * scale
    assert np.abs(a["shear"]).max() < 1e-12
