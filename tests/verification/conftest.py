"""Shared set-ups for the analytic physics checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.constants import GRAVITY as G  # noqa: F401  (for the tests)
from snowslide.scene.custom import custom_scene
from snowslide.simulate import Engine


def make_engine(scenario: Scenario, x, dt: float = 1e-4, gravity: bool = True, **kw):
    """An Engine over particles at ``x`` with the scenario's laws and step ``dt``."""
    scene = custom_scene(scenario, x, **kw)
    model = scene.model if gravity else dataclasses.replace(scene.model, gravity=0.0)
    return Engine(model, scene.state, dt)


def arrays(eng: Engine) -> dict[str, np.ndarray]:
    """Every array of an engine by its old flat name: State, Model, bonds, the
    law constants and the kernels' scratch (force, load_j, ...)."""
    m = eng.model
    return {
        **eng.state.arrays(),
        "mass": m.mass,
        "radius": m.radius,
        "inertia": m.inertia,
        "bond_i": m.bonds.i,
        "bond_j": m.bonds.j,
        "rest_length": m.bonds.rest_length,
        **eng.constants._asdict(),
        **eng.work,
    }


@pytest.fixture
def free_space() -> Scenario:
    """Default laws; tests place particles far from roof and ground (z ~ 50 m)."""
    return Scenario()


def lattice_block(nx: int, ny: int, nz: int, r: float, centre) -> np.ndarray:
    """A simple cubic block of touching particles, spacing 2 r, around ``centre``."""
    g = (
        np.stack(
            np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"),
            axis=-1,
        )
        .reshape(-1, 3)
        .astype(float)
    )
    g -= g.mean(axis=0)
    return np.asarray(centre, float) + 2.0 * r * g


def shear_stiffness(eng: Engine) -> np.ndarray:
    """k_s of every bond: the kernels derive it as ``bonds.shear_ratio`` k_n,
    in float64 from the stored float32 k_n."""
    return eng.model.bond_law.shear_ratio * eng.constants.k_n.astype(float)
