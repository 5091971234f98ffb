"""Scenes from given particle positions: for tests, studies and scripted setups."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from snowslide.config import Scenario
from snowslide.scene.assemble import Scene, build_model
from snowslide.scene.bonds import build_bonds
from snowslide.scene.roof import build_roof
from snowslide.state import State


def custom_scene(
    scenario: Scenario,
    x: ArrayLike,
    *,
    v: ArrayLike | None = None,
    omega: ArrayLike | None = None,
    radius: float | ArrayLike | None = None,
    density: float | ArrayLike = 300.0,
    moisture: float | ArrayLike = 0.0,
    mass: float | ArrayLike | None = None,
    bonded: bool = True,
) -> Scene:
    """A scene with particles at ``x`` (M, 3) [m] on the scenario's roof.

    Radius defaults to ``snowpack.radius``; mass to density x the hcp packing
    volume 4 sqrt(2) r^3 (DESIGN §2). Bonds follow Eq. (4) with the scenario's
    ``[bonds]`` (``bonded=False``: none).
    """
    scenario = scenario.resolved()
    x = np.array(np.atleast_2d(np.asarray(x, dtype=np.float64)))
    n = len(x)

    def full(value, default=0.0):
        if value is None:
            value = default
        return np.array(np.broadcast_to(np.asarray(value, np.float64), (n,)))

    def vec(value):
        if value is None:
            return np.zeros((n, 3))
        return np.array(np.broadcast_to(np.asarray(value, np.float64), (n, 3)))

    r = full(radius, scenario.snowpack.radius)
    rho = full(density)
    m = full(mass, 0.0) if mass is not None else rho * 4.0 * np.sqrt(2.0) * r**3
    w = full(moisture)
    rng = np.random.default_rng(scenario.simulation.seed)
    bonds = build_bonds(scenario.bonds, x, r, rng)
    if not bonded:
        bonds = bonds.subset(np.zeros(bonds.n, dtype=np.bool_), n)
    model = build_model(scenario, r, m, bonds, build_roof(scenario.roof))
    state = State.at_rest(x, rho, w, bonds.rest_length, v=vec(v), omega=vec(omega))
    return Scene(scenario=scenario, model=model, state=state)
