"""``snowslide render`` on a synthetic thaw run: hours of slow frames, bursts of
dynamic frames around two releases, ``temperature`` in the frames and the
thaw keys in ``summary.json``; and an old run without them.

The block rests on the roof warming from -10 degC towards 0 degC; at each
release half of it slides off and lands in front of the eave, so every
frame's snow position and temperature are known.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from snowslide.cli import main
from snowslide.config import Scenario
from snowslide.io.frames import frame_paths, load_frame, write_frame, write_json
from snowslide.render import select
from snowslide.render.camera import default_camera
from snowslide.render.video import sheet_layout
from snowslide.scene.roof import build_roof

W, H = 320, 180  # [px] 16:9 as the default; the block on the ground ~12 px wide
R = 0.03  # [m]
RELEASES = (6000.5, 9000.2)  # [s]
BURST = 60  # dynamic frames at 1/30 s from each release on
SIZE = ["--width", str(W), "--height", str(H), "--workers", "1", "--quiet"]


def schedule() -> np.ndarray:
    """Frame times [s]: slow every 600 s, a 2 s burst at 1/30 s per release."""
    t = list(np.arange(0.0, 6001.0, 600.0))
    t += list(RELEASES[0] + np.arange(BURST) / 30.0)
    t += list(np.arange(6600.0, 9000.0, 600.0))
    t += list(RELEASES[1] + np.arange(BURST) / 30.0)
    t += list(np.arange(9600.0, 14401.0, 600.0))
    return np.array(t)


def air_c(t: float) -> float:
    """[degC] a ramp from -6 to +4 over the run."""
    return -6.0 + 10.0 * t / 14400.0


def thaw_frames(scenario: Scenario) -> list[dict[str, np.ndarray]]:
    roof = build_roof(scenario.roof)
    ijk = np.stack(np.meshgrid(range(6), range(4), range(2), indexing="ij"), -1)
    ijk = ijk.reshape(-1, 3)
    local = ijk * 2 * R + np.array([0.1, 0.15, R])
    roofed = roof.world(0, local)
    ground = local + [-roof.width[0] / 2, 0.6, 0.0]
    halves = [ijk[:, 0] >= 3, ijk[:, 0] < 3]  # the first and second to go
    frames = []
    for t in schedule():
        x = roofed.copy()
        fragment = np.zeros(len(x), np.int32)
        for k, (t_release, half) in enumerate(zip(RELEASES, halves, strict=True)):
            s = np.clip((t - t_release) / (BURST / 30.0), 0.0, 1.0)  # 0 -> 1
            x[half] = (1 - s) * roofed[half] + s * ground[half]
            fragment[half] = k if t >= t_release else 0
        warm = min(t / 12000.0, 1.0)  # [-] the pack warms to 0 degC
        temperature = np.minimum(-10.0 + 10.0 * warm + 0.5 * (ijk[:, 0] - 2.5), 0.0)
        n = len(x)
        frames.append(
            {
                "t": np.float64(t),
                "x": x,
                "v": np.zeros((n, 3)),
                "omega": np.zeros((n, 3)),
                "radius": np.full(n, R),
                "mass": np.full(n, 0.05),
                "density": np.full(n, 300.0),
                "moisture": np.full(n, 0.15 * warm),
                "temperature": temperature,
                "fragment": fragment,
                "on_roof": roof.covers(x),
                "intact": np.ones(10, dtype=bool),
            }
        )
    return frames


def write_run(out: Path, thaw: bool) -> Path:
    scenario = Scenario().with_overrides(
        {"snowpack.nx": 6, "snowpack.ny": 4, "snowpack.nz": 2, "ground.kind": "rigid"}
    )
    out.mkdir(parents=True)
    (out / "scenario.toml").write_text(scenario.resolved().to_toml())
    frames = thaw_frames(scenario.resolved())
    timeline = []
    for k, frame in enumerate(frames):
        t = float(frame["t"])
        if not thaw:
            frame.pop("temperature")
        write_frame(out, k, frame)
        row = {
            "t": t,
            "bonds": 10,
            "fragments": int(frame["fragment"].max() + 1),
            "off_roof": float(1.0 - frame["on_roof"].mean()),
            "kinetic_energy": 0.0,
        }
        if thaw:
            released = 0.05 * 24 * sum(t >= r for r in RELEASES)
            row |= {
                "air_c": air_c(t),
                "interface_water_kg": 0.01 * max(t - 3000.0, 0.0) / 3600.0,
                "released_kg": released,
                "clock": "dynamic" if t % 600.0 else "slow",
            }
        timeline.append(row)
    summary = {"particles": 48, "timeline": timeline}
    if thaw:
        summary |= {
            "releases": [
                {"t": r, "particles": 24, "mass": 1.2, "air_c": air_c(r)}
                for r in RELEASES
            ],
            "slide_onset": {"t": RELEASES[0], "air_c": air_c(RELEASES[0])},
            "clock": {"slow_s": 14396.0, "dynamic_s": 4.0},
        }
    write_json(out / "summary.json", summary)
    return out


@pytest.fixture(scope="module")
def thaw_run(tmp_path_factory) -> Path:
    return write_run(tmp_path_factory.mktemp("thaw") / "run", thaw=True)


@pytest.fixture(scope="module")
def old_run(tmp_path_factory) -> Path:
    return write_run(tmp_path_factory.mktemp("old") / "run", thaw=False)


def rgb(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0


def copy_run(run: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run, out)
    return out


def test_capped_preview_renders_the_releases_as_a_captioned_time_lapse(
    thaw_run, tmp_path
):
    import imageio.v2 as iio

    run = copy_run(thaw_run, tmp_path)
    cap = ["--max-frames", "20", "--color", "temperature"]
    assert main(["render", str(run), "--preview", *cap, *SIZE]) == 0
    t = schedule()
    pngs = sorted((run / "render").glob("frame_*.png"))
    picked = [int(p.stem.split("_")[1]) for p in pngs]
    assert len(picked) == 20
    assert picked[0] == 0 and picked[-1] == len(t) - 1
    for t_release in RELEASES:
        j = int(np.searchsorted(t, t_release))
        assert set(range(j - select.AROUND, j + select.AROUND)) <= set(picked)
    reader = iio.get_reader(run / "snow.mp4")
    try:
        assert reader.get_meta_data()["fps"] == pytest.approx(30.0)
        # slow frames (600 s apart) held 3 video frames (10 a second), the
        # bursts' 1/30 s frames one each (real speed), a 0.1-0.6 s gap 3
        gaps = np.diff(t[picked])
        holds = np.where(gaps > 0.09, 3, np.rint(gaps * 30)).astype(int)
        assert reader.count_frames() == holds.sum() + holds[-1]
        first = reader.get_data(0).astype(float) / 255.0
    finally:
        reader.close()
    corner = first[-H // 12 :, : W // 2]  # the caption band, lower left
    assert (corner.mean(axis=2) < 0.15).mean() > 0.3  # dark band
    assert (corner.mean(axis=2) > 0.8).sum() > 20  # white text on it
    # the contact sheet: first, before/after each release, last, two more in
    # the longest stretches (the fewest panels: 8), and the scale
    sheet = rgb(run / "contact_sheet.png")
    (sw, sh), boxes, _ = sheet_layout((W, H), 8, 4)
    assert sheet.shape[1] == sw and sheet.shape[0] > sh  # the legend below
    legend = sheet[sh:]
    reds = (legend[..., 0] > 0.6) & (legend[..., 2] < 0.4)
    blues = (legend[..., 2] > 0.6) & (legend[..., 0] < 0.4)
    assert reds.sum() > 20 and blues.sum() > 20  # the ramp, blue to red


def snow_pixel(run: Path, frame_file: Path, img: np.ndarray) -> np.ndarray:
    """The image's colour where the camera sees the top of the snow mid-block."""
    frame = load_frame(frame_file)
    roof = build_roof(Scenario.from_toml(run / "scenario.toml").roof)
    camera = default_camera(roof, aspect=W / H)
    x = frame["x"]
    top = x[x[:, 2] > x[:, 2].max() - R]
    middle = top[np.argmin(np.linalg.norm(top - top.mean(axis=0), axis=1))]
    (col, row), depth = (a[0] for a in camera.project((middle + [0, 0, R])[None], W, H))
    assert depth > 0 and 0 <= col < W and 0 <= row < H
    return img[int(row), int(col)]


