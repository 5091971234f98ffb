"""Frame selection for long (thaw) runs, captions, the colour scales and the
coloured ``mesh2`` text of ``snowslide render`` (no POV-Ray, no run folder)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from snowslide.cli import render as render_cli
from snowslide.render import colour, pipeline, povray, select
from snowslide.surface import Mesh


def thaw_times() -> tuple[np.ndarray, list[float]]:
    """A thaw run's frame times: slow frames every 600 s, and a 3 s burst of
    dynamic frames at 1/30 s around each of two releases."""
    releases = [6000.5, 10800.2]
    t = list(np.arange(0.0, 6000.0, 600.0))
    t += list(6000.0 + np.arange(90) / 30.0)
    t += list(np.arange(6600.0, 10800.0, 600.0))
    t += list(10800.0 + np.arange(90) / 30.0)
    t += list(np.arange(11400.0, 14401.0, 600.0))
    return np.array(t), releases


def neighbourhood(t: np.ndarray, t_release: float, around: int) -> set[int]:
    j = int(np.searchsorted(t, t_release))
    late = int(np.argmin(np.abs(t - (t_release + select.AFTER_S))))
    return set(range(j - around, j + around)) | {late}


@pytest.mark.parametrize("cap", [20, 40, 150])
def test_selection_keeps_ends_and_release_neighbourhoods_within_the_cap(cap):
    t, releases = thaw_times()
    picked = select.select_frames(t, releases, max_frames=cap)
    assert len(picked) == min(cap, len(t))
    assert picked == sorted(set(picked))  # ascending, each frame once
    assert picked[0] == 0 and picked[-1] == len(t) - 1
    for t_release in releases:
        assert neighbourhood(t, t_release, select.AROUND) <= set(picked)


def test_selection_fills_the_rest_evenly_in_frame_index():
    t, releases = thaw_times()
    cap = 40
    picked = np.array(select.select_frames(t, releases, max_frames=cap))
    fixed = {0, len(t) - 1}
    for t_release in releases:
        fixed |= neighbourhood(t, t_release, select.AROUND)
    n_fill = cap - len(fixed)
    spacing = (len(t) - len(fixed)) / n_fill  # free frames per filled frame
    gaps = np.diff(picked)
    # even in index: no gap wider than the even spacing plus one frame (the
    # share of a gap is rounded to whole frames, then each position)
    assert gaps.max() <= spacing + 1
    # and so the dense dynamic bursts (180 of 209 frames) get most of them
    rest = [p for p in picked if p not in fixed]
    dynamic = np.diff(t, prepend=-1.0)[rest] < 1.0
    assert dynamic.mean() > 0.6


def test_small_cap_keeps_the_heavier_release_first():
    t, releases = thaw_times()
    picked = set(select.select_frames(t, releases, 6, release_mass=[1.0, 9.0]))
    j0, j1 = (int(np.searchsorted(t, r)) for r in releases)
    assert {0, len(t) - 1, j1 - 1, j1} <= picked  # the 9 kg release's ring 1
    assert {j0 - 1, j0} <= picked  # then the 1 kg release's


def test_stride_first_then_cap_and_no_cap_is_stride_alone():
    t, releases = thaw_times()
    assert select.select_frames(t, releases, 0, stride=3) == list(range(0, len(t), 3))
    assert select.select_frames(t, [], 1000, stride=4) == list(range(0, len(t), 4))
    picked = select.select_frames(t, releases, 30, stride=2)
    assert len(picked) == 30 and all(p % 2 == 0 for p in picked)
    assert picked[0] == 0 and picked[-1] == (len(t) - 1) // 2 * 2


def test_old_run_without_releases_spreads_evenly():
    t = np.arange(1000) / 30.0
    picked = select.select_frames(t, [], max_frames=10)
    assert picked == [0, 111, 222, 333, 444, 555, 666, 777, 888, 999]


def test_sheet_panels_are_before_and_after_each_release():
    t, releases = thaw_times()
    panels = select.sheet_panels(t, releases)
    j0, j1 = (int(np.searchsorted(t, r)) for r in releases)
    late0 = int(np.argmin(np.abs(t - (releases[0] + select.AFTER_S))))
    late1 = int(np.argmin(np.abs(t - (releases[1] + select.AFTER_S))))
    story = [0, j0 - 1, late0, j1 - 1, late1, len(t) - 1]
    assert set(story) <= set(panels)
    assert t[j0 - 1] < releases[0] < t[late0]  # just before, and on its way
    # two releases give six; the sheet takes its fewest, eight, filling the
    # longest stretches of time at their middles: 0-6000.47 s (no clocks: the
    # frame before the release) and 6001-10200 s
    assert len(panels) == select.SHEET_PANELS[0] and panels == sorted(set(panels))
    extra = sorted(set(panels) - set(story))
    assert list(t[extra]) == [3000.0, 8400.0]  # slow frames nearest 3000.2, 8100.5


def test_sheet_of_many_releases_has_the_first_and_the_heaviest():
    bursts = np.arange(9 * 90) / 30.0 % 3.0 + 600.5 * np.repeat(np.arange(1, 10), 90)
    t = np.sort(np.concatenate([np.arange(0.0, 14401.0, 600.0), bursts]))
    releases = [600.5 * k + 1.0 for k in range(1, 10)]
    mass = [1.0, 5.0, 2.0, 9.0, 3.0, 8.0, 4.0, 7.0, 6.0]
    panels = select.sheet_panels(t, releases, release_mass=mass)
    fewest, most = select.SHEET_PANELS
    assert fewest <= len(panels) <= most
    assert panels[0] == 0 and panels[-1] == len(t) - 1
    shown = [r for r in releases if np.any((t[panels] > r) & (t[panels] < r + 1))]
    # the first release, then the heaviest four (9, 8, 7, 6 kg) fill 12
    assert shown == [releases[k] for k in (0, 3, 5, 7, 8)]
    # a run rendered with few frames: each frame at most once
    assert select.sheet_panels(t[:5], releases[:1]) == [0, 1, 2, 3, 4]


def test_video_holds_are_real_time_capped():
    t = [0.0, 600.0, 600.0 + 1 / 30, 600.0 + 2 / 30, 600.3, 1200.0]
    assert select.video_holds(t, 30.0, 3) == [3, 1, 1, 3, 3, 3]
    assert select.video_holds(np.arange(5) * 0.1, 30.0, 30) == [3] * 5
    assert select.video_holds([5.0], 30.0, 3) == [1]


def test_before_a_release_is_the_rest_frame_before_its_episode():
    """A release is recorded when the block is mostly off the roof, mid-way
    through its dynamic episode: the frame before the episode shows the snow at
    rest, and it is kept and shown."""
    t, releases = thaw_times()
    clocks = [
        "dynamic" if 6000 <= x < 6003 or 10800 <= x < 10803 else "slow" for x in t
    ]
    rest, start = int(np.searchsorted(t, 5400.0)), int(np.searchsorted(t, 6000.0))
    j = int(np.searchsorted(t, releases[0]))
    assert (t[rest], t[start], j - start) == (5400.0, 6000.0, 15)
    assert select.release_frames(t, releases[0], clocks)[:3] == (rest, start, j)
    assert rest in select.sheet_panels(t, releases, clocks)
    assert j - 1 not in select.sheet_panels(t, releases, clocks)
    picked = select.select_frames(t, releases, max_frames=20, clocks=clocks)
    assert {rest, start, j} <= set(picked)
    # without clocks the release frame's predecessor stands in
    assert j - 1 in select.sheet_panels(t, releases)


@pytest.mark.parametrize(
    ("t", "text"),
    [
        (0.0, "0:00:00"),
        (600.0, "0:10:00"),
        (3725.0, "1:02:05"),
        (6000.5, "1:40:00.50"),
        (36000.0 + 1 / 30, "10:00:00.03"),
    ],
)
def test_clock_label(t, text):
    assert select.clock_label(t) == text


def test_caption_and_air_from_the_timeline():
    summary = {"timeline": [{"t": 0.0, "air_c": -5.0}, {"t": 600.0, "air_c": 1.25}]}
    air = select.air_at(summary, [0.0, 590.0])
    assert air == [-5.0, 1.25]
    assert select.caption(590.0, air[1]) == "0:09:50  air +1.2 °C"
    assert select.air_at({"timeline": [{"t": 0.0}]}, [0.0]) == [None]
    assert select.is_thaw({"releases": [], "timeline": []})
    assert not select.is_thaw({"timeline": [{"t": 0.0, "bonds": 3}]})


def test_colour_scales_map_known_values():
    temp, wet = colour.SCALES["temperature"], colour.SCALES["moisture"]
    assert (temp.lo, temp.hi, wet.lo, wet.hi) == (-10.0, 0.0, 0.0, 0.15)
    rgb = temp.colours(np.array([-10.0, -5.0, 0.0, -30.0, 4.0]))
    np.testing.assert_allclose(rgb[0], temp.stops[0])
    np.testing.assert_allclose(rgb[1], colour.SNOW_WHITE)  # the middle stop
    np.testing.assert_allclose(rgb[2], temp.stops[-1])
    np.testing.assert_allclose(rgb[3], rgb[0])  # clipped below
    np.testing.assert_allclose(rgb[4], rgb[2])  # and above
    assert rgb[2, 0] > 0.8 > rgb[2, 2]  # the melting point is red
    dry, soaked = wet.colours(np.array([0.0, 0.15]))
    np.testing.assert_allclose(dry, colour.SNOW_WHITE)  # dry snow is snow white
    assert soaked[2] > 0.7 > soaked[0]  # wet is blue
    assert list(wet.levels(np.array([-1.0, 0.0, 0.075, 0.15, 1.0]))) == [
        0, 0, 32, 63, 63,
    ]  # fmt: skip


def test_vertex_values_interpolate_the_nearest_particles():
    centres = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [5.0, 5.0, 5.0]])
    values = np.array([-8.0, -2.0, 0.0])
    on = colour.vertex_values(centres[:1], centres, values)
    assert on[0] == pytest.approx(-8.0, abs=1e-6)  # 1e-9 m floor on the distance
    mid = colour.vertex_values(np.array([[0.5, 0.0, 0.0]]), centres, values, k=2)
    assert mid[0] == pytest.approx(-5.0)  # equal distances: the plain mean
    quarter = colour.vertex_values(np.array([[0.25, 0.0, 0.0]]), centres, values, 2)
    assert quarter[0] == pytest.approx((-8.0 / 0.25 - 2.0 / 0.75) / (4 + 4 / 3))


TRIANGLES = Mesh(
    np.array([[0.0, 0, 0], [1.25, 0, 0], [0, 1, 0.5], [1, 1, 1]]),
    np.array([[0, 1, 2], [1, 3, 2]]),
    np.array([[0, 0, 1.0], [0, 0, 1], [0, 0.6, 0.8], [0, 0, 1]]),
)
# frame_text(TRIANGLES) as written before --color existed (git ea7b868)
SNOW_FRAME_TEXT = (
    '#include "scene.inc"\nmesh2 {\n vertex_vectors { 4,\n<0.0000,0.0000,0.0000>,'
    "\n<1.2500,0.0000,0.0000>,\n<0.0000,1.0000,0.5000>,\n<1.0000,1.0000,1.0000>\n }"
    "\n normal_vectors { 4,\n<0.000,0.000,1.000>,\n<0.000,0.000,1.000>,"
    "\n<0.000,0.600,0.800>,\n<0.000,0.000,1.000>\n }\n face_indices { 2,\n<0,1,2>,"
    "\n<1,3,2>\n }\n texture { Snow }\n}\n"
)


def test_snow_frame_text_is_unchanged():
    assert povray.frame_text(TRIANGLES) == SNOW_FRAME_TEXT


def test_coloured_mesh2_has_a_texture_list_and_three_indices_a_face():
    scale = colour.SCALES["temperature"]
    text = povray.frame_text(TRIANGLES, (scale, np.array([-10.0, -5.0, 0.0, -2.5])))
    assert f"texture_list {{ {colour.LEVELS}," in text
    assert text.count("texture { SnowMatte pigment { rgb") == colour.LEVELS
    assert "<0,1,2>,0,32,63,\n<1,3,2>,32,47,63\n" in text
    assert text.startswith(SNOW_FRAME_TEXT.split(" face_indices")[0])


def test_cli_defaults_match_the_modules():
    assert render_cli.MAX_FRAMES == select.MAX_FRAMES
    assert render_cli.COLORS == colour.COLORS
    assert (render_cli.WIDTH, render_cli.HEIGHT) == (pipeline.WIDTH, pipeline.HEIGHT)
    assert (pipeline.WIDTH, pipeline.HEIGHT) == (1280, 720)  # the 720p
    parser = argparse.ArgumentParser()
    handlers = render_cli.register(parser.add_subparsers())
    args = parser.parse_args(["render", "run"])
    assert (args.width, args.height) == (1280, 720) and "render" in handlers
