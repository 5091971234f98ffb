"""Thaw runs end to end (DESIGN §7, §10): the default scene lets go block after
block as the air warms; snow frozen onto a 40-degree metal roof lets go as the
air passes about +2 C; a thaw run resumes bit for bit across clock switches."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import SHED, cli_argv
from snowslide.analysis.eave_speed import eave_crossings
from snowslide.config import Scenario
from snowslide.io import frame_paths, load_frame, load_summary
from snowslide.simulate import run

pytestmark = pytest.mark.heavy  # minutes: ./dev test --quick skips it

# a 1.2 m patch of the default roof: 432 particles of r = 5 cm, 3 layers,
# frozen on at -1 C
STRIP = {
    "snowpack.nx": 12, "snowpack.ny": 12, "snowpack.nz": 3,
    "snowpack.radius": 0.05, "roof.length": 1.6, "roof.width": 1.4,
}  # fmt: skip


# CI runs the default scene coarser (the issue's allowance: "CI may run it
# coarser with an override"): r = 10 cm in two layers, 4,620 particles of
# the same house, roof, snow and thaw, for 38 % of the full scene's particle
# steps (its slow clock takes the same steps at any resolution). Its strip
# lets go later (5.37 h, against 4.53 h at r = 7.5 cm: the two layers hold
# 10 % less snow, so the strip holds it to a warmer air, benchmarks/LOG.md);
# the contract below holds at both. The full scene: the slow test below.
COARSE = {
    "snowpack.radius": 0.1, "snowpack.nx": 44, "snowpack.ny": 29,
    "snowpack.nz": 2,
}  # fmt: skip


@pytest.fixture(scope="module", params=[
    pytest.param("coarse", id="coarse"),
    pytest.param("full", id="full", marks=pytest.mark.slow),
])  # fmt: skip
def default_run(request, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("thaw") / "run"
    scenario = Scenario.default()  # scenarios/default.toml
    if request.param == "coarse":
        scenario = scenario.with_overrides(COARSE)
    run(scenario, out=out)
    return out


def _first_water(summary) -> float:
    return min(e["t"] for e in summary["timeline"] if e["interface_water_kg"] > 0.0)


# the default scene's 8 h: minutes of a 2-core CI run
def test_default_scene_holds_until_its_cold_eave_lets_go(default_run):
    """The default scene from its restraint (DESIGN §4, §10): all of it on
    the roof and nothing split at t = 0; nothing leaves before its base holds
    water (the roof's heat brings it to 0 C within hours), and the cold
    eave's frozen strip holds the wet pack for a while after that; what
    leaves slides off at >= 0.7 of a point mass on the wet roof (0.98 when
    measured; a glide drag at every speed had let it creep over the eave at
    0.003 of that); >= 80 % off at the end; the slow clock carries the run."""
    summary = load_summary(default_run)
    frames = frame_paths(default_run)
    first = load_frame(frames[0])
    assert first["on_roof"].all()
    assert int(first["fragment"].max()) == 0  # nothing split
    releases = summary["releases"]
    assert releases
    assert min(r["t"] for r in releases) > _first_water(summary) + 300.0
    assert summary["fraction_off_roof"] >= 0.8
    assert summary["clock"]["slow_s"] > 10 * summary["clock"]["dynamic_s"]
    mu_wet = Scenario.default().resolved().roof.mu_wet
    assert eave_crossings(default_run, mu_wet).median_ratio() >= 0.7
    last = load_frame(frames[-1])
    assert float(last["temperature"].max()) <= 0.0  # snow is never above 0 C


@pytest.mark.xfail(
    strict=True,
    reason="the paper's block-after-block release does not come from the "
    "cold eave alone yet: the default pack lets go as one slab once its "
    "strip thaws (issue 33 items 2 and 8, open)",
)
def test_default_scene_lets_go_block_after_block(default_run):
    """The paper's phenomenon: at least three releases at distinct times,
    the first while >= 70 % is still on the roof."""
    summary = load_summary(default_run)
    first = load_frame(frame_paths(default_run)[0])
    releases = summary["releases"]
    assert len({round(r["t"]) for r in releases}) >= 3, releases
    mass = float(first["mass"].sum())
    t1 = releases[0]["t"]
    before = [e for e in summary["timeline"] if e["t"] < t1]
    assert before[-1]["released_kg"] <= 0.3 * mass


@pytest.mark.parametrize("pitch", [40.0])
def test_slide_onset_near_plus_two(tmp_path, pitch):
    """Snow frozen onto a metal roof lets go as the air passes about +2 C
    (Nakamura 1977, NIED). The roof's heat wets the base within the first
    hour, whatever the air does; what then holds the wet patch is its cold
    eave (the default scene's 0.65 m strip), which the outside air keeps
    frozen until it has warmed past 0 C: the onset is measured at +0.1 C
    with the 6 kPa freeze-strength estimate. The window [0, +4] C: the strip
    holds while the air is below 0 C, and Nakamura's about +2 C lies within
    what the freeze strength's uncertainty gives."""
    scenario = Scenario.from_toml(SHED).with_overrides(
        {**STRIP, "roof.pitch_deg": pitch, "simulation.duration": 6.0 * 3600}
    )
    summary = run(scenario, out=tmp_path / "run")
    onset = summary["slide_onset"]
    assert onset is not None
    assert 0.0 <= onset["air_c"] <= 4.0, onset


def test_isothermal_runs_have_no_clock():
    """weather.model = 'off' is today's one-clock run (no thaw keys)."""
    assert not Scenario().weather.on


@pytest.mark.parametrize("sleep", ["false", "true"], ids=["awake", "asleep"])
def test_thaw_resume_is_bit_for_bit(tmp_path, sleep):
    """SIGKILL in the middle of a thaw run, then resume: the frames equal an
    uninterrupted run's, across the switches between the clocks; with
    sleeping snow too (who sleeps is part of the checkpoint)."""
    sets = ["--set", f"simulation.sleep={sleep}",
        "--set", "snowpack.nx=6", "--set", "snowpack.ny=6", "--set", "snowpack.nz=2",
        "--set", "roof.length=1.2", "--set", "roof.width=1.0",
        "--set", "roof.walls=false", "--set", "roof.cold_eave=0.65",
        "--set", "simulation.duration=18000.0", "--set", "simulation.threads=1",
        "--set", "simulation.checkpoint_every=10",
        "--set", "output.slow_frame_interval=300.0",
        # the State's bits in the frames (float32 could round a difference away)
        "--set", "output.precision=float64",
    ]  # fmt: skip
    ref = tmp_path / "ref"
    subprocess.run(cli_argv("run", SHED, "--out", ref, "--quiet", *sets), check=True)
    cut = tmp_path / "cut"
    proc = subprocess.Popen(cli_argv("run", SHED, "--out", cut, "--quiet", *sets))
    deadline = time.monotonic() + 300
    while len(frame_paths(cut)) < 25:
        assert proc.poll() is None
        assert time.monotonic() < deadline
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    subprocess.run(cli_argv("resume", cut, "--quiet"), check=True)
    a, b = frame_paths(ref), frame_paths(cut)
    assert len(a) == len(b)
    clocks = {e["clock"] for e in load_summary(ref)["timeline"]}
    for pa, pb in zip(a, b, strict=True):
        fa, fb = load_frame(pa), load_frame(pb)
        for key in ("t", "x", "v", "temperature", "moisture"):
            assert np.array_equal(fa[key], fb[key]), (pa.name, key)
    assert clocks == {"slow", "dynamic"}  # the resumed part switches clocks
    steps = load_summary(cut)["particle_steps"]
    assert (steps["awake"] < steps["all"]) == (sleep == "true")


@pytest.fixture(scope="module")
def sleeping_run(tmp_path_factory) -> Path:
    """The coarse default scene with sleeping snow (kernels.sleep)."""
    out = tmp_path_factory.mktemp("thaw") / "asleep"
    scenario = Scenario.default().with_overrides({**COARSE, "simulation.sleep": True})
    run(scenario, out=out)
    return out


@pytest.mark.parametrize("default_run", ["coarse"], indirect=True)
def test_sleeping_snow_thaws_as_the_snow_stepped_throughout(default_run, sleeping_run):
    """Issue 36's contract for sleeping snow, on the coarse default scene
    against the same run with every particle stepped: the slide onset within
    one slow step, the released mass at every slow-clock frame within 5 % of
    the snow, the throw p95 within 5 %; and most particle-steps are saved
    (0.28 of them taken when measured)."""
    from snowslide.analysis.hazard import RoofInfo, hazard_figures

    off, on = load_summary(default_run), load_summary(sleeping_run)
    slow_step = Scenario.default().resolved().thermal.slow_step
    assert abs(on["slide_onset"]["t"] - off["slide_onset"]["t"]) <= slow_step
    total = float(load_frame(frame_paths(default_run)[0])["mass"].sum())
    released = {}
    for name, summary in (("off", off), ("on", on)):
        for e in summary["timeline"]:
            if e["clock"] == "slow":
                released.setdefault(e["t"], {})[name] = e["released_kg"]
    both = [v for v in released.values() if len(v) == 2]
    assert len(both) >= 40  # the 8 h at its 600 s frames
    for v in both:
        assert abs(v["on"] - v["off"]) <= 0.05 * total
    throws = []
    for run_dir in (default_run, sleeping_run):
        fig, _ = hazard_figures(run_dir, RoofInfo.from_run(run_dir))
        throws.append(fig["throw_p95_m"])
    assert throws[1] == pytest.approx(throws[0], rel=0.05)
    steps = on["particle_steps"]
    assert steps["awake"] < 0.5 * steps["all"]
    assert off["particle_steps"]["awake"] == off["particle_steps"]["all"]
