"""CI's bench smoke test: ``snowslide bench --quick --sizes-only --peers``.

The whole bench (tests/e2e/test_bench.py, with a cold compile) is opt-in
(-m slow); this one runs in CI on the warm kernel cache in ~30 s: the two
small slabs at 1 and 2 threads and the peers' driver, which runs LIGGGHTS
and YADE where they are installed and skips each with one line where not.
No timing is asserted: only that every figure is there, finite and positive,
and that the peers' rows and ratios agree with their own particle-steps/s.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

PEERS = ("liggghts", "yade")


def positive(x) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x > 0


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory, cli):
    out = tmp_path_factory.mktemp("bench") / "smoke.json"
    proc = cli("bench", "--quick", "--sizes-only", "--peers", "--steps", "20",
               "--json", out)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc, json.loads(Path(out).read_text())


def test_the_slabs_are_measured(smoke):
    _, doc = smoke
    assert [s["n"] for s in doc["sizes"]] == [1_500, 6_000]
    for s in doc["sizes"]:
        assert s["identical_across_threads"]
        for run in s["threads"].values():
            assert positive(run["particle_steps_per_s"])
        # the peak resident set is the slab's own (reset after the kernels
        # load): it holds at least half the engine's arrays (some pages of
        # np.empty scratch may be untouched), never a compile's earlier peak
        mem = s["memory"]
        peak = mem["peak_rss_bytes_per_particle"]
        assert peak >= 0.5 * mem["arrays_bytes_per_particle"]


def test_the_peers_run_or_are_skipped_with_a_line(smoke):
    proc, doc = smoke
    peers = doc["peers"]
    assert positive(peers["results"]["snowslide"]["particle_steps_per_s"])
    assert positive(peers["results"]["snowslide_hcp"]["particle_steps_per_s"])
    assert peers["lattice"]["snowslide"] == "sc"  # the peers' slab
    for code in PEERS:
        if code in peers["skipped"]:
            why = peers["skipped"][code]
            assert "\n" not in why and why in proc.stdout  # one line, said
            assert code not in peers["ratios"]
        else:
            r = peers["results"][code]
            ours = peers["results"]["snowslide"]["particle_steps_per_s"]
            assert peers["ratios"][code] == pytest.approx(
                ours / r["particle_steps_per_s"]
            )
            hcp = peers["results"]["snowslide_hcp"]["particle_steps_per_s"]
            assert peers["ratios_hcp"][code] == pytest.approx(
                hcp / r["particle_steps_per_s"]
            )
    names = {t["name"]: t for t in doc["targets"]}
    for code in PEERS:
        t = names[f"x {code} (p-steps/s ratio)"]
        assert (t["measured"] is None) == (code in peers["skipped"])
