"""Which frames of a long run to render, which to show on the contact sheet,
and their captions.

A thaw run (weather on) holds hours of slow frames (one every ~600 s while the
snow rests) and bursts of dynamic frames (1/30 s) around each release, 1,000 to
3,000 frames in all. Rendering all is too slow (POV-Ray ~0.5-1 s a frame a
core), so ``--max-frames N`` keeps N: the first and the last frame, the frames
around each release (``summary.json`` ``releases[].t``), and the rest evenly
spread in frame index (so the dense dynamic bursts get their share).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.io.frames import load_frame

MAX_FRAMES = 150  # default --max-frames: ~2 min of POV-Ray on 2 cores
AROUND = 3  # frames kept before and after each release
AFTER_S = 0.5  # [s] after a release: the block in the air (a 3 m eave: ~0.8 s fall)
SHEET_PANELS = (8, 12)  # fewest and most panels of a sheet with releases
VIDEO_FPS = 30.0  # [1/s] the video's frame rate (issue 34)
TIMELAPSE_FPS = 10.0  # [1/s] a time-lapse's slow frames go by at this rate
REALTIME_HOLD_S = 1.0  # [s] the longest a frame of a real-time video is shown


def is_thaw(summary: dict[str, Any]) -> bool:
    """A run with the thaw model's outputs (releases or a two-clock timeline)."""
    rows = summary.get("timeline") or []
    return "releases" in summary or any("clock" in r or "air_c" in r for r in rows)


