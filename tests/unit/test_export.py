"""Exports read back with each format's own library.

Run folders are built synthetically (write_frame + scenario.toml + bonds.npz),
and surfaces come from a hand-made icosphere mesher, so these tests neither
simulate nor depend on ``snowslide.surface``.
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest
import trimesh

from snowslide import analysis
from snowslide.cli.export import FORMATS as CLI_FORMATS
from snowslide.config import Scenario
from snowslide.io import load_frame, write_frame, write_json
from snowslide.io.export import FORMATS, ExportError, export, parse_formats

N_PARTICLES, N_FRAMES, RADIUS = 12, 5, 0.03  # [-], [-], [m]
FPS = 30.0  # [1/s] Scenario() default output.frame_interval = 1/30 s


@dataclass
class Mesh:
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray


def sphere_mesher(frame: dict) -> Mesh:
    """A small icosphere at the frame's centre of mass, one per frame."""
    s = trimesh.creation.icosphere(subdivisions=1, radius=0.2)
    centre = np.average(frame["x"], axis=0, weights=frame["mass"])
    return Mesh(s.vertices + centre, np.asarray(s.faces), s.vertex_normals)


def make_run(root: Path, n: int = N_PARTICLES, n_frames: int = N_FRAMES) -> Path:
    """A run folder: a chain of n bonded particles that slides, breaks and falls."""
    rng = np.random.default_rng(7)
    root.mkdir(parents=True)
    (root / "scenario.toml").write_text(Scenario().resolved().to_toml())
    bond_i = np.arange(n - 1, dtype=np.int32)
    bond_j = bond_i + 1
    np.savez(
        root / "bonds.npz",
        bond_i=bond_i,
        bond_j=bond_j,
        rest_length=np.full(n - 1, 2 * RADIUS),
    )
    x0 = np.stack([2 * RADIUS * np.arange(n), np.zeros(n), np.full(n, 3.0)], axis=1)
    mass = rng.uniform(0.5, 2.0, n)
    density, moisture = rng.uniform(150, 450, n), rng.uniform(0.0, 0.1, n)
    timeline = []
    for k in range(n_frames):
        intact = np.ones(n - 1, dtype=bool)
        intact[2 * k : 2 * k + 2] = False  # bonds break as the chain goes
        x = x0 + [0.0, 0.4 * k, -0.74 * k] + rng.normal(0.0, 0.01, (n, 3))
        frame = {
            "t": np.float64(k / FPS),
            "x": x,
            "v": rng.normal(size=(n, 3)),
            "omega": rng.normal(size=(n, 3)),
            "radius": np.full(n, RADIUS),
            "mass": mass,
            "density": density,
            "moisture": moisture,
            "fragment": analysis.fragments(n, bond_i, bond_j, intact),
            "on_roof": x[:, 1] < 0.5,
            "intact": intact,
        }
        write_frame(root, k, frame)
        timeline.append(
            {
                "t": k / FPS,
                "bonds": int(intact.sum()),
                "fragments": int(frame["fragment"].max() + 1),
                "off_roof": float(1 - frame["on_roof"].mean()),
                "kinetic_energy": 1.0,
            }
        )
    write_json(root / "summary.json", {"complete": True, "timeline": timeline})
    return root


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    return make_run(tmp_path / "run")


def frames_of(run_dir: Path) -> list[dict]:
    return [load_frame(p) for p in sorted((run_dir / "frames").glob("*.npz"))]


# -- formats and errors -----------------------------------------------------


def test_parse_formats_accepts_commas_repeats_and_all():
    assert parse_formats(["vtk,usd", "csv", "vtk"]) == ["vtk", "usd", "csv"]
    assert parse_formats(["all"]) == list(FORMATS)
    assert CLI_FORMATS == FORMATS  # the CLI's help lists the same formats


def test_unknown_format_names_the_allowed_ones():
    with pytest.raises(ExportError, match="allowed vtk, ply, obj, usd, csv, parquet"):
        parse_formats(["stl"])


