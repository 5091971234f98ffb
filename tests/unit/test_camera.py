"""The default camera of the built-in houses (issue 34): a three-quarter view
from in front of the main eave and to one side, a little above it, that holds
the eave where the snow leaves and the ground where it lands."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.render.camera import default_camera, landing_reach
from snowslide.scene.roof import build_roof

W, H = 1280, 720  # [px] the default image

HOUSES = {
    "default": {},
    "gable": {"roof.shape": "gable", "roof.width": 9.0, "roof.length": 4.5,
              "roof.eave_height": 3.5},
    "tall_shed": {"roof.shape": "shed", "roof.width": 4.2, "roof.length": 4.2,
                  "roof.eave_height": 5.5},
    "steep_wide_gable": {"roof.shape": "gable", "roof.pitch_deg": 45.0,
                         "roof.width": 10.0, "roof.length": 5.0,
                         "roof.eave_height": 5.0},
}  # fmt: skip


def roof_of(overrides):
    return build_roof(Scenario().with_overrides(overrides).resolved().roof)


def frictionless_throw(pitch_deg: float, slope: float, eave_z: float) -> float:
    """[m] in front of the eave: a point slides ``slope`` m from rest without
    friction, then flies from the eave to the ground (written from energy and
    the fall's quadratic, independently of the camera's code)."""
    th = math.radians(pitch_deg)
    speed = math.sqrt(2.0 * 9.81 * slope * math.sin(th))
    # z(t) = eave_z - speed sin(th) t - g t^2 / 2 = 0
    roots = np.roots([-0.5 * 9.81, -speed * math.sin(th), eave_z])
    return speed * math.cos(th) * float(roots.max())


@pytest.mark.parametrize("name", HOUSES)
def test_three_quarter_view_holds_the_eave_and_the_landing_ground(name):
    roof = roof_of(HOUSES[name])
    resolved = Scenario().with_overrides(HOUSES[name]).resolved().roof
    cam = default_camera(roof, aspect=W / H)
    f = int(roof.roof_faces[0])
    eave_z = float(roof.origin[f, 2])
    ends = np.array([roof.origin[f], roof.origin[f] + roof.width[f] * roof.across[f]])
    np.testing.assert_allclose(ends[:, 1:], [[0.0, eave_z]] * 2, atol=1e-9)
    reach = frictionless_throw(resolved.pitch_deg, resolved.length, eave_z)
    assert landing_reach(roof) == pytest.approx(max(reach, 0.45 * eave_z))
    x0, x1 = ends[:, 0]
    landing = np.array([[x, y, 0.0] for x in (x0, x1) for y in (0.0, reach)])
    for pts in (ends, landing):
        pix, depth = cam.project(pts, W, H)
        assert (depth > 0).all()
        assert ((pix >= 0) & (pix <= [W, H])).all(), (name, pix)
    # in plan: in front of the eave (+y) and 25-55 degrees off the house's
    # axis (the eave's normal, y), toward +x
    loc, aim = np.asarray(cam.location), np.asarray(cam.look_at)
    plan = loc[:2] - aim[:2]
    off_axis = math.degrees(math.atan2(plan[0], plan[1]))
    assert 25.0 <= off_axis <= 55.0
    assert loc[1] > reach  # beyond the landing ground, looking back at the eave
    # a little above the eave: its snow shows, not only its edge
    assert eave_z < loc[2] < 1.5 * eave_z
    # the eave is nearer the camera than the ridge: the face is seen
    ridge = roof.origin[f] + roof.length[f] * roof.up[f]
    assert cam.project(ends, W, H)[1].max() < cam.project(ridge[None], W, H)[1][0]


def test_the_eave_fills_a_fair_part_of_the_frame():
    """Framed as close as the house and the landing ground allow: the eave
    line spans at least a quarter of the image's width."""
    roof = roof_of(HOUSES["gable"])
    cam = default_camera(roof, aspect=W / H)
    f = int(roof.roof_faces[0])
    ends = np.array([roof.origin[f], roof.origin[f] + roof.width[f] * roof.across[f]])
    pix, _ = cam.project(ends, W, H)
    assert abs(pix[1, 0] - pix[0, 0]) > W / 4
