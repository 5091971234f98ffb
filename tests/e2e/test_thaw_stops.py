"""The thaw (the default scene) refuses a runaway step count before stepping,
and SIGTERM stops it within about a second in every phase: settling, a slow
step, a dynamic episode, leaving a folder that ``snowslide resume`` continues
(DESIGN §7, simulate.thaw)."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import CLI_TIMEOUT, SHED, assert_one_error_line, cli_argv, run_cli
from snowslide.io import checkpoint, frame_paths

pytestmark = pytest.mark.heavy  # thaw runs of the default scene: a minute each

EXIT_FAILED, EXIT_INTERRUPTED = 1, 130
# a signal is seen between compiled calls of about 0.25 s (simulate.calls) and
# the checkpoint is written in well under a second; 15 s leaves room for a
# loaded 2-core machine and stays far below what each phase would take
# unstopped (a minute or more, see each test)
STOP_WITHIN = 15.0  # [s]


def _start(out: Path, *sets: str) -> subprocess.Popen:
    args = [a for s in sets for a in ("--set", s)]
    return subprocess.Popen(
        cli_argv("run", SHED, "--out", out, "--quiet", *args),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(proc: subprocess.Popen, ready) -> None:
    """Until ``ready()``; the run must get there within CLI_TIMEOUT (a cold
    compile of the thaw's kernels on a busy machine)."""
    deadline = time.monotonic() + CLI_TIMEOUT
    while not ready():
        if proc.poll() is not None:
            pytest.fail(f"the run ended first: {proc.communicate()}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"the run did not reach the phase: {proc.communicate()}")
        time.sleep(0.05)


def _log_says(out: Path, text: str):
    return lambda: (out / "run.log").exists() and text in (out / "run.log").read_text()


def _stop(proc: subprocess.Popen) -> tuple[float, str]:
    """SIGTERM; (seconds until the process ended, its stderr)."""
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    return time.monotonic() - sent, err


def _stopped_cleanly(proc, took: float, err: str, out: Path) -> None:
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"snowslide resume {out}" in lines[0], err
    assert took < STOP_WITHIN, took


def test_a_runaway_step_of_the_thaw_is_refused_before_stepping(tmp_path):
    """bonds.stiffness = 1e19 makes dt ~4e-11 s: one dynamic episode of the
    thaw (up to 30 s) would be ~7e11 steps, months of stepping."""
    out = tmp_path / "run"
    line = assert_one_error_line(
        run_cli("run", "--out", out, "--quiet", "--set", "bonds.stiffness=1e19"),
        EXIT_FAILED,
        ("steps of dt =", "dynamic episode", "bonds.stiffness", "simulation.max_steps"),
    )
    assert "days of stepping" in line
    assert not frame_paths(out)  # refused before the first frame


def test_sigterm_between_slow_steps_checkpoints_the_slow_clock(tmp_path):
    """On the slow clock (thermal.slow_step = 1 s: 8 h are 28,800 slow steps,
    many minutes) SIGTERM stops after the slow step under way."""
    out = tmp_path / "run"
    proc = _start(out, "simulation.settle=false", "thermal.slow_step=1.0")
    _wait_for(proc, lambda: len(frame_paths(out)) >= 1)  # frame 0: slow clock on
    time.sleep(1.0)
    took, err = _stop(proc)
    _stopped_cleanly(proc, took, err, out)
    arrays, meta = checkpoint.load(out)
    assert meta["mode"] == "slow" and meta["step"] > 0  # slow steps were taken
    assert np.isfinite(arrays["x"]).all()


def test_sigterm_mid_dynamic_frame_stops_and_resume_goes_on(tmp_path):
    """Weak bonds break in the first slow step (no quiet start): a dynamic
    episode whose first frame (output.frame_interval = 30 s) is ~4e4 steps of
    2,184 particles, half a minute or more in one frame. SIGTERM stops inside
    that frame; resume continues the frame (its step count from the episode's
    first step), which is seen here by its log line and a second SIGTERM."""
    out = tmp_path / "run"
    sets = ("simulation.settle=false", "bonds.tensile_scale=0.001")
    proc = _start(out, *sets, "output.frame_interval=30")
    _wait_for(proc, _log_says(out, ": dynamic"))
    time.sleep(1.0)
    took, err = _stop(proc)
    _stopped_cleanly(proc, took, err, out)
    _, meta = checkpoint.load(out)
    assert meta["mode"] == "dynamic"
    steps_per_frame = round(30 / meta["summary"]["dt"])
    assert (meta["step"] - meta["step_base"]) % steps_per_frame != 0  # mid-frame
    again = subprocess.Popen(
        cli_argv("resume", out, "--quiet"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for(again, _log_says(out, "resumed after frame"))
    took, err = _stop(again)
    _stopped_cleanly(again, took, err, out)


def test_sigterm_while_settling_stops_and_resume_starts_again(tmp_path):
    """At dt = 1e-6 s the quiet start is up to 5e5 steps of 2,184 particles
    (minutes); SIGTERM ends it at once, and the folder is resumable (resume
    starts a run stopped before its first frame again). Last in this file:
    settling compiles the kernels in its first call, which the runs above
    have put in numba's cache."""
    out = tmp_path / "run"
    proc = _start(out, "simulation.dt=1e-6", "simulation.max_steps=0")
    _wait_for(proc, _log_says(out, "settling"))
    time.sleep(0.5)
    took, err = _stop(proc)
    _stopped_cleanly(proc, took, err, out)
    assert "while settling" in err and not frame_paths(out)
    assert (out / "scenario.toml").exists() and checkpoint.load(out) is None
