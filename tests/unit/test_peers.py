"""``benchmarks/peers.py``: what it reads from LIGGGHTS and YADE, and its skips.

The sample outputs are real: LIGGGHTS-PUBLIC 3.8.0 (Debian 3.8.0+repack1-9+b2,
``mpirun -np 2``) and YADE 2023.02a (Debian, ``-j2``) on the 20 x 12 x 4 slab
with NWARM 200, NSTEPS 1000, trimmed to the lines around the timings
(trailing blanks stripped). Fake
``mpirun`` and ``yade`` scripts on PATH replay them, so no peer is needed.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

PEERS = Path(__file__).parents[2] / "benchmarks" / "peers.py"

LIGGGHTS_OUT = """\
LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2022-01-26-19:42:32 by buildd, \
git commit unknown)
Created orthogonal box = (-0.1 -0.05 -0.01) to (4.2 0.77 0.74)
  1 by 2 by 1 MPI processor grid
Created 960 atoms
    Step    Atoms             xc
       0      960            0.6
     200      960     0.60116355
Loop time of 0.0384282 on 2 procs for 200 steps with 960 atoms, finish time Tue \
Dec 15 03:21:47 2026

Pair  time (%) = 0.0138 (36.0)
Memory usage per processor = 7.75217 Mbytes
    Step    Atoms             xc
     200      960     0.60116355
    1000      960     0.62953088
    1200      960     0.64273876
Loop time of 0.201895 on 2 procs for 1000 steps with 960 atoms, finish time Tue \
Dec 15 03:21:47 2026

