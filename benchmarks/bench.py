"""Benchmark of the stepping kernels: ``python benchmarks/bench.py --help``
(also ``snowslide bench`` in a source checkout).

A bonded slab of nx x ny x nz particles (hcp, 300 kg/m^3, bonds.stiffness 1e4)
lies on the default 40-degree roof and is stepped with a fixed dt = 1e-4 s.
Every measurement runs in a fresh interpreter (bench_measure.py), so that each
size's peak RSS is its own:

- particle-steps per second (N x steps / seconds, timed around
  ``Engine.advance`` only, after a warm-up), best of ``--repeat``, at each
  thread count, every thread count from the same state;
- bonds and Verlet neighbours per particle; memory per particle (the arrays a
  running engine holds, and the growth of the peak RSS);
- the plain numpy step of numpy_baseline.py on the same slab in the same
  process, its speed ratio and its largest deviation from the kernels;
- the time of each kernel pass (``--breakdown``), the cold JIT compile (an
  empty ``NUMBA_CACHE_DIR``), the cached start-up, the Table II scene against
  real time (its fastest of ``--repeat`` runs, every run kept), the default
  thaw's dynamic clock against real time, and all cores against one thread
  while a second process keeps one core busy.

Results go to a table and a JSON file, with the targets marked PASS or by how
much they miss (bench_report.py).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_measure import DT, LATTICES, BenchError, in_subprocess  # noqa: E402
from bench_report import evaluate_targets, print_report  # noqa: E402

EXIT_FAILED = 1
NAMED_SIZES = {
    "small": (1_500, 48_000),
    "all": (1_500, 48_000, 400_000, 1_000_000),
}
QUICK_SIZES = (1_500, 6_000)
BREAKDOWN_N = 48_000
# settings that change how the kernels' threads behave, recorded with the results
THREAD_ENV = (
    "NUMBA_NUM_THREADS",
    "NUMBA_THREADING_LAYER",
    "NUMBA_CACHE_DIR",
    "OMP_WAIT_POLICY",
    "OMP_NUM_THREADS",
    "OMP_PROC_BIND",
    "GOMP_SPINCOUNT",
)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bench",
        description=(
            "Step a bonded slab of N particles on the default 40-degree roof "
            "(dt = 1e-4 s) at each thread count; print particle-steps per "
            "second, the 2-thread speed-up, bonds and memory per particle, the "
            "ratio to a plain numpy step, cold JIT and cached start-up times, "
            "the default scene against real time and a run beside a busy core; "
            "write them to --json."
        ),
    )
    p.add_argument(
        "--sizes",
        type=_sizes,
        default=None,
        metavar="small|all|N,N,...",
        help="particle counts: small = 1,500 and 48,000 (default), all = "
        "1,500, 48,000, 400,000 and 1,000,000, or a list",
    )
    p.add_argument(
        "--steps",
        type=_positive,
        default=None,
        help="timed steps per run (default about 2e6 / N, 10 to 1000)",
    )
    p.add_argument(
        "--threads",
        type=_int_list,
        default=(1, 2),
        metavar="T,T,...",
        help="numba thread counts (default 1,2)",
    )
    p.add_argument(
        "--lattice",
        choices=LATTICES,
        default="hcp",
        help="the slab's lattice: hcp (snowslide's default pack, ~5.5 bonds a "
        "particle; default) or cubic (the peers' decks' slab, ~2.9)",
    )
    p.add_argument(
        "--repeat",
        type=_positive,
        default=None,
        help="timed runs per thread count, and of the Table II scene; best kept "
        "(default 3, --quick 1)",
    )
    p.add_argument(
        "--breakdown",
        type=int,
        default=None,
        metavar="N",
        help="time each kernel pass on this size (default: the measured "
        "size nearest 48,000; 0: skip)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="CI smoke: N = 1,500 and 6,000, few steps, 0.1 s of the Table II "
        "scene, 600 s of the default thaw",
    )
    p.add_argument(
        "--default-duration",
        type=float,
        default=None,
        metavar="SECONDS",
        help="simulated time of the Table II scene (default 1, --quick 0.1)",
    )
    p.add_argument(
        "--sizes-only",
        action="store_true",
        help="only the slab sizes: no JIT, start-up, default-scene or contention runs",
    )
    p.add_argument(
        "--peers",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="also run LIGGGHTS and YADE on the same slab, back to back with "
        "snowslide (benchmarks/peers.py; N = 48,000, --quick 1,500; a peer not "
        "installed is skipped with one line); default: on unless --sizes-only",
    )
    p.add_argument(
        "--json",
        default="bench.json",
        metavar="PATH",
        help="where to write the results (default bench.json)",
    )
    return p


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1")
    return value


def _int_list(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(t.replace("_", "")) for t in text.split(",") if t.strip())
    except ValueError:
        values = ()
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected a comma-separated list of integers >= 1"
        )
    return values


def _sizes(text: str) -> tuple[int, ...]:
    if text in NAMED_SIZES:
        return NAMED_SIZES[text]
    values = _int_list(text)
    if max(values) > 20_000_000:
        raise argparse.ArgumentTypeError(f"{text!r}: at most 20,000,000 particles")
    return values


def default_steps(n: int) -> int:
    return max(10, min(1000, round(2.0e6 / n)))


def baseline_steps(n: int, steps: int) -> int:
    return max(2, min(steps, round(2.0e5 / n)))


def say(text: str) -> None:
    print(f"[bench] {text}", file=sys.stderr, flush=True)


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_bench(args: argparse.Namespace) -> dict[str, Any]:
    """Measure everything; returns the JSON document."""
    sizes = args.sizes or (QUICK_SIZES if args.quick else NAMED_SIZES["small"])
    repeat = args.repeat or (1 if args.quick else 3)
    duration = args.default_duration or (0.1 if args.quick else 1.0)
    target_bd = BREAKDOWN_N if args.breakdown is None else args.breakdown
    bd_n = min(sizes, key=lambda n: abs(math.log(n / target_bd))) if target_bd else None
    started, load_before = time.time(), os.getloadavg()
    results: dict[str, Any] = {"sizes": []}
    # each size runs in a fresh interpreter that must find the kernels cached:
    # one that compiled them holds the compile's freed memory, which the
    # slab's arrays would reuse unseen by its peak resident set
    say("loading the kernels (compiling them first if the cache is cold)")
    results["kernels_loaded"] = in_subprocess("startup", {})
    for n in sizes:
        steps = args.steps or (min(50, default_steps(n)) if args.quick else None)
        steps = steps or default_steps(n)
        spec = {
            "n": n,
            "steps": steps,
            "threads": list(args.threads),
            "lattice": args.lattice,
            "repeat": repeat,
            "baseline": True,
            "baseline_steps": baseline_steps(n, steps),
            "breakdown": n == bd_n,
            "breakdown_reps": max(3, min(100, round(1.0e6 / n))),
        }
        say(
            f"N = {n:,}: {steps} steps x {repeat} at threads {args.threads} "
            f"(load {load()})"
        )
        results["sizes"].append(in_subprocess("size", spec))
    if not args.sizes_only:
        say("cold JIT compile (empty NUMBA_CACHE_DIR)")
        with tempfile.TemporaryDirectory(prefix="snowslide-numba-") as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            results["jit_cold"] = in_subprocess("startup", {}, env=env)
        say("cached start-up")
        results["startup_cached"] = in_subprocess("startup", {})
        say(f"Table II scene for {duration} s simulated, {repeat} runs")
        results["default_scene"] = in_subprocess(
            "default", {"duration": duration, "repeat": repeat}
        )
        thaw = 600.0 if args.quick else None  # [s] quick: the quiet start only
        say("default scene (scenarios/default.toml), "
            + (f"{thaw:g} s" if thaw else "the whole 8 h thaw"))  # fmt: skip
        results["thaw_scene"] = in_subprocess("thaw", {"duration": thaw})
        # the default pack (short passes: the hard case), in calls of ~0.25 s
        steps = 2_000 if args.quick else 20_000
        say(f"contention: N = 1,500, {steps} steps, 1 thread and all cores beside "
            "a busy core")  # fmt: skip
        results["contention"] = in_subprocess(
            "contention",
            {"n": 1_500, "steps": steps, "call_steps": 1_000, "repeat": repeat},
        )
    if args.peers if args.peers is not None else not args.sizes_only:
        results["peers"] = run_peers(args)
    for entry in results["sizes"]:
        if "breakdown" in entry:
            results["breakdown"] = entry.pop("breakdown")
    for s in results["sizes"]:
        t = s["threads"]
        s["speedup"] = (
            t["2"]["particle_steps_per_s"] / t["1"]["particle_steps_per_s"]
            if "1" in t and "2" in t
            else None
        )
    results["meta"] = meta(args, started, load_before)
    results["targets"] = evaluate_targets(results)
    return results


def run_peers(args: argparse.Namespace) -> dict[str, Any]:
    """LIGGGHTS, YADE and snowslide on the peers' slab size, one after the
    other (benchmarks/peers.py), at the largest thread count."""
    import peers

    n, steps, warm = (1_500, 100, 20) if args.quick else (48_000, 1000, 200)
    rounds = 1 if args.quick else 2  # alternating, the best of each: less noise
    threads = max(args.threads)
    say(f"peers: LIGGGHTS, YADE and snowslide, N = {n:,}, {steps} steps, "
        f"{threads} threads (load {load()})")  # fmt: skip
    spec = argparse.Namespace(
        n=n, steps=steps, warm=warm, threads=threads, rounds=rounds, timeout=600
    )
    return peers.run_all(spec)


def meta(args, started: float, load_before) -> dict[str, Any]:
    import numba
    import numpy as np

    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).parent,
            check=False,
        ).stdout.strip()
    except OSError:
        commit = ""
    return {
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(started)),
        "command": " ".join(sys.argv),
        "elapsed_s": time.time() - started,
        "cpu_count": os.cpu_count(),
        "numba_num_threads": numba.config.NUMBA_NUM_THREADS,
        "numba": numba.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "commit": commit,
        "load_avg_before": list(load_before),
        "load_avg_after": list(os.getloadavg()),
        "dt": DT,
        "env": {k: os.environ[k] for k in THREAD_ENV if k in os.environ},
        "repeat": args.repeat,
        "quick": bool(args.quick),
    }


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        results = run_bench(args)
    except BenchError as exc:
        print(f"bench: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print_report(results)
    print(f"results: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
