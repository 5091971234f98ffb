"""Interrupted runs: SIGKILL mid-run + resume is bit for bit; SIGINT stops cleanly."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from snowslide.io import frame_paths, load_summary

SCENE = [
    "--set",
    "snowpack.nx=6",
    "--set",
    "snowpack.ny=4",
    "--set",
    "snowpack.nz=2",
    "--set",
    "simulation.checkpoint_every=4",
    "--set",
    "simulation.threads=1",
]


def snowslide(*args: str | Path) -> list[str]:
    return [sys.executable, "-m", "snowslide.cli", *map(str, args)]


def start_and_wait(out: Path, duration: float, min_frames: int) -> subprocess.Popen:
    proc = subprocess.Popen(
        snowslide(
            "run",
            "--out",
            out,
            "--quiet",
            *SCENE,
            "--set",
            f"simulation.duration={duration}",
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 240
    while len(frame_paths(out)) < min_frames:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "run made no progress"
        time.sleep(0.05)
    return proc


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "run"
    subprocess.run(
        snowslide(
            "run", "--out", out, "--quiet", *SCENE, "--set", "simulation.duration=6.0"
        ),
        check=True,
    )
    return out


def test_sigkill_then_resume_gives_the_frames_of_an_uninterrupted_run(
    reference, tmp_path, same_frames
):
    out = tmp_path / "run"
    proc = start_and_wait(out, 6.0, min_frames=11)  # past two checkpoints (4, 8)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    assert (out / "checkpoint.npz").exists()
    assert not load_summary(out)["complete"]
    done = subprocess.run(
        snowslide("resume", out, "--quiet"), capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    same_frames(reference, out)  # bitwise
    s_ref, s = load_summary(reference), load_summary(out)
    assert s["complete"] and s["timeline"] == s_ref["timeline"]
    assert s["steps"] == s_ref["steps"]
    assert not (out / "checkpoint.npz").exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_cleanly_and_says_how_to_resume(tmp_path, sig):
    out = tmp_path / "run"
    proc = start_and_wait(out, 60.0, min_frames=3)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert "Traceback" not in err
    assert f"snowslide resume {out}" in err
    assert (out / "checkpoint.npz").exists()
    info = subprocess.run(snowslide("info", out), capture_output=True, text=True)
    assert info.returncode == 0 and "INCOMPLETE" in info.stdout


def test_resume_without_checkpoint_is_a_clear_error(tmp_path):
    proc = subprocess.run(snowslide("resume", tmp_path), capture_output=True, text=True)
    assert proc.returncode == 1
    assert (
        proc.stderr.startswith("snowslide: error:") and "Traceback" not in proc.stderr
    )