Pair  time (%) = 0.0768265 (38.0527)
Neighbor list builds = 33
Dangerous builds = 0
RESULT code=liggghts N=20x12x4 steps=1000 coh=1 mean_dx=0.0427387562146652
"""

YADE_OUT = """\
Welcome to Yade 2023.02a
Using python version: 3.11.2 (main, Apr 28 2025, 14:11:48) [GCC 12.2.0]
TCP python prompt on localhost:9000, auth cookie `uskcay'
XMLRPC info provider on http://localhost:21000
Running script slab_yade.py
RESULT code=yade N=960 steps=1000 threads=2 wall=0.9654 cpu=1.1474 psps=9.944e+05 \
bonds0=2512 bonds_end=2512 mean_dx=0.02934 t_sim=0.1201
"""


@pytest.fixture(scope="module")
def peers():
    spec = importlib.util.spec_from_file_location("peers_driver", PEERS)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop(spec.name, None)


def _fake(bin_dir: Path, name: str, output: str) -> Path:
    """An executable ``name`` that logs its arguments and prints ``output``."""
    sample = bin_dir / f"{name}.out"
    sample.write_text(output, encoding="utf-8")
    args = bin_dir / f"{name}.args"
    exe = bin_dir / name
    exe.write_text(
        f"#!{sys.executable}\nimport sys, pathlib\n"
        f"pathlib.Path({str(args)!r}).write_text(' '.join(sys.argv[1:]))\n"
        f"print(pathlib.Path({str(sample)!r}).read_text(), end='')\n",
        encoding="utf-8",
    )
    exe.chmod(0o755)
    return args


def test_liggghts_timing_is_the_second_loop_line(peers):
    assert peers.parse_liggghts(LIGGGHTS_OUT) == (0.201895, 1000, 960)
    assert peers._version(peers.LIGGGHTS_VERSION_RE, LIGGGHTS_OUT) == (
        "LIGGGHTS-PUBLIC 3.8.0"
    )


def test_liggghts_without_the_timed_run_is_an_error(peers):
    warm_only = LIGGGHTS_OUT.split("Memory usage")[0]
    with pytest.raises(peers.PeerError, match="1 'Loop time of' line"):
        peers.parse_liggghts(warm_only)


def test_yade_result_line(peers):
    f = peers.parse_yade(YADE_OUT)
    assert (f["N"], f["steps"], f["wall"]) == ("960", "1000", "0.9654")
    assert (f["bonds0"], f["bonds_end"]) == ("2512", "2512")
    assert peers._version(peers.YADE_VERSION_RE, YADE_OUT) == "2023.02a"


def test_yade_without_result_or_field_is_an_error(peers):
    with pytest.raises(peers.PeerError, match="no 'RESULT code=yade' line"):
        peers.parse_yade(YADE_OUT.split("RESULT")[0])
    with pytest.raises(peers.PeerError, match="lacks wall"):
        peers.parse_yade(YADE_OUT.replace("wall=", "w="))


def test_peers_run_from_path_and_give_particle_steps(peers, tmp_path, monkeypatch):
    mpi_args = _fake(tmp_path, "mpirun", LIGGGHTS_OUT)
    yade_args = _fake(tmp_path, "yade", YADE_OUT)
    monkeypatch.setenv("PATH", str(tmp_path))
    lig = peers.measure_liggghts(48_000, 2, 1000, 200, timeout=30)
    yade = peers.measure_yade(48_000, 2, 1000, 200, timeout=30)
    # N x steps / seconds of the samples, to float rounding
    assert lig.particle_steps_per_s == pytest.approx(960 * 1000 / 0.201895, rel=1e-12)
    assert yade.particle_steps_per_s == pytest.approx(960 * 1000 / 0.9654, rel=1e-12)
    assert yade.extra["bonds_end"] == 2512
    assert yade.extra["cores_used"] == pytest.approx(1.1474 / 0.9654, rel=1e-12)
    a = mpi_args.read_text(encoding="utf-8")
    assert "-np 2 liggghts -in" in a
    assert "-var NX 100 -var NY 60 -var NZ 8 -var NWARM 200 -var NSTEPS 1000" in a
    assert yade_args.read_text(encoding="utf-8").split()[2:] == [
        "-j2",
        str(peers.DECKS / "slab_yade.py"),
        *"100 60 8 200 1000".split(),
    ]


def test_ratio_is_snowslide_over_peer(peers):
    def r(code, psps):
        return peers.Result(code, 48_000, 1000, 48_000 * 1000 / psps, psps)

    res = {
        "liggghts": r("liggghts", 8.0e6),
        "yade": r("yade", 0.8e6),
        "snowslide": r("snowslide", 2.0e6),
    }
    assert peers.ratios(res) == {"liggghts": 0.25, "yade": 2.5}
    res["snowslide_hcp"] = r("snowslide_hcp", 1.0e6)  # not a peer of itself
    assert peers.ratios(res) == {"liggghts": 0.25, "yade": 2.5}
    assert peers.ratios(res, "snowslide_hcp") == {"liggghts": 0.125, "yade": 1.25}
    del res["snowslide"]
    assert peers.ratios(res) == {}


def _table_doc(peers, results, rounds=1, **extra):
    """A peers.json document of ``results`` on 2 threads and 2 CPUs, as
    format_table reads it."""
    return {
        "results": {c: peers.asdict(r) for c, r in results.items()},
        "ratios": peers.ratios(results),
        "threads": 2,
        "rounds": rounds,
        "load_avg_before": [1.0, 1.0, 1.0],
        "load_avg_after": [2.0, 2.0, 2.0],
        "cpu_count": 2,
        **extra,
    }


def test_round_ratios_pair_each_round_and_skip_a_round_without_a_peer(peers):
    def res(code, rate):
        return peers.Result(code, 48_000, 10, 1.0, rate)

    rounds = [
        {"liggghts": res("liggghts", 4.0e6), "snowslide": res("snowslide", 6.0e6)},
        {"liggghts": res("liggghts", 5.0e6), "snowslide": res("snowslide", 5.0e6),
         "yade": res("yade", 1.0e6)},
        {"yade": res("yade", 2.0e6)},  # snowslide failed this round
    ]  # fmt: skip
    assert peers.round_ratios(rounds) == {"liggghts": [1.5, 1.0], "yade": [5.0]}
    doc = _table_doc(peers, rounds[1], 3, round_ratios=peers.round_ratios(rounds))
    table = peers.format_table(doc)
    assert "round by round, liggghts: 1.50, 1.00 (median 1.25)" in table
    assert "round by round, yade" not in table  # one round: nothing to spread


def test_absent_peer_is_skipped_and_the_rest_runs(peers, tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # neither liggghts nor yade there
    lattices = []

    def ours(n, t, s, timeout, lattice):
        lattices.append(lattice)
        return peers.Result("snowslide", 48_000, 10, 0.5, 48_000 * 10 / 0.5)

    monkeypatch.setattr(peers, "measure_snowslide", ours)
    out = tmp_path / "peers.json"
    assert peers.main(["--steps", "10", "--json", str(out)]) == 0
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["skipped"] == {
        "liggghts": "liggghts not found: apt-get install liggghts",
        "yade": "yade not found: apt-get install yade",
    }
    assert doc["results"]["snowslide"]["particle_steps_per_s"] == 960_000
    assert lattices == ["cubic", "hcp"]  # the peers' slab, and snowslide's own
    assert doc["lattice"] == {"snowslide": "sc", "snowslide_hcp": "hcp"}
    assert doc["ratios"] == {} and doc["ratios_hcp"] == {}
    assert doc["round_ratios"] == {}


def test_missing_mpirun_names_its_package(peers, tmp_path, monkeypatch):
    _fake(tmp_path, "liggghts", "")
    monkeypatch.setenv("PATH", str(tmp_path))
    assert peers.missing(("liggghts", "mpirun")) == (
        "mpirun not found: apt-get install openmpi-bin"
    )


def test_hung_or_failed_peer_is_one_line(peers, tmp_path):
    sleep = [sys.executable, "-c", "import time; time.sleep(30)"]
    with pytest.raises(peers.PeerError, match="yade ran past 0.3 s and was stopped"):
        peers._run("yade", sleep, {}, 0.3, tmp_path)
    fail = [sys.executable, "-c", "print('boom'); raise SystemExit(3)"]
    with pytest.raises(peers.PeerError, match=r"failed \(exit 3\): boom"):
        peers._run("liggghts", fail, {}, 30, tmp_path)


def test_snowslide_command_uses_flags_the_bench_has(peers, monkeypatch):
    seen = {}

    def fake_run(name, cmd, env, timeout, cwd):
        seen["cmd"] = cmd
        path = Path(cmd[cmd.index("--json") + 1])
        run = {"seconds": 4.0, "particle_steps_per_s": 48_000 * 200 / 4.0}
        doc = {"sizes": [{"n": 48_000, "steps": 200, "threads": {"2": run}}]}
        path.write_text(json.dumps(doc), encoding="utf-8")
        return ""

    monkeypatch.setattr(peers, "_run", fake_run)
    r = peers.measure_snowslide(48_000, 2, 200)
    assert (r.code, r.n, r.steps, r.particle_steps_per_s) == (
        "snowslide",
        48_000,
        200,
        2.4e6,
    )
    assert seen["cmd"][seen["cmd"].index("--lattice") + 1] == "cubic"
    assert peers.measure_snowslide(48_000, 2, 200, lattice="hcp").code == (
        "snowslide_hcp"
    )
    help_text = subprocess.run(
        [sys.executable, str(peers.HERE / "bench.py"), "--help"],
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    ).stdout
    flags = [a for a in seen["cmd"] if a.startswith("--")]
    assert flags and all(f in help_text for f in flags), flags


def test_table_shows_ratio_and_lattices(peers):
    res = {
        "yade": peers.Result("yade", 48_000, 1000, 60.0, 8.0e5, "2023.02a"),
        "snowslide": peers.Result("snowslide", 48_000, 1000, 24.0, 2.0e6),
        "snowslide_hcp": peers.Result("snowslide_hcp", 48_000, 1000, 48.0, 1.0e6),
    }
    doc = _table_doc(peers, res, ratios_hcp=peers.ratios(res, "snowslide_hcp"))
    table = peers.format_table(doc)
    yade_row = next(line for line in table.splitlines() if "yade 2023.02a" in line)
    assert yade_row.split()[-4:] == ["60.000", "8e+05", "2.50", "1.25"]
    hcp_row = next(line for line in table.splitlines() if "snowslide_hcp" in line)
    assert hcp_row.split()[1] == "hcp" and hcp_row.split()[-2:] == ["-", "-"]
    assert "hcp" in table and "simple cubic" in table
    assert "differ" not in table


def test_shape_matches_the_bench_slab(peers):
    assert peers.peer_shape(48_000) == (100, 60, 8)
    nx, ny, nz = peer_shape = peers.peer_shape(10_000)
    # the rule rounds ny and nx to integers: within a few percent of n
    assert abs(nx * ny * nz - 10_000) < 0.05 * 10_000, peer_shape


def test_bench_lattices_are_the_scenarios_and_peers_runs_each(peers):
    """bench.py's and paired.py's ``--lattice`` choices (bench_measure.LATTICES)
    are the values ``snowpack.lattice`` accepts, and peers.py runs each."""
    from typing import get_args

    from snowslide.config.sections import Snowpack

    lattices = sys.modules["bench_measure"].LATTICES  # imported by peers.py
    assert lattices == get_args(Snowpack.model_fields["lattice"].annotation)
    assert sorted(peers.SNOWSLIDE.values()) == sorted(lattices)


@pytest.mark.parametrize(
    "argv, says",
    [
        (["--advance", "0,x"], "--advance '0,x': give step counts such as 0,3000"),
        (["--advance", "-5"], "--advance takes steps >= 0"),
        (["--advance", "0", "--steps", "0"], "--steps must be positive"),
    ],
)
def test_paired_advance_refuses_bad_steps_before_it_copies_b(tmp_path, argv, says):
    """paired.py --advance: a bad START or --steps is a usage error naming the
    option, given before B's package is looked for (tmp_path holds none)."""
    out = subprocess.run(
        [sys.executable, str(PEERS.with_name("paired.py")), str(tmp_path), *argv],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2, out.stderr
    assert says in out.stderr and "Traceback" not in out.stderr