def releases(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """``summary['releases']`` (empty for a run without them)."""
    return [r for r in summary.get("releases") or [] if "t" in r]


def frame_times(frames: Sequence[Path], summary: dict[str, Any]) -> np.ndarray:
    """(F,) time of every frame [s]: the timeline's when it has one row a frame
    (no frame file opened), else read from the frames."""
    rows = summary.get("timeline") or []
    if len(rows) == len(frames) and all("t" in r for r in rows):
        return np.array([float(r["t"]) for r in rows])
    return np.array([float(load_frame(p)["t"]) for p in frames])


def release_frames(
    t: np.ndarray, t_release: float, clocks: Sequence[str | None] | None = None
) -> tuple[int, int, int, int]:
    """Positions in ``t`` of one release: (the frame at rest before its dynamic
    episode, the episode's first frame, the release frame (the first at or
    after ``t_release``), the frame nearest AFTER_S later).

    clocks : each frame's clock (``"slow"``/``"dynamic"``, the timeline's);
             without them the episode is taken to start at the release frame
    A release is recorded when most of the block has left the roof, so the
    episode began earlier: the frame before it shows the snow at rest.
    """
    j = min(int(np.searchsorted(t, t_release, side="left")), len(t) - 1)
    start = j
    if clocks is not None:
        while start > 0 and clocks[start - 1] == "dynamic":
            start -= 1
    late = max(int(np.argmin(np.abs(t - (t_release + AFTER_S)))), j)
    return max(start - 1, 0), start, j, late


def _neighbours(
    t: np.ndarray, t_release: float, around: int, clocks: Sequence | None
) -> list[list[int]]:
    """Rings of positions in ``t`` around one release: [the rest frame before
    its episode, the release frame], [the episode's start, AFTER_S later],
    [the frame before and after the release frame], ... (``around`` a side)."""
    before, start, j, late = release_frames(t, t_release, clocks)
    rings = [[before, j], [start, late]]
    rings += [[j - k, j + k - 1] for k in range(1, around + 1)]
    return [[p for p in ring if 0 <= p < len(t)] for ring in rings]


def select_frames(
    times: Sequence[float],
    release_times: Sequence[float] = (),
    max_frames: int = MAX_FRAMES,
    stride: int = 1,
    around: int = AROUND,
    release_mass: Sequence[float] | None = None,
    clocks: Sequence[str | None] | None = None,
) -> list[int]:
    """Indices (ascending) of the frames to render.

    times         : (F,) frame times [s], ascending
    release_times : the releases' times [s]
    max_frames    : the cap (0: no cap); a run within it renders every
                    ``stride``-th frame, as without a cap
    stride        : every stride-th frame first, then the cap
    release_mass  : [kg] per release: when the cap cannot hold every release's
                    neighbourhood, the heavier releases come first
    clocks        : (F,) each frame's clock, see :func:`release_frames`
    Returns       : first and last candidate, then ring by ring the frames
                    around each release, the rest evenly in frame index
    """
    if max_frames < 0 or stride < 1:
        raise ValueError(f"max_frames {max_frames}, stride {stride}: need >= 0, >= 1")
    cand = np.arange(0, len(times), stride)
    if max_frames == 0 or len(cand) <= max_frames:
        return [int(c) for c in cand]
    t = np.asarray(times, np.float64)[cand]
    keep = dict.fromkeys([0, len(cand) - 1][:max_frames])
    mass = list(release_mass) if release_mass is not None else []
    order = sorted(
        range(len(release_times)),
        key=lambda r: -float(mass[r]) if r < len(mass) else 0.0,
    )
    clk = None if clocks is None else [clocks[c] for c in cand]
    rings = [_neighbours(t, float(release_times[r]), around, clk) for r in order]
    for level in range(max((len(r) for r in rings), default=0)):
        for ring in rings:
            for pos in ring[level] if level < len(ring) else []:
                if len(keep) < max_frames:
                    keep.setdefault(pos)
    fill = _fill_gaps(sorted(keep), max_frames - len(keep))
    keep.update(dict.fromkeys(fill))
    return sorted(int(cand[p]) for p in keep)


def _fill_gaps(kept: list[int], n: int) -> list[int]:
    """``n`` more positions between the sorted ``kept`` ones, evenly in index:
    each gap gets a share of ``n`` in proportion to its free positions (largest
    remainders first), spread evenly across it."""
    free = np.array([b - a - 1 for a, b in zip(kept[:-1], kept[1:], strict=True)])
    if n <= 0 or free.sum() <= 0:
        return []
    share = n * free / free.sum()
    count = np.floor(share).astype(int)
    for g in np.argsort(-(share - count), kind="stable")[: n - count.sum()]:
        count[g] += 1
    out = []
    for (a, b), m in zip(zip(kept[:-1], kept[1:], strict=True), count, strict=True):
        step = (b - a) / (m + 1)  # >= 1: m <= b - a - 1
        out += [int(np.floor(a + k * step + 0.5)) for k in range(1, m + 1)]
    return out


def sheet_panels(
    times: Sequence[float],
    release_times: Sequence[float],
    clocks: Sequence[str | None] | None = None,
    release_mass: Sequence[float] | None = None,
    panels: tuple[int, int] = SHEET_PANELS,
) -> list[int]:
    """Contact-sheet panels of a run with releases, ``panels`` = (fewest, most):
    the first and the last frame; for the first release, then the others
    heaviest first (``release_mass`` [kg]; without it, in time order), the
    frame at rest before it and the frame nearest AFTER_S after it
    (:func:`release_frames`) while the sheet has room; then, while it has
    fewer than the fewest, the frame nearest the middle of the longest stretch
    of time between two panels. Each frame once, in time order; ``times`` /
    ``clocks`` are the rendered frames' (a run rendered with fewer frames gets
    fewer panels)."""
    fewest, most = panels
    t = np.asarray(times, np.float64)
    picks = dict.fromkeys([0, len(t) - 1])
    mass = list(release_mass) if release_mass is not None else []
    order = sorted(
        range(len(release_times)),
        key=lambda r: -float(mass[r]) if r < len(mass) else 0.0,
    )
    if order:  # the first release leads
        first = int(np.argmin(np.asarray(release_times, np.float64)))
        order = [first] + [r for r in order if r != first]
    for r in order:
        before, _, _, late = release_frames(t, float(release_times[r]), clocks)
        new = [p for p in (before, late) if p not in picks]
        if len(picks) + len(new) <= most:
            picks.update(dict.fromkeys(new))
    chosen = sorted(picks)
    while len(chosen) < min(fewest, len(t)):
        gaps = np.diff(t[chosen])
        for g in np.argsort(-gaps, kind="stable"):  # longest stretch first
            a, b = chosen[g], chosen[g + 1]
            if b - a > 1:
                inner = np.arange(a + 1, b)
                mid = 0.5 * (t[a] + t[b])
                chosen.append(int(inner[np.argmin(np.abs(t[inner] - mid))]))
                chosen.sort()
                break
        else:  # every frame is a panel already
            break
    return chosen


def video_holds(times: Sequence[float], fps: float, max_hold: int) -> list[int]:
    """Video frames each rendered frame is held for: its time to the next
    frame at ``fps`` (real speed: a dynamic frame 1/30 s long is one frame at
    30 fps), at least one and at most ``max_hold``; the last frame as the one
    before it.

    times    : (F,) rendered frame times [s], ascending
    max_hold : the most video frames one frame is held (a time-lapse's
               slow frames, hours apart, each go by in ``max_hold / fps`` s)
    """
    t = np.asarray(times, np.float64)
    if len(t) == 0:
        return []
    hold = np.clip(np.rint(np.diff(t) * fps), 1, max_hold).astype(int).tolist()
    return hold + [hold[-1] if hold else 1]


def clock_label(t: float) -> str:
    """``h:mm:ss`` of a time [s]; hundredths when it falls between seconds (a
    dynamic frame): ``1:05:00``, ``1:05:00.33``."""
    whole = abs(t - round(t)) < 5e-3
    total = round(t) if whole else t
    h, rem = divmod(total, 3600.0)
    m, s = divmod(rem, 60.0)
    sec = f"{int(s):02d}" if whole else f"{s:05.2f}"
    return f"{int(h)}:{int(m):02d}:{sec}"


def caption(t: float, air_c: float | None = None) -> str:
    """A frame's caption: its time and, when known, the air temperature."""
    text = clock_label(t)
    return text if air_c is None else f"{text}  air {air_c:+.1f} °C"


def air_at(summary: dict[str, Any], times: Sequence[float]) -> list[float | None]:
    """The timeline's ``air_c`` at each time (its nearest row), None without."""
    rows = [r for r in summary.get("timeline") or [] if "air_c" in r and "t" in r]
    if not rows:
        return [None] * len(times)
    tl = np.array([float(r["t"]) for r in rows])
    air = [float(r["air_c"]) for r in rows]
    return [air[int(np.argmin(np.abs(tl - float(t))))] for t in times]
