"""A run's entry points: the scenario's scene stepped frame by frame into
its folder by the one loop of simulate.job.

``run`` starts one, ``resume`` continues one from its checkpoint (or starts it
again when it was killed before its first checkpoint); both give the same
frames bit for bit. SIGINT/SIGTERM are caught from before the quiet start on,
and the loop steps in calls of about a quarter of a second (simulate.calls),
so a signal stops a run within about a second however long a frame takes.
"""

from __future__ import annotations

import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.config import Scenario, ScenarioError
from snowslide.constants import SCENARIO_FILE
from snowslide.errors import Interrupted, RunError
from snowslide.io import checkpoint
from snowslide.simulate import folder
from snowslide.simulate.job import Job
from snowslide.simulate.signals import StopNow, StopSignals


def run(
    scenario: Scenario | None = None,
    out: str | Path = "out",
    *,
    force: bool = False,
    progress: bool = False,
) -> dict[str, Any]:
    """Simulate a scenario (default: :meth:`Scenario.default`) into the run
    folder ``out``; returns the summary."""
    wall0 = time.perf_counter()
    scenario = (scenario or Scenario.default()).resolved()
    out = folder.prepare_out(out, force)
    with StopSignals(out) as stop:
        try:
            return _fresh(scenario, out, wall0, progress, stop)
        except StopNow as exc:  # a signal while it got ready: nothing to save
            raise Interrupted(str(exc)) from None


def _fresh(
    scenario: Scenario, out: Path, wall0: float, progress: bool, stop: StopSignals
):
    """A run from its first frame: scenario.toml before anything else, so a
    run killed at any moment after this can be resumed."""
    folder.write_scenario(out, scenario.to_toml())
    job = Job(scenario, out, settle_first=scenario.simulation.settle, stop=stop)
    folder.write_model(out, job.engine.model)
    return job.loop(wall0=wall0, progress=progress)


def _same_roof(out: Path, model) -> None:
    """Refuse to resume a mesh-roof run whose mesh file no longer gives the
    roof the run started on (its geometry.npz)."""
    from snowslide.io.geometry import load_geometry

    if not model.roof.is_mesh:
        return
    saved = load_geometry(out)
    if saved.tri.shape != model.roof.tri.shape or not np.array_equal(
        saved.tri, model.roof.tri
    ):
        raise RunError(
            f"{out}: roof.mesh {model_source(out)} no longer gives the roof this "
            "run started on (its geometry.npz): restore the file, or start again"
        )


def model_source(out: Path) -> str:
    import tomllib

    try:
        roof = tomllib.loads((out / SCENARIO_FILE).read_text("utf-8"))["roof"]
        return repr(roof.get("mesh", ""))
    except (OSError, KeyError, ValueError):
        return "(unknown)"


def resume(out: str | Path, *, progress: bool = False) -> dict[str, Any]:
    """Continue an interrupted run from its last checkpoint (bit for bit); a run
    killed before its first checkpoint starts again from its resolved scenario."""
    with StopSignals(out) as stop:
        try:
            return _resume(Path(out), progress, stop)
        except StopNow as exc:  # a signal while it got ready: nothing to save
            raise Interrupted(str(exc)) from None


def _resume(out: Path, progress: bool, stop: StopSignals) -> dict[str, Any]:
    wall0 = time.perf_counter()
    stop.phase = "while loading its checkpoint"
    try:
        scenario = Scenario.from_toml(out / SCENARIO_FILE).resolved()
    except ScenarioError as exc:
        raise RunError(f"{out}: not a resumable run folder ({exc})") from None
    try:
        saved = checkpoint.load(out)
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
        raise RunError(
            f"{out}: checkpoint.npz is unreadable ({exc}); start the run again "
            f"with snowslide run"
        ) from None
    stop.phase = "before stepping"
    if saved is None:  # killed before its first checkpoint: start it again
        folder.clear_outputs(out)
        return _fresh(scenario, out, wall0, progress, stop)
    arrays, meta = saved
    job = Job(scenario, out, settle_first=False, stop=stop)
    _same_roof(out, job.engine.model)
    try:
        job.restore(arrays, meta)
    except (KeyError, ValueError) as exc:
        raise RunError(
            f"checkpoint's {exc.args[0]!r} is missing or does not fit this "
            "scenario: written by another version?"
        ) from None
    job.log.info("resumed after frame %d, t = %.4f s", meta["frame"], job.engine.t)
    return job.loop(wall0=wall0, progress=progress)
