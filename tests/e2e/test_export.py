"""``snowslide run`` a tiny scene, then ``export`` and ``plot`` it, in subprocesses."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest

from cli_helpers import TABLE2
from snowslide.io import frame_paths, load_frame
from snowslide.io.geometry import load_geometry

TINY = [
    "--set",
    "snowpack.nx=4",
    "--set",
    "snowpack.ny=3",
    "--set",
    "snowpack.nz=2",
    "--set",
    "simulation.duration=0.1",
]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, cli) -> Path:
    out = tmp_path_factory.mktemp("tiny") / "run"
    done = cli("run", TABLE2, "--out", str(out), *TINY, "--quiet")
    assert done.returncode == 0, done.stderr
    return out


def test_export_and_plot_a_real_run(tiny_run, cli):
    from pxr import Usd, UsdGeom

    formats = "vtk,usd,csv,parquet"
    if importlib.util.find_spec("snowslide.surface") is not None:
        formats += ",ply,obj"
    done = cli("export", str(tiny_run), "--format", formats)
    assert done.returncode == 0, done.stderr
    assert "csv+parquet" in done.stdout
    paths = frame_paths(tiny_run)
    last = load_frame(paths[-1])
    grid = meshio.read(tiny_run / "vtk" / f"particles_{len(paths) - 1:05d}.vtu")
    np.testing.assert_array_equal(grid.points, last["x"])
    stage = Usd.Stage.Open(str(tiny_run / "snow.usdc"))
    points = UsdGeom.Points(stage.GetPrimAtPath("/Run/Snow/Particles"))
    assert points.GetPointsAttr().GetNumTimeSamples() == len(paths)
    times = stage.GetPrimAtPath("/Run").GetCustomDataByKey("snowslide:frame_times")
    np.testing.assert_array_equal(times, [load_frame(p)["t"] for p in paths])
    assert (tiny_run / "snow.usdc").stat().st_mode & 0o044 == 0o044
    roof = UsdGeom.Mesh(stage.GetPrimAtPath("/Run/House/Roof"))
    v = np.array(roof.GetPointsAttr().Get())
    tri = v[np.array(roof.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)]
    up = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]
    assert (up > 0).all()  # the built-in roof's triangles face up
    geo = load_geometry(tiny_run)
    walls = stage.GetPrimAtPath("/Run/House/Walls")
    assert len(geo.wall_faces) > 0 and walls.IsValid()  # the house (roof.walls)
    v = np.array(UsdGeom.Mesh(walls).GetPointsAttr().Get())
    assert v[:, 2].min() <= 0.0 < v[:, 2].max()  # from its footing up
    assert stage.GetPrimAtPath("/Run/Ground").IsValid()
    table = pd.read_parquet(tiny_run / "fragments.parquet")
    total = table.groupby("frame")["mass"].sum().to_numpy()
    np.testing.assert_allclose(total, last["mass"].sum(), rtol=1e-12)
    if "ply" in formats:
        assert len(list((tiny_run / "ply").glob("snow_*.ply"))) == len(paths)

    done = cli("plot", str(tiny_run), "--color", "speed", "--quiet")
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    assert (tiny_run / "landing_map.png").stat().st_size > 0
    assert (tiny_run / "timeline.png").stat().st_size > 0


def test_export_of_a_missing_folder_is_one_line(tmp_path, cli):
    done = cli("export", str(tmp_path / "nope"), "--format", "vtk")
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0
    assert "no such run folder" in done.stderr