def last_frame_snow(run: Path, *args: str) -> np.ndarray:
    """Render first and last frame; the snow's colour in the last (the block
    on the ground in view: 0 degC at 0.15 liquid water fraction)."""
    assert main(["render", str(run), "--max-frames", "2", *args, *SIZE]) == 0
    last = frame_paths(run)[-1]
    return snow_pixel(run, last, rgb(run / "render" / f"{last.stem}.png"))


@pytest.mark.parametrize("preview", [True, False], ids=["preview", "povray"])
def test_snow_is_coloured_by_its_field(thaw_run, tmp_path, preview):
    if not preview and shutil.which("povray") is None:
        pytest.skip("POV-Ray not installed")
    run = copy_run(thaw_run, tmp_path)
    opt = ["--preview"] if preview else []
    white = last_frame_snow(run, *opt)
    warm = last_frame_snow(run, *opt, "--color", "temperature")
    wet = last_frame_snow(run, *opt, "--color", "moisture")
    assert np.ptp(white) < 0.15 and white.mean() > 0.6  # white snow
    assert warm[0] > warm[2] + 0.3  # 0 degC: red
    assert wet[2] > wet[0] + 0.3  # soaked: blue


def test_temperature_on_an_old_run_is_one_line_naming_the_field(
    old_run, tmp_path, capsys
):
    run = copy_run(old_run, tmp_path)
    assert main(["render", str(run), "--preview", "--color", "temperature"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "'temperature'" in err and "frame_00000.npz" in err
    assert not (run / "render").exists()  # refused before any work
    # moisture is in every run: an old run renders it
    args = ["--preview", "--color", "moisture", "--max-frames", "3", *SIZE]
    assert main(["render", str(run), *args]) == 0


def test_old_run_sheet_and_video_keep_todays_behaviour(old_run, tmp_path):
    """No releases: panels evenly in time, plain time labels, no captions."""
    run = copy_run(old_run, tmp_path)
    assert main(["render", str(run), "--preview", "--max-frames", "6", *SIZE]) == 0
    sheet = rgb(run / "contact_sheet.png")
    (sw, sh), boxes, _ = sheet_layout((W, H), 5)
    assert sheet.shape[:2] == (sh, sw)  # one row of five, no legend


@pytest.fixture
def captured_figure(monkeypatch):
    """The figure timeline_plot saves (its axes, labels and lines)."""
    from snowslide.plots import run as plots_run

    saved = []
    original = plots_run._save_png

    def keep(fig, path):
        saved.append(fig)
        original(fig, path)

    monkeypatch.setattr(plots_run, "_save_png", keep)
    return saved


def test_timeline_of_a_thaw_run_has_the_weather_panels(
    thaw_run, tmp_path, captured_figure
):
    from PIL import Image

    from snowslide.plots import timeline_plot

    path = timeline_plot(thaw_run, tmp_path / "timeline.png")
    (fig,) = captured_figure
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[4:] == [
        "air temperature [°C]",
        "interface water [kg]",
        "released mass [kg]",
    ]
    assert fig.axes[-1].get_xlabel() == "time [h]"
    air = fig.axes[4].lines[0]
    assert air.get_xdata()[-1] == pytest.approx(4.0)  # 14400 s in hours
    assert air.get_ydata()[-1] == pytest.approx(air_c(14400.0))
    for ax in fig.axes:  # each release a vertical line at its hour
        vertical = [ln.get_xdata()[0] for ln in ax.lines[1:]]
        assert vertical == pytest.approx([r / 3600.0 for r in RELEASES])
    with Image.open(path) as im:
        assert im.size[1] > 1.5 * im.size[0]  # seven panels stacked


def test_timeline_of_an_old_run_keeps_four_panels(old_run, tmp_path, captured_figure):
    from snowslide.plots import timeline_plot

    timeline_plot(old_run, tmp_path / "timeline.png")
    (fig,) = captured_figure
    assert len(fig.axes) == 4 and fig.axes[-1].get_xlabel() == "time [h]"
    assert all(len(ax.lines) == 1 for ax in fig.axes)  # no release lines


def test_a_later_frame_without_the_field_is_one_line(old_run, tmp_path, capsys):
    """Only the first frame is checked up front; a later frame without the
    field stops the render with the same one line, naming that frame."""
    run = copy_run(old_run, tmp_path)
    first = frame_paths(run)[0]
    frame = load_frame(first)
    frame["temperature"] = np.full(len(frame["x"]), -3.0)
    write_frame(run, 0, frame)
    args = ["--preview", "--color", "temperature", "--max-frames", "3", *SIZE]
    assert main(["render", str(run), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'temperature'" in err
    assert "frame_00000" not in err and "frame_" in err


CAPTION = re.compile(r"^\d+:\d\d:\d\d(\.\d\d)?  air [+-]\d+\.\d °C$")


def test_default_size_is_720p_video_at_30_fps_and_a_captioned_sheet(
    thaw_run, tmp_path, monkeypatch
):
    """No --width/--height: 1280 x 720 frames, video and panels; the sheet's
    8-12 panels and every video frame carry the time and the air temperature."""
    import imageio.v2 as iio

    from snowslide.render import pipeline

    seen: dict[str, list] = {}

    def spy(name, original):
        def wrapper(*args, **kwargs):
            seen[name] = [args, kwargs]
            return original(*args, **kwargs)

        monkeypatch.setattr(pipeline, name, wrapper)

    spy("contact_sheet", pipeline.contact_sheet)
    spy("write_video", pipeline.write_video)
    run = copy_run(thaw_run, tmp_path)
    args = ["--preview", "--max-frames", "12", "--workers", "1", "--quiet"]
    assert main(["render", str(run), *args]) == 0
    pngs = sorted((run / "render").glob("frame_*.png"))
    assert rgb(pngs[0]).shape == (720, 1280, 3)
    reader = iio.get_reader(run / "snow.mp4")
    try:
        meta = reader.get_meta_data()
        assert meta["fps"] == pytest.approx(30.0) and meta["size"] == (1280, 720)
    finally:
        reader.close()
    (_, _, _, captions, holds), _ = seen["write_video"]
    assert len(captions) == len(holds) == len(pngs)
    assert all(CAPTION.match(c) for c in captions), captions
    t = [float(load_frame(p)["t"]) for p in frame_paths(run)]
    picked = [int(p.stem.split("_")[1]) for p in pngs]
    for k, c in zip(picked, captions, strict=True):  # each its frame's time, air
        assert c == select.caption(t[k], air_c(t[k]))
    chosen = seen["contact_sheet"][1]["chosen"]
    fewest, most = select.SHEET_PANELS
    assert fewest <= len(chosen) <= most
    assert seen["contact_sheet"][1]["labels"] == captions
    sheet = rgb(run / "contact_sheet.png")
    _, boxes, label = sheet_layout((1280, 720), len(chosen), 4)
    for left, _, right, bottom in boxes:  # a caption in dark text under each
        strip = sheet[bottom : bottom + label, left:right]
        assert (strip.mean(axis=2) < 0.4).sum() > 100
