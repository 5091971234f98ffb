"""A built-in roof's house (DESIGN §6): its walls as faces of the run's
geometry, where they stand, the solid they enclose, the distances the hazard
figures take from them, their surfaces and the drawing."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from snowslide.analysis.hazard import RoofInfo
from snowslide.config import Scenario
from snowslide.config.materials import WALL
from snowslide.errors import ScenarioError
from snowslide.io.geometry import load_geometry
from snowslide.physics.roof import nearest_on_face
from snowslide.roof.eaves import eaves, wall_setbacks
from snowslide.roof.faces import WALL_FOOTING, WALL_GAP, planar_roof
from snowslide.scene.build import build_scene

PITCH, LENGTH, WIDTH, EAVE, OVER = 40.0, 3.0, 5.0, 3.0, 0.5
T = math.tan(math.radians(PITCH))
RUN = LENGTH * math.cos(math.radians(PITCH))  # eave to ridge in plan


@pytest.mark.parametrize("shape", ["shed", "gable"])
def test_the_walls_stand_the_overhang_in_from_every_edge_up_to_the_roof(shape):
    roof = planar_roof(shape, PITCH, LENGTH, WIDTH, EAVE, overhang=OVER)
    walls = roof.wall_faces
    assert len(roof.roof_faces) == (1 if shape == "shed" else 2) and len(walls) == 4
    assert set(roof.group_material[roof.face_group[walls]]) == {"wall"}
    assert np.allclose(roof.origin[walls, 2], -WALL_FOOTING)  # footed in the ground
    assert np.allclose(roof.up[walls], [0.0, 0.0, 1.0])  # upright
    back = -(2.0 if shape == "gable" else 1.0) * RUN
    front, rear, left, right = walls
    assert roof.origin[front, 1] == pytest.approx(-OVER)
    assert roof.origin[rear, 1] == pytest.approx(back + OVER)
    assert roof.origin[left, 0] == pytest.approx(-WIDTH / 2 + OVER)
    assert roof.origin[right, 0] == pytest.approx(WIDTH / 2 - OVER)
    # each eave wall's top is the roof's height over it, less the deck
    top = roof.origin[walls, 2] + roof.length[walls]
    assert top[0] == pytest.approx(EAVE + OVER * T - WALL_GAP)
    rise = OVER if shape == "gable" else RUN - OVER
    assert top[1] == pytest.approx(EAVE + rise * T - WALL_GAP)
    # the outline on the ground closes: four feet, corner to corner
    feet = roof.wall_lines()
    corners = {tuple(np.round(p, 9)) for p in feet.reshape(-1, 2)}
    assert len(feet) == 4 and len(corners) == 4
    # a built-in roof's eaves are its roof faces' only
    assert len(roof.eave_segments) == len(roof.roof_faces)


def test_the_solid_is_behind_the_walls_under_the_roof():
    roof = planar_roof("gable", PITCH, LENGTH, WIDTH, EAVE, overhang=OVER)
    ridge_z = EAVE + RUN * T
    points = np.array([
        [0.0, -RUN, ridge_z - 0.1],  # under the ridge
        [0.0, -OVER - 0.01, 0.5],  # just behind the front wall
        [0.0, -OVER + 0.01, 0.5],  # just in front of it
        [0.0, -RUN, ridge_z + 0.1],  # over the ridge
        [WIDTH / 2 - OVER + 0.01, -RUN, 1.0],  # past an end wall
        [0.0, -RUN, -0.1],  # under the ground
    ])  # fmt: skip
    assert roof.inside_house(points).tolist() == [True, True, False, False, False,
                                                  False]  # fmt: skip
    bare = planar_roof("shed", PITCH, LENGTH, WIDTH, EAVE)  # no walls: no solid
    assert not bare.inside_house(points).any()


def test_no_snow_on_the_roof_touches_a_wall():
    """The walls stop WALL_GAP under the roof's plane, so no particle lying
    on the roof is within its radius of a wall's top edge (it would tie with
    the roof for its contact)."""
    scene = build_scene(Scenario.default())
    roof, x, r = scene.model.roof, scene.state.x, scene.model.radius
    assert len(roof.wall_faces) == 4
    for f in roof.wall_faces:
        d = [nearest_on_face(p, roof.origin[f], roof.up[f], roof.across[f],
                             roof.normal[f], roof.length[f], roof.width[f]).distance
             for p in x]  # fmt: skip
        assert min(np.array(d) - r) > 0.0
        assert np.allclose(_distance_to_face(roof, f, x), d)  # the helper below


def test_the_walls_take_the_wall_surface():
    model = build_scene(Scenario.default()).model
    walls = model.roof.wall_faces
    for key, value in WALL.items():
        assert np.all(getattr(model.surfaces, key)[walls] == value)
    assert model.surfaces.freeze[0] > 0.0  # the roof keeps its own


@pytest.mark.parametrize("shape", ["shed", "gable"])
def test_throw_from_the_wall_adds_the_overhang_on_each_side(shape):
    roof = planar_roof(shape, PITCH, LENGTH, WIDTH, EAVE, overhang=OVER)
    assert np.allclose(wall_setbacks(roof, eaves(roof)), OVER)
    bare = planar_roof(shape, PITCH, LENGTH, WIDTH, EAVE)
    assert np.isnan(wall_setbacks(bare, eaves(bare))).all()
    info = RoofInfo(
        eaves=((0.0, 1.0),) + (((-2 * RUN, -1.0),) if shape == "gable" else ()),
        ridge_y=-RUN, width=WIDTH, eave_height=EAVE, pitch_deg=PITCH,
        mu_kinetic=0.3, setbacks=(OVER, 0.8) if shape == "gable" else (OVER,),
    )  # fmt: skip
    y = np.array([1.0, 2.5] + ([-2 * RUN - 1.5] if shape == "gable" else []))
    expect = [1.5, 3.0] + ([2.3] if shape == "gable" else [])
    assert np.allclose(info.throw_from_wall_xy(np.zeros_like(y), y), expect)


def test_a_mesh_house_measures_from_its_own_walls():
    from mesh_helpers import example_geometry

    roof = example_geometry("standing_seam")
    lines = eaves(roof)
    back = wall_setbacks(roof, lines)
    assert np.all(np.isfinite(back)) and np.all(back >= 0.0)
    assert back[lines.main()] > 0.0  # the eave overhangs its wall


def test_a_house_that_does_not_fit_and_a_cold_eave_without_one_are_one_line_errors():
    small = Scenario().with_overrides({"roof.width": 1.0, "roof.length": 2.0})
    with pytest.raises(ScenarioError, match=r"roof.overhang = 0.5 m .*roof.walls"):
        build_scene(small)
    with pytest.raises(ScenarioError, match="roof.cold_eave = 'overhang'"):
        Scenario().with_overrides({"roof.walls": False, "roof.cold_eave": "overhang"})
    sc = Scenario().with_overrides({"roof.cold_eave": "overhang", "roof.overhang": 0.4})
    assert sc.resolved().roof.cold_eave == pytest.approx(
        0.4 / math.cos(math.radians(sc.roof.pitch_deg)), abs=1e-6
    )


def test_old_run_folders_read_without_walls_and_new_ones_with(tmp_path):
    """A run folder with no geometry.npz takes its roof from scenario.toml: one
    from before the house had no walls (no roof.walls key); one of today's
    names them."""
    old = tmp_path / "old"
    old.mkdir()
    (old / "scenario.toml").write_text(
        '[roof]\nshape = "shed"\npitch_deg = 40.0\nlength = 3.0\nwidth = 5.0\n'
        "eave_height = 3.0\n"
    )
    assert len(load_geometry(old).wall_faces) == 0
    new = tmp_path / "new"
    new.mkdir()
    (new / "scenario.toml").write_text(
        Scenario().with_overrides({"roof.length": 3.0, "roof.width": 5.0}).to_toml()
    )
    assert len(load_geometry(new).wall_faces) == 4


def test_the_drawn_house_is_the_solid_its_walls_enclose():
    from snowslide.render.house import house_text

    roof = planar_roof("gable", PITCH, LENGTH, WIDTH, EAVE, overhang=OVER)
    text = house_text(roof)
    body = re.search(r"intersection \{\n  box \{ <([^>]*)>, <([^>]*)> \}", text)
    lo, hi = (np.array([float(v) for v in g.split(",")]) for g in body.groups())
    assert np.allclose(lo, [-WIDTH / 2 + OVER, -2 * RUN + OVER, 0.0], atol=1e-5)
    assert np.allclose(hi[:2], [WIDTH / 2 - OVER, -OVER], atol=1e-5)


def test_the_default_scene_is_a_whole_house_under_snow_on_both_faces():
    """The default scene is the house issue 34 asks for: 8-10 m along the
    eave, 6-8 m deep, eaves at 3-5 m, a 35-45 degree metal roof, 0.3-0.5 m of
    snow on both faces, one pack bonded across the ridge, none of it on a
    wall."""
    from pathlib import Path

    from snowslide.simulate.slow import fragments

    path = Path(__file__).resolve().parents[2] / "scenarios" / "default.toml"
    assert Scenario.from_toml(path) == Scenario.default()
    scene = build_scene(Scenario.default())
    roof, x = scene.model.roof, scene.state.x
    feet = roof.wall_lines().reshape(-1, 2)
    along, deep = np.ptp(feet[:, 0]), np.ptp(feet[:, 1])
    assert 8.0 <= along <= 10.0 and 6.0 <= deep <= 8.0
    assert 3.0 <= roof.eave_height <= 5.0
    pitch = math.degrees(math.asin(roof.up[0, 2]))
    assert 35.0 <= pitch <= 45.0 and roof.is_gable
    face0 = roof.below_ridge(x, 0)
    assert 0.4 < face0.mean() < 0.6  # both faces
    top = (x - roof.origin[0]) @ roof.normal[0] + scene.model.radius
    assert 0.3 <= float(np.max(top[face0])) <= 0.5  # the pack's depth on face 0
    b = scene.model.bonds
    assert fragments(len(x), b.i, b.j, scene.state.intact).max() == 0  # one pack
    r = scene.model.radius
    for f in roof.wall_faces:
        assert np.min(_distance_to_face(roof, f, x) - r) > 0.0


def _distance_to_face(roof, f, x):
    """(N,) distance [m] of centres to face f as a thin finite plate."""
    loc = roof.local(f, x)
    a = np.clip(loc[:, 0], 0.0, roof.width[f])
    s = np.clip(loc[:, 1], 0.0, roof.length[f])
    return np.linalg.norm(loc - np.column_stack([a, s, np.zeros(len(x))]), axis=1)


@pytest.mark.parametrize(("material", "look"), [("metal", "RoofMetal"),
                                                 ("asphalt_shingle", "RoofShingle"),
                                                 ("roof", "RoofMetal")])  # fmt: skip
def test_a_built_in_roof_is_drawn_in_its_material(material, look):
    """The geometry names the built-in roof's material, so the render, the
    preview and the exports draw a shingle roof as shingles; a run from
    before it was named ("roof") keeps the metal it was drawn in."""
    from snowslide.render.house import house_text

    roof = planar_roof("gable", PITCH, LENGTH, WIDTH, EAVE, overhang=OVER,
                       material=material)  # fmt: skip
    assert list(roof.group_material[roof.roof_faces]) == [material] * 2
    text = house_text(roof)
    assert text.count(f"texture {{ {look} }}") == 2
    if look != "RoofMetal":  # the scene declares RoofMetal; others here, once
        assert text.count(f"#declare {look} =") == 1
    overrides = {} if material == "roof" else {"roof.material": material}
    built = build_scene(Scenario().with_overrides(overrides)).model.roof
    assert built.group_material[0] == ("metal" if material == "roof" else material)