def test_mesh_formats_refuse_without_a_mesher(run_dir):
    with pytest.raises(ExportError, match="needs surface meshes"):
        export(run_dir, ["ply"], mesher=None)


def test_cli_errors_are_one_line_with_status_2(tmp_path, run_dir, capsys):
    from snowslide.cli import main

    assert main(["export", str(tmp_path / "nowhere"), "--format", "vtk"]) == 2
    assert main(["export", str(run_dir), "--format", "vtk,stl"]) == 2
    assert main(["export", str(run_dir)]) == 2
    assert main(["plot", str(tmp_path / "nowhere")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 4
    assert "no such run folder" in lines[0]
    assert "unknown format 'stl': allowed vtk, ply" in lines[1]
    assert "no --format given" in lines[2]


@pytest.mark.parametrize(
    ("fmt", "module", "package"),
    [("usd", "pxr", "usd-core"), ("parquet", "pyarrow", "pyarrow")],
)
def test_missing_optional_package_names_pip_package(
    run_dir, monkeypatch, capsys, fmt, module, package
):
    from snowslide.cli import main

    monkeypatch.setitem(sys.modules, module, None)  # import now raises ImportError
    assert main(["export", str(run_dir), "--format", fmt, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"pip install {package}" in err


# -- VTK / PVD --------------------------------------------------------------


def test_vtu_holds_frame_arrays_and_intact_bonds(run_dir):
    export(run_dir, ["vtk"], mesher=sphere_mesher)
    bonds = np.load(run_dir / "bonds.npz")
    for k, frame in enumerate(frames_of(run_dir)):
        grid = meshio.read(run_dir / "vtk" / f"particles_{k:05d}.vtu")
        np.testing.assert_array_equal(grid.points, frame["x"])
        pd_ = grid.point_data
        np.testing.assert_array_equal(pd_["velocity"], frame["v"])
        np.testing.assert_array_equal(pd_["omega"], frame["omega"])
        for key in ("radius", "mass", "density", "moisture", "fragment"):
            np.testing.assert_array_equal(pd_[key], frame[key])
        np.testing.assert_array_equal(pd_["on_roof"].astype(bool), frame["on_roof"])
        intact = frame["intact"]
        expected = np.stack([bonds["bond_i"][intact], bonds["bond_j"][intact]], 1)
        np.testing.assert_array_equal(grid.cells_dict["line"], expected)
        np.testing.assert_array_equal(
            grid.cells_dict["vertex"].ravel(), np.arange(N_PARTICLES)
        )
        surf = meshio.read(run_dir / "vtk" / f"snow_{k:05d}.vtu")
        mesh = sphere_mesher(frame)
        # surfaces are float32, like PLY and USD
        np.testing.assert_allclose(surf.points, mesh.vertices, rtol=1e-6, atol=1e-7)
        np.testing.assert_array_equal(surf.cells_dict["triangle"], mesh.faces)
        np.testing.assert_allclose(surf.point_data["Normals"], mesh.normals, atol=1e-7)


def test_pvd_is_a_time_series_of_existing_files(run_dir):
    export(run_dir, ["vtk"], stride=2, mesher=sphere_mesher)
    frames = frames_of(run_dir)[::2]
    root = ET.parse(run_dir / "snow.pvd").getroot()
    assert root.get("type") == "Collection"
    sets = root.find("Collection").findall("DataSet")
    assert len(sets) == 2 * len(frames)  # particles and surface per frame
    for part, name in ((0, "particles"), (1, "surface")):
        mine = [d for d in sets if d.get("part") == str(part)]
        times = [float(d.get("timestep")) for d in mine]
        assert times == [float(f["t"]) for f in frames]
        for d in mine:
            assert (run_dir / d.get("file")).is_file() and name in d.get("name")
    alone = ET.parse(run_dir / "vtk" / "particles.pvd").getroot()
    for d in alone.iter("DataSet"):
        assert (run_dir / "vtk" / d.get("file")).is_file()


# -- USD --------------------------------------------------------------------


def test_usd_time_samples_points_widths_and_rate(run_dir):
    from pxr import Usd, UsdGeom

    export(run_dir, ["usd"], mesher=sphere_mesher)
    frames = frames_of(run_dir)
    stage = Usd.Stage.Open(str(run_dir / "snow.usdc"))
    assert stage.GetTimeCodesPerSecond() == pytest.approx(FPS)
    assert stage.GetFramesPerSecond() == pytest.approx(FPS)
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, N_FRAMES - 1)
    points = UsdGeom.Points(stage.GetPrimAtPath("/Run/Snow/Particles"))
    assert points.GetPointsAttr().GetNumTimeSamples() == len(frames)
    density = UsdGeom.PrimvarsAPI(points).GetPrimvar("density")
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/Run/Snow/Surface"))
    for k, frame in enumerate(frames):
        # float32 in USD: 1e-6 relative
        got = np.array(points.GetPointsAttr().Get(k))
        np.testing.assert_allclose(got, frame["x"], rtol=1e-6, atol=1e-6)
        widths = np.array(points.GetWidthsAttr().Get(k))
        np.testing.assert_allclose(widths, 2 * frame["radius"], rtol=1e-6)
        vel = np.array(points.GetVelocitiesAttr().Get(k))
        np.testing.assert_allclose(vel, frame["v"], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(np.array(density.Get(k)), frame["density"], 1e-6)
        ref = sphere_mesher(frame)
        np.testing.assert_allclose(
            np.array(mesh.GetPointsAttr().Get(k)), ref.vertices, atol=1e-6
        )
        idx = np.array(mesh.GetFaceVertexIndicesAttr().Get(k))
        np.testing.assert_array_equal(idx, ref.faces.ravel())


def test_usd_file_is_readable_by_group_and_others(run_dir):
    """Written through a 0600 temporary file: the rename must not keep 0600."""
    import os

    old = os.umask(0o022)
    try:
        export(run_dir, ["usd"], mesher=sphere_mesher)
    finally:
        os.umask(old)
    mode = (run_dir / "snow.usdc").stat().st_mode
    assert mode & 0o044 == 0o044, oct(mode)


def test_usd_snow_material_switchable_prims_and_ground(run_dir):
    from pxr import Usd, UsdGeom, UsdShade

    export(run_dir, ["usd"], mesher=sphere_mesher)
    stage = Usd.Stage.Open(str(run_dir / "snow.usdc"))
    assert stage.GetDefaultPrim().GetPath() == "/Run"
    for path in ("/Run/Snow/Surface", "/Run/Snow/Particles"):
        prim = stage.GetPrimAtPath(path)
        assert prim.IsValid() and prim.IsA(UsdGeom.Imageable)
        bound, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
        assert bound.GetPath() == "/Run/Looks/Snow"

    # the surface is what renders; the grains are there to switch on
    def seen(path):
        return UsdGeom.Imageable(stage.GetPrimAtPath(path)).ComputeVisibility()

    assert seen("/Run/Snow/Surface") == "inherited"
    assert seen("/Run/Snow/Particles") == "invisible"
    shader = UsdShade.Shader(stage.GetPrimAtPath("/Run/Looks/Snow/Surface"))
    assert shader.GetIdAttr().Get() == "UsdPreviewSurface"
    rgb = np.array(shader.GetInput("diffuseColor").Get())
    assert (rgb > 0.85).all() and rgb[2] > rgb[0]  # white, a little blue
    assert shader.GetInput("roughness").Get() == pytest.approx(0.6)
    # the ground: one quad at z = 0 facing up, under every particle of every frame
    ground = UsdGeom.Mesh(stage.GetPrimAtPath("/Run/Ground"))
    v = np.array(ground.GetPointsAttr().Get())
    assert list(ground.GetFaceVertexCountsAttr().Get()) == [4]
    assert (v[:, 2] == 0).all()
    i = np.array(ground.GetFaceVertexIndicesAttr().Get())
    assert np.cross(v[i[1]] - v[i[0]], v[i[2]] - v[i[0]])[2] > 0
    x = np.concatenate([f["x"] for f in frames_of(run_dir)])
    assert (v[:, :2].min(0) < x[:, :2].min(0)).all()
    assert (v[:, :2].max(0) > x[:, :2].max(0)).all()
    bound, _ = UsdShade.MaterialBindingAPI(ground.GetPrim()).ComputeBoundMaterial()
    assert bound.GetPath() == "/Run/Looks/Ground"


def test_usd_frame_times_as_data_and_float32_points(run_dir):
    from pxr import Sdf, Usd, UsdGeom

    export(run_dir, ["usd"], stride=2, mesher=sphere_mesher)
    frames = frames_of(run_dir)[::2]
    stage = Usd.Stage.Open(str(run_dir / "snow.usdc"))
    root = stage.GetPrimAtPath("/Run")
    want = [float(f["t"]) for f in frames]
    assert list(root.GetCustomDataByKey("snowslide:frame_times")) == want
    assert list(root.GetCustomDataByKey("snowslide:frame_codes")) == [0, 2, 4]
    assert list(root.GetCustomData()["snowslide"]["frame_times"]) == want
    assert stage.GetPrimAtPath("/Run/Looks").GetTypeName() == "Scope"
    t = root.GetAttribute("snowslide:t")
    assert [t.Get(c) for c in (0, 2, 4)] == want
    points = UsdGeom.Points(stage.GetPrimAtPath("/Run/Snow/Particles"))
    for attr in (points.GetPointsAttr(), points.GetVelocitiesAttr()):
        assert attr.GetTypeName() == Sdf.ValueTypeNames.Point3fArray or (
            attr.GetTypeName() == Sdf.ValueTypeNames.Vector3fArray
        )
    surface = UsdGeom.Mesh(stage.GetPrimAtPath("/Run/Snow/Surface"))
    assert surface.GetPointsAttr().GetTypeName() == Sdf.ValueTypeNames.Point3fArray


def test_usd_unchanged_arrays_are_held_not_resampled(tmp_path):
    """Widths never change: one sample. Density holds still for frames 0-2
    and jumps at 3: between 0 and 2 it reads the held value (no blend toward
    frame 3's), and at 2.5 it blends only frames 2 and 3."""
    from pxr import Usd, UsdGeom

    from snowslide.io.usd import UsdWriter

    n = 4
    writer = UsdWriter(tmp_path, fps=FPS)
    dens = [np.full(n, 200.0)] * 3 + [np.full(n, 300.0)] * 2
    for k, d in enumerate(dens):
        writer.add(k, {"t": k / FPS, "x": np.full((n, 3), float(k)),
                       "v": np.zeros((n, 3)), "radius": np.full(n, RADIUS),
                       "density": d}, None)  # fmt: skip
    writer.close()
    stage = Usd.Stage.Open(str(tmp_path / "snow.usdc"))
    points = UsdGeom.Points(stage.GetPrimAtPath("/Run/Snow/Particles"))
    assert points.GetWidthsAttr().GetNumTimeSamples() == 1
    np.testing.assert_allclose(points.GetWidthsAttr().Get(4), 2 * RADIUS, rtol=1e-6)
    density = UsdGeom.PrimvarsAPI(points).GetPrimvar("density")
    assert density.GetAttr().GetTimeSamples() == [0.0, 2.0, 3.0]
    for code, want in [(0, 200), (1, 200), (1.5, 200), (2, 200), (2.5, 250),
                       (3, 300), (4, 300)]:  # fmt: skip
        np.testing.assert_allclose(density.Get(code), want, rtol=1e-6)


# -- PLY / OBJ sequences ----------------------------------------------------


@pytest.mark.parametrize("fmt", ["ply", "obj"])
def test_mesh_sequence_is_one_based_and_matches_the_mesh(run_dir, fmt):
    export(run_dir, [fmt], stride=2, mesher=sphere_mesher)
    frames = frames_of(run_dir)[::2]
    files = sorted((run_dir / fmt).glob(f"snow_*.{fmt}"))
    assert [f.name for f in files] == [
        f"snow_{k:04d}.{fmt}" for k in range(1, len(frames) + 1)
    ]
    for path, frame in zip(files, frames, strict=True):
        ref = sphere_mesher(frame)
        got = trimesh.load(path, process=False)
        # PLY stores float32, OBJ 9 significant digits
        np.testing.assert_allclose(got.vertices, ref.vertices, atol=1e-6)
        np.testing.assert_array_equal(got.faces, ref.faces)
    info = json.loads((run_dir / fmt / "sequence.json").read_text())
    assert info["first"] == 1 and info["last"] == len(frames)
    assert info["fps"] == pytest.approx(FPS / 2)  # stride 2
    assert [f["frame"] for f in info["files"]] == [0, 2, 4]


def test_obj_frames_take_the_snow_material(run_dir):
    """Each OBJ frame names snow.mtl and uses its snow material on every face;
    the material is the USD export's snow look, and trimesh reads it back."""
    from snowslide.io.usd import SNOW_RGB

    export(run_dir, ["obj"], mesher=sphere_mesher)
    folder = run_dir / "obj"
    mtl = (folder / "snow.mtl").read_text()
    kd = next(line for line in mtl.splitlines() if line.startswith("Kd "))
    assert "newmtl snow" in mtl
    np.testing.assert_allclose([float(v) for v in kd.split()[1:]], SNOW_RGB, atol=1e-4)
    for path in sorted(folder.glob("snow_*.obj")):
        lines = path.read_text().splitlines()
        first_face = next(i for i, line in enumerate(lines) if line.startswith("f "))
        assert "mtllib snow.mtl" in lines[:first_face]
        assert "usemtl snow" in lines[:first_face]
        got = trimesh.load(path, process=False)
        colour = np.asarray(got.visual.material.main_color[:3]) / 255.0
        np.testing.assert_allclose(colour, SNOW_RGB, atol=0.01)


def test_reexport_removes_stale_sequence_files(run_dir):
    export(run_dir, ["ply"], mesher=sphere_mesher)
    export(run_dir, ["ply"], stride=3, mesher=sphere_mesher)
    assert sorted(p.name for p in (run_dir / "ply").glob("*.ply")) == [
        "snow_0001.ply",
        "snow_0002.ply",
    ]


def test_empty_mesh_writes_valid_files(run_dir):
    def empty(frame):
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros((0, 3)))

    export(run_dir, ["ply", "vtk", "usd"], mesher=empty)
    # meshio 5.3 cannot read a grid without cells; check the XML header instead
    piece = ET.parse(run_dir / "vtk" / "snow_00000.vtu").getroot().find(".//Piece")
    assert (piece.get("NumberOfPoints"), piece.get("NumberOfCells")) == ("0", "0")
    assert "element vertex 0" in (run_dir / "ply" / "snow_0001.ply").read_bytes()[
        :200
    ].decode("ascii", "replace")


# -- CSV / Parquet ----------------------------------------------------------


def test_fragment_tables_sum_mass_and_weight_centres(run_dir):
    export(run_dir, ["csv", "parquet"], mesher=None)
    frames = frames_of(run_dir)
    csv = pd.read_csv(run_dir / "fragments.csv")
    parquet = pd.read_parquet(run_dir / "fragments.parquet")
    assert list(csv.columns) == list(parquet.columns)
    pd.testing.assert_frame_equal(
        csv.drop(columns="state"),
        parquet.drop(columns="state"),
        rtol=1e-10,  # CSV keeps 12 significant digits
    )
    assert (csv["state"] == parquet["state"].astype(str)).all()
    assert set(csv["state"]) <= {"on_roof", "falling", "landed"}
    for k, frame in enumerate(frames):
        rows = csv[csv["frame"] == k]
        assert rows["mass"].sum() == pytest.approx(frame["mass"].sum(), rel=1e-10)
        assert rows["particles"].sum() == N_PARTICLES
        particles = pd.DataFrame(frame["x"], columns=["x", "y", "z"])
        particles["m"], particles["frag"] = frame["mass"], frame["fragment"]
        for axis in "xyz":
            particles[f"m{axis}"] = particles["m"] * particles[axis]
        g = particles.groupby("frag").sum()
        for axis in "xyz":
            np.testing.assert_allclose(
                rows[axis].to_numpy(), (g[f"m{axis}"] / g["m"]).to_numpy(), rtol=1e-10
            )
        roof = pd.Series(frame["on_roof"]).groupby(frame["fragment"]).any()
        np.testing.assert_array_equal(
            rows["state"].to_numpy() == "on_roof", roof.to_numpy()
        )


# -- landing ----------------------------------------------------------------


def landing_frames() -> list[dict]:
    """Block A (0-3) lands in frame 2 and splits in frame 3; B (4-5) lands in 3."""
    n, r = 6, RADIUS
    m = np.array([1.0, 2.0, 1.0, 2.0, 0.5, 0.5])
    z_a, z_b = [1.0, 0.5, 0.02, 0.03], [1.0, 1.0, 0.5, 0.01]
    labels = [
        [0, 0, 0, 0, 1, 1],
        [0, 0, 0, 0, 1, 1],
        [0, 0, 0, 0, 1, 1],
        [0, 0, 2, 2, 1, 1],
    ]
    frames = []
    for k in range(4):
        x = np.zeros((n, 3))
        x[:4, 0], x[:4, 1], x[:4, 2] = [0.0, 0.06, 0.12, 0.18], 1.0, z_a[k]
        x[:4, 2] += [0.0, 0.0, 0.1, 0.1]  # only particles 0, 1 of A touch
        x[4:, 0], x[4:, 1], x[4:, 2] = [1.0, 1.06], 2.0, z_b[k]
        v = np.tile([0.0, 1.0, -3.0 * k], (n, 1))
        frames.append(
            {
                "t": np.float64(k / FPS),
                "x": x,
                "v": v,
                "radius": np.full(n, r),
                "mass": m,
                "fragment": np.array(labels[k], dtype=np.int32),
                "on_roof": np.zeros(n, dtype=bool),
            }
        )
    return frames


def test_first_contacts_counts_each_landing_once():
    from snowslide.analysis.landing import first_contacts

    events = first_contacts(landing_frames())
    assert events["frame"].tolist() == [2, 3]  # A once, despite splitting; then B
    assert events["mass"].tolist() == [6.0, 1.0]
    assert events["particles"].tolist() == [4, 2]
    assert events["x"][0] == pytest.approx((1.0 * 0.0 + 2.0 * 0.06) / 3.0)
    assert events["y"].tolist() == pytest.approx([1.0, 2.0])
    # speed from the frame before contact: |(0, 1, -3)| for A, |(0, 1, -6)| for B
    assert events["speed"].tolist() == pytest.approx([np.sqrt(10), np.sqrt(37)])
    assert events["kinetic_energy"][0] == pytest.approx(0.5 * 6.0 * 10.0)


def test_first_contacts_ignores_the_roof():
    from snowslide.analysis.landing import first_contacts

    frames = landing_frames()
    for f in frames:
        f["on_roof"][:] = True
    assert len(first_contacts(frames)["t"]) == 0


@pytest.mark.parametrize("color", ["mass", "speed"])
def test_plot_cli_writes_map_timeline_and_events(run_dir, color):
    from snowslide.cli import main

    assert main(["plot", str(run_dir), "--color", color, "--quiet"]) == 0
    for name in ("landing_map.png", "timeline.png"):
        assert (run_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    events = pd.read_csv(run_dir / "landing.csv")
    assert list(events.columns)[:5] == ["fragment", "frame", "t", "x", "y"]


def test_export_cli_all_formats_reports_each(run_dir, capsys, monkeypatch):
    import snowslide.io.export as ex
    from snowslide.cli import main

    monkeypatch.setattr(ex, "default_mesher", lambda *a, **k: sphere_mesher)
    assert main(["export", str(run_dir), "--format", "all", "--stride", "2"]) == 0
    out = capsys.readouterr().out
    for name in ("vtk", "usd", "ply", "obj", "csv+parquet"):
        assert f"  {name} " in out
    assert (run_dir / "snow.usdc").is_file() and (run_dir / "snow.pvd").is_file()


def _thaw_clocks(run_dir: Path, clocks: list[str]) -> None:
    """Give run_dir's timeline the two clocks' names, one a frame."""
    summary = json.loads((run_dir / "summary.json").read_text())
    for row, clock in zip(summary["timeline"], clocks, strict=True):
        row["clock"] = clock
    write_json(run_dir / "summary.json", summary)


def test_usd_of_the_dynamic_clock_only_is_at_a_uniform_rate(run_dir):
    """--clock dynamic keeps the frames the dynamic clock wrote (the
    timeline's clock names) and numbers them 0, 1, ... (times stride) at the
    stage's rate, 1 / output.frame_interval: real time with the slow clock's
    frames cut out; each frame's time and frame number stay as data."""
    from pxr import Usd

    _thaw_clocks(run_dir, ["slow", "dynamic", "dynamic", "slow", "dynamic"])
    result = export(run_dir, ["usd"], clock="dynamic", mesher=sphere_mesher)
    assert result["frames"] == 3 and result["clock"] == "dynamic"
    stage = Usd.Stage.Open(str(run_dir / "snow.usdc"))
    root = stage.GetPrimAtPath("/Run")
    assert list(root.GetCustomDataByKey("snowslide:frame_codes")) == [0, 1, 2]
    assert list(root.GetCustomDataByKey("snowslide:frame_numbers")) == [1, 2, 4]
    times = [float(f["t"]) for f in frames_of(run_dir)]
    want = [times[k] for k in (1, 2, 4)]
    assert list(root.GetCustomDataByKey("snowslide:frame_times")) == want
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0.0, 2.0)
    assert stage.GetTimeCodesPerSecond() == pytest.approx(FPS)
    t = root.GetAttribute("snowslide:t")
    assert [t.Get(c) for c in (0, 1, 2)] == want


def test_frames_range_then_stride_and_its_errors(run_dir):
    from pxr import Usd

    export(run_dir, ["usd"], frames="1:", stride=2, mesher=sphere_mesher)
    stage = Usd.Stage.Open(str(run_dir / "snow.usdc"))
    root = stage.GetPrimAtPath("/Run")
    assert list(root.GetCustomDataByKey("snowslide:frame_numbers")) == [1, 3]
    assert list(root.GetCustomDataByKey("snowslide:frame_codes")) == [1, 3]
    for bad, words in (("3", "A:B"), ("a:b", "A:B"), ("-1:", ">= 0"),
                       ("9:", "no frame")):  # fmt: skip
        with pytest.raises(ExportError) as err:
            export(run_dir, ["usd"], frames=bad, mesher=sphere_mesher)
        assert words in str(err.value) and bad in str(err.value)
    _thaw_clocks(run_dir, ["slow"] * N_FRAMES)  # nothing moved
    with pytest.raises(ExportError, match="--clock dynamic"):
        export(run_dir, ["usd"], clock="dynamic", mesher=sphere_mesher)
    with pytest.raises(ExportError, match="allowed all, dynamic"):
        export(run_dir, ["usd"], clock="slow", mesher=sphere_mesher)


def test_an_isothermal_run_is_all_the_dynamic_clock(run_dir):
    """No clock in its timeline: every frame is the dynamic clock's."""
    result = export(run_dir, ["usd"], clock="dynamic", mesher=sphere_mesher)
    assert result["frames"] == N_FRAMES
