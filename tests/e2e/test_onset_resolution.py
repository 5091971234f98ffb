"""The slide onset does not depend on the particle size (DESIGN §10, issue 33
item 3).

The thaw-resolution pack (tests/verification/test_thaw_resolution.py) run
whole, mechanics and all, to its release: 0.26 m of 350 kg/m^3 snow at -4 C
frozen onto a 40-degree metal roof (6 kPa at -4 C), a 1.2 m square patch
0.5 m up the slope, U = 0.5 W/m^2 K to a room at 15 C, air held at -4 C. The
base's frozen bond weakens as its contact warms (freeze strength linear in
-T, zero at 0 C) and the patch lets go once what its contact holds no longer
carries its weight down the slope. The contact's temperature is the base
particle's profile's boundary (State.contact_c), so the onset is the same at
r = 7.5, 5 and 3.75 cm; while the base's frozen bond followed the particle's
mean temperature, a 15 cm particle held its contact's strength at the mean
of a particle still near -3 C at its top: the onsets were none in 24 h,
16.9 h and 11.3 h (benchmarks/LOG.md, 2026-12-25).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from snowslide.simulate import run

BENCH = Path(__file__).parents[2] / "benchmarks" / "onset_resolution.py"
EXTENT = 1.2  # [m] the patch's side
HOURS = 12.0  # the onsets are near 6.6 h
SLOW_FRAME = 600.0  # [s] fewer frames than the benchmark's 60 s, the same onsets


def patch(r: float):
    """The pack at radius ``r`` [m]: the benchmark's (module docstring)."""
    spec = importlib.util.spec_from_file_location("onset_resolution", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench.patch(r, EXTENT, HOURS, slow_frame=SLOW_FRAME)


def onset_of(r: float, tmp_path) -> float:
    """[s] the patch's slide onset at radius ``r`` [m]; all of it goes."""
    summary = run(patch(r), out=tmp_path / f"r{r:g}", progress=False)
    onset = summary["slide_onset"]
    assert onset is not None, f"r = {r}: no onset in {HOURS} h"
    assert summary["fraction_off_roof"] > 0.9
    return float(onset["t"])


def _agree(onsets: dict[float, float]) -> None:
    """Within 10 % (the issue's bound). The slow clock's 60 s steps round
    each onset by under a minute, < 0.3 % of it."""
    print({r: round(t / 3600, 3) for r, t in onsets.items()})
    times = list(onsets.values())
    assert max(times) / min(times) < 1.10, onsets


@pytest.mark.heavy  # about 40 s of stepping
def test_onset_agrees_at_two_radii(tmp_path):
    _agree({r: onset_of(r, tmp_path) for r in (0.075, 0.05)})


@pytest.mark.slow  # the finest adds about a minute
def test_onset_agrees_at_three_radii(tmp_path):
    _agree({r: onset_of(r, tmp_path) for r in (0.075, 0.05, 0.0375)})
