"""Snow guards through the CLI: a run killed after a guard has failed resumes
bit for bit (guard state in the checkpoint), and the run folder carries the
guards for render (DESIGN §8, §9, §11)."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest

from cli_helpers import cli_argv
from snowslide.io import frame_paths, load_summary
from snowslide.io.guards import GUARDS_CSV, load_guards

pytestmark = pytest.mark.heavy  # two runs and a kill: ./dev test --quick skips it

# a block dropped from 5 mm onto a rail of 150 N capacity, which fails on the
# strike (t ~ 0.04 s, frame 1), then caught by a fence 0.5 m lower
SCENE = """
[simulation]
duration = 2.0
settle = false
threads = 1
checkpoint_every = 4

[roof]
pitch_deg = 40.0
mu_static = 0.0
mu_kinetic = 0.0
adhesion = 0.0
freeze_strength = 0.0

[snowpack]
nx = 8
ny = 6
nz = 2
radius = 0.04
eave_gap = 0.705

[[guards]]
kind = "rail"
slope_distance = 0.7
capacity_n = 150.0

[[guards]]
kind = "fence"
slope_distance = 0.2
"""


@pytest.fixture(scope="module")
def scene(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("scene") / "guards.toml"
    path.write_text(SCENE, encoding="utf-8")
    return path


def test_a_run_killed_after_a_guard_failed_resumes_bit_for_bit(
    scene, tmp_path, same_frames
):
    ref = tmp_path / "ref"
    subprocess.run(cli_argv("run", scene, "--out", ref, "--quiet"), check=True)
    cut = tmp_path / "cut"
    proc = subprocess.Popen(cli_argv("run", scene, "--out", cut, "--quiet"))
    deadline = time.monotonic() + 240
    while len(frame_paths(cut)) < 11:  # past the checkpoints of frames 4 and 8
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "run made no progress"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (cut / "checkpoint.npz").exists()
    done = subprocess.run(cli_argv("resume", cut, "--quiet"), capture_output=True,
                          text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    same_frames(ref, cut)
    s_ref, s = load_summary(ref), load_summary(cut)
    assert s["timeline"] == s_ref["timeline"]
    assert s["guards"] == s_ref["guards"]  # peaks, failure time, rest loads
    rail, fence = s["guards"]
    assert rail["failed"] and 0.0 < rail["failed_t"] < 4 / 30  # before frame 4
    assert not fence["failed"] and fence["rest_force_n"] > 0.0
    assert (cut / GUARDS_CSV).read_text() == (ref / GUARDS_CSV).read_text()
    g = load_guards(cut)
    assert list(g.kind) == ["rail", "fence"] and g.n_plates == 2
