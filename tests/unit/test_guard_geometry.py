"""Snow-guard plates on the roof faces, and the guard law (DESIGN §11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snowslide.config import Scenario, ScenarioError
from snowslide.io.guards import load_guards, write_guards
from snowslide.physics.guards import guard_force
from snowslide.physics.roof import nearest_on_face
from snowslide.roof.faces import RoofGeometry, planar_roof
from snowslide.roof.guards import GuardSet
from snowslide.scene.guards import build_guards


def _guards(shape: str = "shed", *tables: dict) -> tuple[GuardSet, RoofGeometry]:
    s = Scenario.from_dict(
        {"roof": {"shape": shape, "length": 2.0, "width": 3.0},
         "guards": list(tables)}
    ).resolved()  # fmt: skip
    roof = planar_roof(shape, 40.0, 2.0, 3.0, 3.0)
    return build_guards(s.guards, roof), roof


def test_no_guards_make_an_empty_set() -> None:
    g, _ = _guards()
    assert g.n == 0 and g.n_plates == 0
    assert g.plate_origin.shape == (0, 3)


def test_rail_stands_on_the_face_across_its_width() -> None:
    g, roof = _guards("shed", {"kind": "rail", "slope_distance": 0.7})
    assert (g.n, g.n_plates) == (1, 1)
    local = roof.local(0, g.plate_corners(0))  # (across, up-slope, height)
    np.testing.assert_allclose(local[:, 0], [0.0, 3.0, 3.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(local[:, 1], 0.7, atol=1e-12)  # one slope line
    np.testing.assert_allclose(local[:, 2], [0.0, 0.0, 0.15, 0.15], atol=1e-12)
    # its normal points up the slope; its height along the face's normal
    np.testing.assert_allclose(g.plate_normal[0], roof.up[0])
    np.testing.assert_allclose(g.plate_up[0], roof.normal[0])
    np.testing.assert_allclose(g.downslope[0], -roof.up[0])


def test_pads_are_spaced_and_centred_along_the_eave() -> None:
    g, roof = _guards("shed", {"kind": "pad", "slope_distance": 0.4})
    # 3 m wide: pads of 0.15 m every 0.5 m -> floor((3 - 0.15) / 0.5) + 1 = 6
    assert (g.n, g.n_plates) == (1, 6)
    starts = roof.local(0, g.plate_origin)[:, 0]
    centres = starts + 0.5 * g.plate_width
    np.testing.assert_allclose(np.diff(centres), 0.5)
    assert centres.mean() == pytest.approx(1.5)  # centred on the face
    np.testing.assert_allclose(g.plate_width, 0.15)
    np.testing.assert_allclose(g.plate_length, 0.08)  # the pad's default height
    assert np.all(g.plate_guard == 0)


def test_a_gable_entry_makes_one_guard_per_face() -> None:
    g, roof = _guards("gable", {"kind": "fence", "slope_distance": 0.5},
                      {"slope_distance": 1.0, "surface": "face1"})  # fmt: skip
    assert list(g.face) == [0, 1, 1] and list(g.entry) == [0, 0, 1]
    assert list(g.kind) == ["fence", "fence", "rail"]
    for p in range(g.n_plates):
        f = g.face[g.plate_guard[p]]
        loc = roof.local(f, g.plate_corners(p))
        np.testing.assert_allclose(loc[:, 1], g.slope_distance[g.plate_guard[p]])
        assert loc[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(g.height, [0.4, 0.4, 0.15])


def test_unknown_surface_of_a_roof_is_a_one_line_error() -> None:
    s = Scenario.from_dict({"guards": [{"surface": "face0"}]}).resolved()
    roof = planar_roof("shed", 40.0, 2.0, 3.0, 3.0)
    bad = s.guards[0].model_copy(update={"surface": "north"})
    with pytest.raises(ScenarioError, match=r"guards\[0\]\.surface = 'north'"):
        build_guards((bad,), roof)
    far = s.guards[0].model_copy(update={"slope_distance": 2.5})
    with pytest.raises(ScenarioError, match=r"guards\[0\]\.slope_distance = 2\.5"):
        build_guards((far,), roof)


def test_guards_file_round_trips(tmp_path) -> None:
    g, _ = _guards("gable", {"kind": "pad", "slope_distance": 0.5,
                             "capacity_n": 300.0})  # fmt: skip
    write_guards(tmp_path, g)
    back = load_guards(tmp_path)
    for name, value in g.arrays().items():
        np.testing.assert_array_equal(getattr(back, name), value)
    write_guards(tmp_path, GuardSet.empty())  # a run without guards: no file
    assert load_guards(tmp_path).n == 0


@pytest.mark.parametrize("law", [guard_force, guard_force.py_func])
def test_guard_pushes_along_its_normal_and_never_pulls(law) -> None:
    g, roof = _guards("shed", {"kind": "rail", "slope_distance": 0.7})
    r, m, k, zeta = 0.04, 0.1, 2.0e4, 0.7
    plate = (tuple(g.plate_origin[0]), tuple(g.plate_up[0]),
             tuple(g.plate_across[0]), tuple(g.plate_normal[0]),
             g.plate_length[0], g.plate_width[0])  # fmt: skip
    # a centre 3 cm up the slope of the rail, 5 cm above the roof, at rest
    p = tuple(roof.world(0, np.array([[1.0, 0.7 + 0.03, 0.05]]))[0])
    pt = nearest_on_face(p, *plate)
    assert pt.inside and pt.distance == pytest.approx(0.03)
    f = np.array(law(pt, (0.0, 0.0, 0.0), r, m, k, zeta))
    np.testing.assert_allclose(f, k * (r - 0.03) * roof.up[0], rtol=1e-12)
    # moving away fast: the dashpot would pull; the contact never does
    away = tuple(10.0 * roof.up[0])  # eta v = 626 N > k overlap = 200 N
    assert np.all(np.array(law(pt, away, r, m, k, zeta)) == 0.0)
    # over the rail's top edge, out of reach: no force
    q = tuple(roof.world(0, np.array([[1.0, 0.7, 0.15 + 0.05]]))[0])
    assert law(nearest_on_face(q, *plate), (0.0, 0.0, 0.0), r, m, k, zeta) == (
        0.0, 0.0, 0.0)  # fmt: skip
    assert math.isfinite(pt.distance)


def test_render_draws_one_thin_box_per_plate_on_the_roof() -> None:
    from snowslide.render.povray import GUARD_THICKNESS, guards_text

    assert guards_text(GuardSet.empty()) == ""
    g, roof = _guards("shed", {"kind": "pad", "slope_distance": 0.4})
    text = guards_text(g)
    assert text.count("box {") == g.n_plates == 6
    assert text.count("texture { GuardMetal }") == 6
    # the first box's matrix maps its local corners onto the plate's corners
    first = text.split("box {")[1]
    m = np.array([float(v) for v in first.split("matrix <")[1].split(">")[0]
                  .split(",")]).reshape(4, 3)  # fmt: skip
    lo, hi = (0.0, -GUARD_THICKNESS, 0.0), (g.plate_width[0], 0.0, g.plate_length[0])
    for local, corner in ((lo, 0), ((hi[0], 0.0, hi[2]), 2)):
        world = m[3] + local[0] * m[0] + local[1] * m[1] + local[2] * m[2]
        if corner == 0:  # the base corner, a plate's thickness down the slope
            world = world + GUARD_THICKNESS * roof.up[0]
        np.testing.assert_allclose(world, g.plate_corners(0)[corner], atol=1e-5)


def test_info_has_a_line_per_guard() -> None:
    from snowslide.runinfo import guard_lines

    g = {"guard": 0, "kind": "rail", "face": 1, "slope_distance_m": 0.7,
         "peak_force_n": 150.5, "rest_force_n": 0.0, "capacity_n": 150.0,
         "failed": True, "failed_t": 0.0435}  # fmt: skip
    (line,) = guard_lines({"guards": [g]})
    assert line == ("0: rail on face 1 at 0.70 m, peak 150.5 N, at rest 0.0 N, "
                    "capacity 150 N: FAILED at t = 0.043 s")  # fmt: skip
    held = dict(g, capacity_n=None, failed=False, failed_t=None)
    assert guard_lines({"guards": [held]})[0].endswith("capacity no limit: held")
    assert guard_lines({}) == []


def test_the_nearest_face_skips_only_faces_that_cannot_be_nearer() -> None:
    """kernels.surfaces.nearest_face skips a face whose plane is farther than
    the nearest face so far (a plate is never nearer than its plane): its
    choice and distance are those of every face tried in turn, for centres
    over the faces, past the eave and the ridge, and at the plane distance r
    itself, where a skip could first go wrong."""
    from snowslide.kernels.surfaces import Plates, nearest_face

    roof = planar_roof("gable", 40.0, 2.0, 3.0, 3.0)
    arrays = (roof.origin, roof.up, roof.across, roof.normal, roof.length,
              roof.width)  # fmt: skip
    r = 0.03
    rng = np.random.default_rng(11)
    ridge = roof.origin[0] + roof.length[0] * roof.up[0]
    points = np.concatenate([
        ridge + rng.normal(0.0, 0.03, (400, 3)),  # both faces within r
        roof.origin[0] + rng.normal(0.0, 0.03, (200, 3)),  # the eave's corner
        roof.origin[0] + rng.uniform(0.0, 3.0, (200, 1)) * roof.across[0]
        + rng.uniform(0.0, 2.0, (200, 1)) * roof.up[0]
        + rng.choice([-1.0, 1.0], (200, 1)) * r * roof.normal[0],  # at |h| = r
    ])  # fmt: skip
    hits = 0
    for p in points:
        p = tuple(p)
        best, dist = -1, r
        for fc in range(len(roof.length)):
            pt = nearest_on_face(p, *(a[fc] for a in arrays))
            if pt.distance < dist:
                best, dist = fc, pt.distance
        touch = nearest_face(p, r, Plates(*arrays))
        assert (touch.face, touch.point.distance) == (best, dist)
        hits += best >= 0
    assert 100 < hits < len(points)  # both outcomes seen
