"""``snowslide render`` on a small synthetic run: POV-Ray frames, video, contact
sheet, timeline; and its errors.

The run folder is built by hand (frames of a block sliding off the roof and
landing on the ground) so the snow's position in every frame is known.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import TABLE2
from snowslide.cli import main
from snowslide.config import Scenario
from snowslide.io.frames import frame_paths, load_frame, write_frame, write_json
from snowslide.render.camera import default_camera
from snowslide.render.video import pick_panels, sheet_layout
from snowslide.scene.roof import build_roof

W, H = 160, 120  # [px]
R = 0.03  # [m]
FRAME_INTERVAL = 0.1  # [s]
needs_povray = pytest.mark.skipif(
    shutil.which("povray") is None, reason="POV-Ray not installed"
)


def block_frames(scenario: Scenario) -> list[dict[str, np.ndarray]]:
    """A 6 x 4 x 2 block on the roof that slides, splits in two, falls and lands."""
    roof = build_roof(scenario.roof)
    ijk = np.stack(np.meshgrid(range(6), range(4), range(2), indexing="ij"), -1)
    local = ijk.reshape(-1, 3) * 2 * R + np.array([0.1, 0.15, R])
    roofed = roof.world(0, local)
    slid = roofed - 0.25 * roof.up[0]
    ground = local + [-roof.width[0] / 2, 0.6, 0.0]  # lying in front of the eave
    air = 0.5 * (slid + ground)  # on its way down
    right = (ijk.reshape(-1, 3)[:, 0] >= 3)[:, None]  # the half that goes first
    one, two = np.zeros(len(local), np.int32), right.ravel().astype(np.int32)
    states = [
        (roofed, one),
        (slid, one),
        (np.where(right, air, slid), two),
        (np.where(right, ground, air), two),
        (ground, two),
    ]
    frames = []
    for k, (x, fragment) in enumerate(states):
        n = len(x)
        frames.append(
            {
                "t": np.float64(k * FRAME_INTERVAL),
                "x": x,
                "v": np.zeros((n, 3)),
                "omega": np.zeros((n, 3)),
                "radius": np.full(n, R),
                "mass": np.full(n, 0.05),
                "density": np.full(n, 300.0),
                "moisture": np.full(n, 0.05),
                "fragment": fragment.astype(np.int32),
                "on_roof": roof.covers(x),
                "intact": np.ones(10, dtype=bool),
            }
        )
    return frames


@pytest.fixture(scope="module")
def synthetic_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("render") / "run"
    scenario = Scenario().with_overrides(
        {
            "snowpack.nx": 6,
            "snowpack.ny": 4,
            "snowpack.nz": 2,
            "output.frame_interval": FRAME_INTERVAL,
            "ground.kind": "rigid",  # paving: dark, so the snow on it stands out
        }
    )
    out.mkdir()
    (out / "scenario.toml").write_text(scenario.resolved().to_toml())
    frames = block_frames(scenario.resolved())
    timeline = []
    for k, frame in enumerate(frames):
        write_frame(out, k, frame)
        timeline.append(
            {
                "t": float(frame["t"]),
                "bonds": 10 - k,
                "fragments": int(frame["fragment"].max() + 1),
                "off_roof": float(1.0 - frame["on_roof"].mean()),
                "kinetic_energy": float(k),
            }
        )
    write_json(out / "summary.json", {"particles": 48, "timeline": timeline})
    return out


@pytest.fixture(scope="module")
def rendered(synthetic_run) -> subprocess.CompletedProcess:
    if shutil.which("povray") is None:
        pytest.skip("POV-Ray not installed")
    done = subprocess.run(
        [sys.executable, "-m", "snowslide.cli", "render", str(synthetic_run)]
        + ["--width", str(W), "--height", str(H), "--workers", "2", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done


def rgb(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0


@needs_povray
def test_render_writes_frames_meshes_video_sheet_and_timeline(synthetic_run, rendered):
    assert rendered.stdout.strip() == f"video: {synthetic_run / 'snow.mp4'}"
    n = len(frame_paths(synthetic_run))
    pngs = sorted((synthetic_run / "render").glob("frame_*.png"))
    assert [p.stem for p in pngs] == [f"frame_{k:05d}" for k in range(n)]
    assert len(list((synthetic_run / "meshes").glob("frame_*.ply"))) == n
    for png in pngs:
        img = rgb(png)
        assert img.shape == (H, W, 3)
        assert img.std() > 0.05  # not blank: sky, ground, house and snow
    assert not list((synthetic_run / "render").glob(".*"))  # no temporaries left
    assert (synthetic_run / "timeline.png").stat().st_size > 10_000


@needs_povray
def test_snow_is_drawn_where_the_particles_are(synthetic_run, rendered):
    from snowslide.render import povray
    from snowslide.surface import Mesh

    frame = load_frame(frame_paths(synthetic_run)[-1])  # the block on the ground
    roof = build_roof(Scenario.from_toml(synthetic_run / "scenario.toml").roof)
    camera = default_camera(roof, aspect=W / H)
    x = frame["x"]
    top_layer = x[x[:, 2] > x[:, 2].max() - R]
    middle = top_layer[np.argmin(np.linalg.norm(top_layer - x.mean(axis=0), axis=1))]
    point = middle + [0.0, 0.0, R]  # on the snow's top surface, mid-block
    (col, row), depth = (a[0] for a in camera.project(point[None], W, H))
    assert depth > 0 and 0 <= col < W and 0 <= row < H
    empty = synthetic_run / "render" / "empty.png"  # the same scene without snow
    povray.render_pov(povray.frame_text(Mesh.empty()), empty, W, H, "povray")
    c, r = int(col), int(row)
    snow = rgb(synthetic_run / "render" / "frame_00004.png")[r, c]
    bare = rgb(empty)[r, c]
    empty.unlink()
    assert snow.mean() > 0.7  # bright
    assert np.ptp(snow) < 0.15  # white-ish, not coloured
    assert snow.mean() - bare.mean() > 0.25  # and the paving there is dark


def test_the_ground_is_drawn_as_its_kind(synthetic_run, tmp_path):
    """Paving for rigid ground, a snow cover for a snow ground (the kind is
    read from the run folder: geometry.npz, else scenario.toml)."""
    from snowslide.io.geometry import load_ground_kind
    from snowslide.render import povray

    assert load_ground_kind(synthetic_run) == "rigid"
    roof = build_roof(Scenario().resolved().roof)
    camera = default_camera(roof, aspect=W / H)
    for kind, texture in (("snow", "SnowCover"), ("rigid", "Paving")):
        text = povray.scene_text(roof, camera, W / H, kind)
        assert f"plane {{ z, 0 texture {{ {texture} }} }}" in text


@needs_povray
def test_contact_sheet_has_five_labelled_panels(synthetic_run, rendered):
    sheet = rgb(synthetic_run / "contact_sheet.png")
    size, boxes, label = sheet_layout((W, H))
    assert sheet.shape == (size[1], size[0], 3)
    assert len(boxes) == 5
    times = [float(load_frame(p)["t"]) for p in frame_paths(synthetic_run)]
    chosen = pick_panels(times)
    assert chosen[0] == 0 and chosen[-1] == len(times) - 1  # first and last moment
    for (left, top, right, bottom), idx in zip(boxes, chosen, strict=True):
        panel = sheet[top:bottom, left:right]
        frame = rgb(synthetic_run / "render" / f"frame_{idx:05d}.png")
        assert np.abs(panel - frame).mean() < 0.01  # the frame itself, unscaled
        strip = sheet[bottom : bottom + label, left:right]
        assert (strip.mean(axis=2) < 0.4).sum() > 30  # dark text: the time label
    assert sheet[: boxes[0][1], :].min() > 0.99  # white margin above the panels


@needs_povray
@pytest.mark.parametrize(
    ("times", "expected"),
    [
        ([0.0, 1.0, 2.0, 3.0, 4.0], [0, 1, 2, 3, 4]),
        ([0.0, 0.5, 1.0, 1.5], [0, 1, 2, 3]),  # 4 frames: 4 panels, none twice
        ([0.0, 0.1, 0.2, 3.0], [0, 2, 3]),
        ([0.0], [0]),
    ],
)
def test_panels_are_distinct_frames_first_to_last(times, expected):
    assert pick_panels(times) == expected


def test_video_is_h264_at_30_fps_in_real_time_captioned(synthetic_run, rendered):
    import imageio.v2 as iio

    reader = iio.get_reader(synthetic_run / "snow.mp4")
    try:
        meta = reader.get_meta_data()
        assert meta["codec"] == "h264"
        assert meta["fps"] == pytest.approx(30.0)
        # real speed: each 0.1 s frame held 3 video frames at 30 fps
        assert reader.count_frames() == 3 * len(frame_paths(synthetic_run))
        first = reader.get_data(0)
        assert first.shape == (H, W, 3)
    finally:
        reader.close()
    corner = first[-H // 12 :, : W // 2].mean(axis=2) / 255.0  # the caption
    assert (corner < 0.15).mean() > 0.3 and (corner > 0.8).sum() > 20


def test_preview_renders_without_povray(synthetic_run, tmp_path, monkeypatch):
    run = tmp_path / "run"
    shutil.copytree(synthetic_run, run, ignore=shutil.ignore_patterns("render"))
    monkeypatch.setenv("SNOWSLIDE_POVRAY", str(tmp_path / "no-povray"))
    size = ["--width", str(W), "--height", str(H), "--workers", "1"]
    code = main(["render", str(run), "--preview", "--stride", "2", "--quiet", *size])
    assert code == 0
    pngs = sorted((run / "render").glob("frame_*.png"))
    assert [p.stem for p in pngs] == ["frame_00000", "frame_00002", "frame_00004"]
    assert rgb(pngs[0]).std() > 0.05


def test_missing_povray_names_the_package(synthetic_run, monkeypatch, capsys):
    monkeypatch.setenv("SNOWSLIDE_POVRAY", "/nonexistent/povray")
    assert main(["render", str(synthetic_run), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "apt-get install povray" in err and "--preview" in err
    assert len(err.splitlines()) == 1


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: p / "absent", "no such run folder"),
        (lambda p: p, "no frames"),
    ],
)
def test_bad_run_folder_is_one_line_exit_2(tmp_path, capsys, make, message):
    assert main(["render", str(make(tmp_path)), "--preview"]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_run_folder_without_frames_is_refused(synthetic_run, tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(synthetic_run / "scenario.toml", run)
    shutil.copy(synthetic_run / "summary.json", run)
    assert main(["render", str(run), "--preview"]) == 2
    assert "no frames" in capsys.readouterr().err


@pytest.mark.slow
def test_render_a_real_tiny_run(tmp_path):
    out = tmp_path / "run"

    def snowslide(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "snowslide.cli", *args],
            capture_output=True,
            text=True,
            timeout=600,
        )

    tiny = [
        "snowpack.nx=4",
        "snowpack.ny=3",
        "snowpack.nz=2",
        "simulation.duration=0.2",
    ]
    sets = [a for s in tiny for a in ("--set", s)]
    assert snowslide("run", TABLE2, "--out", str(out), *sets, "--quiet").returncode == 0
    done = snowslide("render", str(out), "--width", str(W), "--height", str(H))
    assert done.returncode == 0, done.stderr
    assert (out / "snow.mp4").stat().st_size > 0


def test_povray_failure_is_one_line_exit_1(synthetic_run, tmp_path, capsys):
    run = tmp_path / "run"
    outputs = shutil.ignore_patterns("render", "snow.mp4", "*.png", "meshes")
    shutil.copytree(synthetic_run, run, ignore=outputs)
    fake = tmp_path / "povray"
    fake.write_text('#!/bin/sh\necho "Parse Error: no scene" >&2\nexit 1\n')
    fake.chmod(0o755)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SNOWSLIDE_POVRAY", str(fake))
        assert main(["render", str(run), "--quiet", "--workers", "1"]) == 1
    err = capsys.readouterr().err.strip()
    assert "POV-Ray failed" in err and "Parse Error: no scene" in err
    assert not (run / "snow.mp4").exists()


def test_timeline_plot_to_a_chosen_path(synthetic_run, tmp_path):
    from snowslide.plots import timeline_plot

    path = timeline_plot(synthetic_run, tmp_path / "t.png")
    assert path == tmp_path / "t.png" and path.stat().st_size > 10_000
