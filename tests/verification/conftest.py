"""Shared set-ups for the analytic physics checks."""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.scene.custom import custom_scene
from snowslide.simulate import Engine

G = 9.81  # [m/s^2]


def make_engine(scenario: Scenario, x, dt: float = 1e-4, gravity: bool = True, **kw):
    """An Engine over particles at ``x`` with the scenario's laws and step ``dt``."""
    from snowslide.kernels import step as ks

    scene = custom_scene(scenario, x, **kw)
    engine = Engine.from_scene(scene, dt)
    if not gravity:
        engine.params[ks.P_GZ] = 0.0
    return engine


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
    """k_s of every bond: the kernels derive it as ``bonds.shear_ratio`` k_n."""
    return eng.scene.scenario.bonds.shear_ratio * eng.arrays["k_n"]
