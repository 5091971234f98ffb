"""The snow cover's dents drawn: the POV-Ray ground (render.povray,
render.pipeline) and the USD's /Run/Ground (io.usd), from synthetic runs
whose particles sink into the cover (analysis.dents)."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest
from PIL import Image

from mesh_helpers import frame, write_mesh_run
from snowslide.analysis.dents import dent_fields, dent_mesh
from snowslide.io.geometry import write_geometry
from snowslide.render import povray
from snowslide.render.camera import Camera, default_camera
from snowslide.roof.faces import planar_roof
from snowslide.surface import Mesh

R = 0.075  # [m]
PLANE = "plane { z, 0 texture { SnowCover } }\n"  # the flat ground's text
needs_povray = pytest.mark.skipif(
    shutil.which("povray") is None, reason="POV-Ray not installed"
)


def house():
    return planar_roof("gable", 40.0, 4.0, 3.0, 3.0, overhang=0.5)


def dented(centres, sunk=0.05):
    """The field of spheres at plan ``centres`` (P, 2) sunk ``sunk`` [m]."""
    c = np.asarray(centres, dtype=float)
    x = np.column_stack([c, np.full(len(c), R - sunk)])
    return dent_fields([(x, np.full(len(c), R))], [0])[0]


def test_without_dents_the_scene_is_the_old_one():
    roof = house()
    cam = default_camera(roof, aspect=4 / 3)
    with_ground = povray.scene_text(roof, cam, 4 / 3, "snow")
    assert with_ground.count(PLANE) == 1 and povray.ground_text("snow") == PLANE
    assert povray.ground_text("rigid") == "plane { z, 0 texture { Paving } }\n"
    without = povray.scene_text(roof, cam, 4 / 3, "snow", ground_in_scene=False)
    assert "plane { z, 0" not in without
    # the same scene but for its ground and its first comment
    old_body = with_ground.replace(PLANE, "").split("\n", 1)[1]
    assert without.split("\n", 2)[2] == old_body


def test_dented_ground_is_the_clipped_plane_and_the_cover_mesh():
    field = dented([(0.0, 5.0), (0.3, 5.1)])
    text = povray.ground_text("snow", field)
    assert text.count("plane {") == 1 and text.count("mesh2 {") == 1
    box = re.search(r"clipped_by \{ box \{ <(.*?)>, <(.*?)> inverse \} \}", text)
    assert box
    lo = np.array(box.group(1).split(","), float)
    hi = np.array(box.group(2).split(","), float)
    (x0, y0), (x1, y1) = field.corners
    # clipped half a cell inside the mesh's rectangle: they overlap, no gap
    np.testing.assert_allclose(lo[:2], [x0 + field.cell / 2, y0 + field.cell / 2])
    np.testing.assert_allclose(hi[:2], [x1 - field.cell / 2, y1 - field.cell / 2])
    n = int(re.search(r"vertex_vectors \{ (\d+),", text).group(1))
    assert n == len(dent_mesh(field).vertices)
    assert text.rstrip().endswith("texture { SnowCover }\n}")  # the cover's look


def _render(tmp_path, ground: str, name: str, size=(64, 48)) -> np.ndarray:
    roof = house()
    cam = Camera((0.0, 4.0, 1.2), (0.0, 5.0, 0.0), 30.0)  # down onto the dent
    folder = tmp_path / name
    folder.mkdir()
    povray.write_scene(folder, roof, cam, size[0] / size[1], "snow",
                       ground_in_scene=False)  # fmt: skip
    png = folder / "frame.png"
    text = povray.frame_text(Mesh.empty(), None, ground)
    povray.render_pov(text, png, *size, povray.find_povray(), antialias=0)
    return np.asarray(Image.open(png).convert("L"), dtype=float) / 255.0


@needs_povray
def test_povray_draws_the_dent(tmp_path):
    flat = _render(tmp_path, povray.ground_text("snow"), "flat")
    field = dented([(0.0, 5.0), (0.12, 5.05), (-0.1, 4.95)], sunk=0.06)
    dent = _render(tmp_path, povray.ground_text("snow", field), "dent")
    changed = np.abs(dent - flat) > 0.05
    assert 0.005 < changed.mean() < 0.5  # the dent, not the whole ground
    rows, cols = np.nonzero(changed)
    assert abs(cols.mean() - 32) < 10  # round the point looked at
    # beyond the dents the two grounds are the same snow
    assert np.abs(dent - flat)[:4].max() < 0.02


def _sinking_run(tmp_path, ground="snow"):
    """A run of three particles beside the house: in the air, sunk 3 cm into
    the cover, lifted off again."""
    roof = house()
    c = np.array([[0.0, 5.0], [0.2, 5.0], [0.1, 5.2]])
    frames = [frame(0.1 * k, np.column_stack([c, np.full(3, z)]), roof, radius=R)
              for k, z in enumerate([1.0, R - 0.03, 1.0])]  # fmt: skip
    run = write_mesh_run(tmp_path / ground, roof, frames)
    write_geometry(run, roof, ground=ground)
    return run


@needs_povray
@pytest.mark.parametrize("ground", ["snow", "rigid"])
def test_the_render_moves_a_dented_ground_into_its_frames(tmp_path, ground):
    from snowslide.render.pipeline import render_run

    run = _sinking_run(tmp_path, ground)
    res = render_run(run, width=48, height=36, workers=1, max_frames=0)
    assert len(res.frames) == 3 and all(p.exists() for p in res.frames)
    scene = (run / "render" / povray.SCENE_INC).read_text()
    assert ("plane { z, 0" in scene) is (ground == "rigid")  # rigid: no dents


def _ground(run):
    """(the stage, kept open while its prims are read; its /Run/Ground)."""
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(str(run / "snow.usdc"))
    return stage, UsdGeom.Mesh(stage.GetPrimAtPath("/Run/Ground"))


def test_the_usd_ground_takes_the_dents_as_time_samples(tmp_path):
    pytest.importorskip("pxr")
    from snowslide.cli import main

    run = _sinking_run(tmp_path)
    assert main(["export", str(run), "--format", "usd", "--no-surface",
                 "--quiet"]) == 0  # fmt: skip
    _stage, mesh = _ground(run)
    points = mesh.GetPointsAttr()
    assert points.GetTimeSamples() == [0.0, 1.0]  # flat, then dented
    low = [float(np.array(points.Get(t))[:, 2].min()) for t in (0, 1, 2)]
    assert low == pytest.approx([0.0, -0.03, -0.03], abs=1e-6)  # it stays
    assert mesh.GetNormalsAttr().GetTimeSamples() == [0.0, 1.0]
    counts = np.array(mesh.GetFaceVertexCountsAttr().Get())
    indices = np.array(mesh.GetFaceVertexIndicesAttr().Get())
    assert counts.sum() == len(indices) and indices.max() < len(points.Get(1))
    # the ground reaches round the scene: beyond every particle by 2 m
    (x0, y0, z0), (x1, y1, z1) = np.array(mesh.GetExtentAttr().Get(1))
    assert x0 < -2.0 and x1 > 2.2 and y1 > 7.2 and z0 == pytest.approx(-0.03)
    assert z1 == 0.0


def test_the_usd_ground_is_flat_without_dents(tmp_path):
    pytest.importorskip("pxr")
    from snowslide.analysis.dents import ground_meshes
    from snowslide.io.export import export

    run = _sinking_run(tmp_path, "rigid")
    export(run, ["usd"], mesher=None, ground_dents=ground_meshes)  # rigid
    _stage, ground = _ground(run)
    flat = ground.GetPointsAttr()
    assert len(flat.Get()) == 4 and flat.GetTimeSamples() == []
    snow = _sinking_run(tmp_path / "b")
    export(snow, ["usd"], mesher=None)  # no dents asked for: the old quad
    _stage, ground = _ground(snow)
    assert len(ground.GetPointsAttr().Get()) == 4
