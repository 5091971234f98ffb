"""The one check of a run folder that every reader makes (render, export,
plot, info, hazard): one-line errors for a folder that is not a run."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from snowslide.constants import SCENARIO_FILE, SUMMARY_FILE
from snowslide.io.frames import frame_paths, load_frame


class RunFolderError(ValueError):
    """A folder that cannot be read as a run; the message is one line."""


def check_run_dir(run_dir: str | Path, *, finished: bool = False) -> list[Path]:
    """The frame files of ``run_dir``, in order.

    finished : also require ``summary.json`` (a run that got to its end or
               stopped cleanly; ``snowslide info`` tells which)
    Raises :class:`RunFolderError` naming the folder and what is missing.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise RunFolderError(f"{run_dir}: no such run folder")
    paths = frame_paths(run_dir)
    if not paths:
        raise RunFolderError(
            f"{run_dir}: no frames/frame_NNNNN.npz (not a run folder?)"
        )
    if finished and not (run_dir / SUMMARY_FILE).is_file():
        raise RunFolderError(f"{run_dir}: no {SUMMARY_FILE}: is the run finished?")
    return paths


def frame_interval(run_dir: Path, paths: Sequence[Path]) -> float:
    """``output.frame_interval`` of the run [s] (from the frames if no scenario)."""
    try:
        with open(Path(run_dir) / SCENARIO_FILE, "rb") as fh:
            return float(tomllib.load(fh)["output"]["frame_interval"])
    except (OSError, KeyError, ValueError):
        if len(paths) > 1:
            return float(load_frame(paths[1])["t"] - load_frame(paths[0])["t"])
        return 1.0 / 30.0


def frame_clocks(
    frames: Sequence[Path], summary: dict[str, Any]
) -> list[str | None] | None:
    """Each frame's clock ("slow"/"dynamic") from the timeline (one row a
    frame), else None (a run without the two clocks: isothermal)."""
    rows = summary.get("timeline") or []
    if len(rows) != len(frames) or not any("clock" in r for r in rows):
        return None
    return [r.get("clock") for r in rows]
