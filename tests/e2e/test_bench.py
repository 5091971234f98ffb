"""CI smoke test of ``snowslide bench --quick``: it runs and writes its JSON.

``snowslide bench`` runs benchmarks/bench.py of the source checkout (the
benchmarks are not part of the installed package).

No timing is asserted (CI machines vary); only that every figure is there and
is a positive finite number. The cold JIT compile in it takes ~40-50 s.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

# opt-in (-m slow): a cold numba compile in a subprocess, over a minute of CI
pytestmark = pytest.mark.slow

TOP_KEYS = {
    "sizes",
    "breakdown",
    "jit_cold",
    "startup_cached",
    "default_scene",
    "thaw_scene",
    "contention",
    "meta",
    "targets",
}
SIZE_KEYS = {
    "n",
    "shape",
    "bonds",
    "bonds_per_particle",
    "neighbours_per_particle",
    "steps",
    "threads",
    "speedup",
    "memory",
    "numpy",
    "load_avg",
}
MEMORY_KEYS = {"arrays_bytes_per_particle", "peak_rss_bytes_per_particle"}
TARGETS = 11


def positive(x) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x > 0


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory, cli) -> dict:
    out = tmp_path_factory.mktemp("bench") / "tmp.json"
    proc = cli("bench", "--quick", "--steps", "20", "--json", out)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "targets" in proc.stdout and str(out) in proc.stdout
    return json.loads(Path(out).read_text())


def test_the_json_has_every_section(bench):
    assert TOP_KEYS <= set(bench)
    assert [s["n"] for s in bench["sizes"]] == [1_500, 6_000]
    assert len(bench["targets"]) == TARGETS


def test_every_size_has_positive_finite_figures(bench):
    for s in bench["sizes"]:
        assert SIZE_KEYS <= set(s), s["n"]
        assert s["steps"] == 20
        assert s["shape"][0] * s["shape"][1] * s["shape"][2] == s["n"]
        assert set(s["threads"]) == {"1", "2"}
        for run in s["threads"].values():
            assert positive(run["particle_steps_per_s"]) and positive(run["seconds"])
        for key in ("bonds_per_particle", "speedup"):
            assert positive(s[key]), key
        # Verlet rows hold only never-bonded pairs: in an intact slab the second
        # neighbours (2 sqrt 2 r apart) that the 2 % jitter brings inside the
        # reach 2 r + skin (skin 0.8 r): a few, far fewer than the bonds
        assert 0.0 <= s["neighbours_per_particle"] < 0.5 * s["bonds_per_particle"]
        assert MEMORY_KEYS <= set(s["memory"])
        mem = s["memory"]
        assert positive(mem["arrays_bytes_per_particle"])
        # the peak is reset after the kernels load (Linux), so an earlier peak
        # (the compile's) cannot hide the slab's: at least its arrays are touched
        peak = mem["peak_rss_bytes_per_particle"]
        assert math.isfinite(peak) and peak >= 0.5 * mem["arrays_bytes_per_particle"]
        assert positive(s["numpy"]["particle_steps_per_s"])
        assert all(positive(r) for r in s["numpy"]["ratio"].values())
        assert s["numpy"]["max_abs_deviation_m"] < 1e-9  # the same trajectory
        assert s["identical_across_threads"]


def test_start_up_compile_and_default_scene_are_measured(bench):
    for key in ("jit_s", "import_s", "total_s", "process_wall_s"):
        assert positive(bench["jit_cold"][key]), key
        assert positive(bench["startup_cached"][key]), key
    ds = bench["default_scene"]
    for key in ("sim_time", "stepping_time", "realtime_factor"):
        assert positive(ds[key]), key
    # --quick: one run (--repeat 1), the one the factor is of
    assert ds["stepping_times"] == [ds["stepping_time"]]
    assert ds["realtime_factor_median"] == pytest.approx(ds["realtime_factor"])
    th = bench["thaw_scene"]  # --quick: 600 s of the thaw's slow clock
    assert th["sim_time"] == pytest.approx(600.0) and positive(th["rebuild_s"])
    bd = bench["breakdown"]
    assert bd["n"] == 6_000
    for t in ("1", "2"):
        for name in ("pair_pass", "finish_pass", "build_neighbours"):
            assert positive(bd[t][name]), (t, name)


def test_the_contention_case_times_both_thread_counts(bench):
    c = bench["contention"]
    assert positive(c["seconds_1_thread"]) and positive(c["seconds_all_cores"])
    assert c["ratio_all_over_1"] == pytest.approx(
        c["seconds_all_cores"] / c["seconds_1_thread"]
    )


def test_every_target_has_a_verdict(bench):
    for tg in bench["targets"]:
        assert tg["verdict"] == "PASS" or tg["verdict"].startswith(
            ("short by", "over by", "n/a")
        )
        assert tg["measured"] is None or math.isfinite(tg["measured"])
