"""A gable's two packs (snowpack.faces = "all"): laid on both faces, cut at
the ridge's vertical plane and bonded across it (DESIGN §4: snow anchored
over the ridge holds in tension)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from snowslide.config import Scenario
from snowslide.errors import ScenarioError
from snowslide.scene import build_scene
from snowslide.scene.snowpack import RIDGE_CLEARANCE

R, LENGTH, PITCH = 0.06, 2.0, 40.0
GABLE = {
    "roof.shape": "gable", "roof.length": LENGTH, "roof.width": 1.0,
    "roof.walls": False, "roof.pitch_deg": PITCH, "snowpack.nx": 8, "snowpack.ny": 22,
    "snowpack.nz": 3, "snowpack.radius": R, "snowpack.eave_gap": 0.1,
}  # fmt: skip


def _scene(**extra):
    return build_scene(Scenario().with_overrides({**GABLE, **extra}))


def test_both_faces_carry_snow_bonded_across_the_ridge():
    scene = _scene(**{"snowpack.faces": "all"})
    x, b = scene.state.x, scene.model.bonds
    y_ridge = -LENGTH * np.cos(np.radians(PITCH))
    second = x[:, 1] < y_ridge  # past the ridge's vertical plane: face 1's side
    # the two packs mirror each other (the cut and the ridge's overlaps aside)
    assert abs(int(second.sum()) - int((~second).sum())) <= 0.1 * len(x)
    across = second[b.i] != second[b.j]
    # every column along the eave (nx = 8 rows of 2r) is tied over the ridge
    assert across.sum() >= 8
    d = np.linalg.norm(x[b.j[across]] - x[b.i[across]], axis=1)
    assert d.max() <= 1.1 * 2 * R + 1e-12  # Eq. (4): d <= c (r_i + r_j)
    nearest = cKDTree(x).query(x, k=2)[0][:, 1]
    assert nearest.min() >= RIDGE_CLEARANCE * R  # no pair crushed at the ridge
    # nothing lies above the roof's top by more than the snow's depth
    top = float(scene.model.roof.origin[0, 2] + LENGTH * np.sin(np.radians(PITCH)))
    assert x[:, 2].max() <= top + 3 * 2 * R


def test_one_face_is_as_before_and_refuses_a_pack_past_the_ridge():
    one = _scene(**{"snowpack.ny": 15})
    assert (one.state.x[:, 1] > -LENGTH * np.cos(np.radians(PITCH))).all()
    with pytest.raises(ScenarioError, match="past the ridge"):
        _scene()  # ny = 22 rows reach past the ridge of a one-face pack
