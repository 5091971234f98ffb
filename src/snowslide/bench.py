"""``snowslide bench``: speed, memory and start-up of the stepping kernels.

A bonded slab of nx x ny x nz particles (hcp, 300 kg/m^3, bonds.stiffness 1e4)
sits on the default 40-degree roof and is stepped with a fixed dt = 1e-4 s.
Every size runs in a fresh interpreter (so that its peak RSS is its own):

- particle-steps per second (N x steps / seconds, timed around
  ``Engine.advance`` only, after a warm-up call), best of ``--repeat``, at each
  thread count, every thread count from the same state;
- bonds and Verlet neighbours per particle;
- memory per particle: the engine's arrays (``sum(nbytes) / N``, the state a
  run keeps) and the growth of the peak RSS (``getrusage`` max RSS after
  building the scene and engine, one Verlet rebuild and stepping, minus the
  max RSS of the warmed-up interpreter before, / N);
- the plain numpy step of ``benchmarks/numpy_baseline.py`` on the same slab in
  the same process (a few steps for large N), its speed ratio and its largest
  deviation from the kernels' trajectory.

Then: the time of each kernel pass on one slab (``--breakdown``), the cold JIT
compile (a subprocess with an empty ``NUMBA_CACHE_DIR``), the cached start-up
(a subprocess: import, tiny scene, first ``advance``), and the default scene
for 1 s of simulated time with ``snowslide.run`` (sim_time / stepping_time).
Results go to a rich table and a JSON file, with the targets of issue #5 marked
PASS or by how much they miss. Registered by snowslide.cli; also
``python benchmarks/bench.py``.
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
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

EXIT_FAILED, EXIT_USAGE = 1, 2
DT = 1.0e-4  # [s] fixed step of every benchmark slab
# particles -> (nx along the eave, ny along the slope, nz layers)
SHAPES: dict[int, tuple[int, int, int]] = {
    1_500: (25, 15, 4),  # the default pack
    6_000: (50, 30, 4),
    48_000: (100, 60, 8),
    400_000: (250, 200, 8),
    1_000_000: (500, 250, 8),
}
NAMED_SIZES = {
    "small": (1_500, 48_000),
    "all": (1_500, 48_000, 400_000, 1_000_000),
}
QUICK_SIZES = (1_500, 6_000)
BREAKDOWN_N = 48_000
BASELINE = Path(__file__).resolve().parents[2] / "benchmarks" / "numpy_baseline.py"
KB = 1024
STEP_PASSES = ("pair_pass", "finish_pass")  # the passes of one step, in order


# -- the command line --------------------------------------------------------


def register(
    sub: argparse._SubParsersAction,
) -> dict[str, Callable[[argparse.Namespace], int]]:
    p = sub.add_parser(
        "bench",
        help="benchmark the stepping kernels (speed, threads, memory, start-up)",
        description=(
            "Step a bonded slab of N particles on the default 40-degree roof "
            "(dt = 1e-4 s) at each thread count; print particle-steps per "
            "second, the 2-thread speed-up, bonds and memory per particle, the "
            "ratio to a plain numpy step, cold JIT and cached start-up times, "
            "and the default scene against real time; write them to --json."
        ),
    )
    add_arguments(p)
    return {"bench": cmd_bench}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--sizes",
        type=_sizes,
        default=None,
        metavar="small|all|N,N,...",
        help=(
            "particle counts: small = 1,500 and 48,000 (default), all = 1,500, "
            "48,000, 400,000 and 1,000,000, or a list"
        ),
    )
    p.add_argument(
        "--steps",
        type=_positive,
        default=None,
        help="timed steps per run (default: about 2e6 / N, 10 to 1000)",
    )
    p.add_argument(
        "--threads",
        type=_int_list,
        default=(1, 2),
        metavar="T,T,...",
        help="numba thread counts (default 1,2)",
    )
    p.add_argument(
        "--repeat",
        type=_positive,
        default=None,
        help="timed runs per thread count, best kept (default 3; --quick 1)",
    )
    p.add_argument(
        "--breakdown",
        type=int,
        default=None,
        metavar="N",
        help=(
            "time each kernel pass on this size (default: the measured size "
            "nearest 48,000; 0: skip)"
        ),
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="CI smoke: N = 1,500 and 6,000, few steps, a 0.1 s default scene",
    )
    p.add_argument(
        "--default-duration",
        type=float,
        default=None,
        metavar="SECONDS",
        help="simulated time of the default-scene run (default 1; --quick 0.1)",
    )
    p.add_argument(
        "--sizes-only",
        action="store_true",
        help="only the slab sizes: no cold JIT, start-up or default-scene runs",
    )
    p.add_argument(
        "--json",
        default="bench.json",
        metavar="PATH",
        help="where to write the results (default bench.json)",
    )


def cmd_bench(args: argparse.Namespace) -> int:
    try:
        results = run_bench(args)
    except BenchError as exc:
        print(f"snowslide bench: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print_report(results)
    print(f"results: {path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="bench", description="Benchmark the snowslide stepping kernels."
    )
    add_arguments(parser)
    return cmd_bench(parser.parse_args(argv))


class BenchError(RuntimeError):
    """A measurement that could not be taken; the message is for the user."""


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


# -- the slab ------------------------------------------------------------------


def slab_shape(n: int) -> tuple[int, int, int]:
    """(nx, ny, nz) of about ``n`` particles: a listed shape, else nx ~ 2 ny."""
    if n in SHAPES:
        return SHAPES[n]
    nz = 4 if n < 20_000 else 8
    nz = min(nz, n)
    ny = max(1, round(math.sqrt(n / nz / 2.0)))
    nx = max(1, round(n / nz / ny))
    return nx, ny, nz


def slab_scenario(nx: int, ny: int, nz: int):
    """The benchmark scenario: the slab fully on a roof 1 m larger than it."""
    from snowslide.config import Scenario
    from snowslide.scene import pack_extent

    gap = 0.1  # [m] from the eave: the whole slab sits on the roof
    sc = Scenario().with_overrides(
        {
            "snowpack.nx": nx,
            "snowpack.ny": ny,
            "snowpack.nz": nz,
            "snowpack.eave_gap": gap,
            "snowpack.density_min": 300.0,
            "snowpack.density_max": 300.0,
            "bonds.stiffness": 1.0e4,
            "simulation.dt": DT,
        }
    )
    along, across = pack_extent(sc.snowpack)
    return sc.with_overrides(
        {
            "roof.length": round(gap + along + 1.0, 6),
            "roof.width": round(across + 1.0, 6),
        }
    )


def default_steps(n: int) -> int:
    return max(10, min(1000, round(2.0e6 / n)))


def baseline_steps(n: int, steps: int) -> int:
    return max(2, min(steps, round(2.0e5 / n)))


# -- measurements inside a worker interpreter -----------------------------------


def _max_rss() -> int:
    """Peak resident set of this process so far [bytes]."""
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak if sys.platform == "darwin" else peak * KB)


def _rss() -> int | None:
    """Current resident set [bytes], where /proc tells it."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return None
    return pages * os.sysconf("SC_PAGE_SIZE")


def _set_threads(t: int) -> bool:
    import numba

    if t > numba.config.NUMBA_NUM_THREADS:
        return False
    numba.set_num_threads(t)
    return True


def _snapshot(engine) -> dict[str, Any]:
    return {k: v.copy() for k, v in engine.mutable_arrays().items()}


def _restore(engine, snap: dict[str, Any], step: int, rebuilds: int) -> None:
    engine.restore({k: v.copy() for k, v in snap.items()}, step, rebuilds)


_ALIASES = {"old_ptr": "nl_ptr", "old_j": "nl_j", "old_hist": "nl_hist"}


def _kernel_args(fn, engine) -> list[Any]:
    """A kernel's arguments, by parameter name, from the engine's arrays."""
    import inspect

    from snowslide.kernels import step as ks

    skin = float(engine.params[ks.P_SKIN])
    args: list[Any] = []
    for name in inspect.signature(fn.py_func).parameters:
        if name == "params":
            args.append(engine.params)
        elif name == "skin":
            args.append(skin)
        elif name == "limit2":  # as advance passes it
            args.append(ks.rebuild_limit2(skin))
        else:
            args.append(engine.arrays[_ALIASES.get(name, name)])
    return args


def _passes() -> dict[str, Any]:
    from snowslide.kernels import forces, grid
    from snowslide.kernels import step as ks

    return {
        "pair_pass": forces.pair_pass,
        "finish_pass": ks.finish_pass,
        "build_neighbours": grid.build_neighbours,
    }


def _rebuild_now(engine) -> None:
    """One Verlet rebuild outside ``advance``, as ``advance`` does it."""
    fn = _passes()["build_neighbours"]
    a = engine.arrays
    a["nl_ptr"], a["nl_j"], a["nl_hist"] = fn(*_kernel_args(fn, engine))
    a["x_ref"][...] = a["x"]
    a["shift"][...] = 0.0


def _warm_interpreter() -> None:
    """Load (or compile) every kernel on a tiny slab, so RSS baselines hold it."""
    from snowslide.scene import build_scene
    from snowslide.simulate import Engine

    engine = Engine.from_scene(build_scene(slab_scenario(3, 3, 2)), DT)
    engine.advance(2)
    _rebuild_now(engine)
    for name, fn in _passes().items():
        if name != "build_neighbours":
            fn(*_kernel_args(fn, engine))


def measure_size(spec: dict[str, Any]) -> dict[str, Any]:
    """Everything measured on one slab size (run in a fresh interpreter)."""
    import numba
    import numpy as np

    from snowslide import kernels  # noqa: F401  (sets the threading layer)
    from snowslide.scene import build_scene
    from snowslide.simulate import Engine

    n_req, steps, threads = spec["n"], spec["steps"], spec["threads"]
    _warm_interpreter()
    rss0, peak0 = _rss(), _max_rss()
    nx, ny, nz = slab_shape(n_req)
    load = os.getloadavg()
    t0 = time.perf_counter()
    scene = build_scene(slab_scenario(nx, ny, nz))
    t1 = time.perf_counter()
    engine = Engine.from_scene(scene, DT)
    engine.advance(0)
    t2 = time.perf_counter()
    n = scene.particles.n
    arrays_bytes = sum(a.nbytes for a in engine.arrays.values())
    by_array = sorted(
        ((k, a.nbytes / n) for k, a in engine.arrays.items()), key=lambda kv: -kv[1]
    )
    usable = [t for t in threads if _set_threads(t)]
    if not usable:
        raise BenchError(f"none of --threads {threads} <= NUMBA_NUM_THREADS")
    warm = min(steps, 3)
    engine.advance(warm)  # thread pool up, caches warm
    _rebuild_now(engine)  # the peak below includes one Verlet rebuild
    rss1, peak1 = _rss(), _max_rss()
    snap, step0, reb0 = _snapshot(engine), engine.step, engine.rebuilds
    runs: dict[str, dict[str, Any]] = {}
    finals: dict[int, Any] = {}
    for t in usable:  # a first call at each thread count, untimed
        _set_threads(t)
        _restore(engine, snap, step0, reb0)
        engine.advance(warm)
    for _ in range(spec["repeat"]):
        for t in usable:  # interleaved, so slow spells of the machine hit all
            _set_threads(t)
            _restore(engine, snap, step0, reb0)
            cpu0, start = time.process_time(), time.perf_counter()
            status = engine.advance(steps)
            seconds = time.perf_counter() - start
            cpu = time.process_time() - cpu0
            if status != 0:
                raise BenchError(f"N = {n}: the slab went unstable (status {status})")
            best = runs.get(str(t))
            if best is None or seconds < best["seconds"]:
                runs[str(t)] = {
                    "seconds": seconds,
                    "particle_steps_per_s": n * steps / seconds,
                    "rebuilds": engine.rebuilds - reb0,
                    "cpu_seconds": cpu,
                    "cores_used": cpu / seconds,  # < threads: the machine was busy
                    "particle_steps_per_cpu_s": n * steps / cpu if cpu > 0 else None,
                }
            finals.setdefault(t, engine.arrays["x"].copy())
    first = finals[usable[0]]
    identical = all(np.array_equal(first, x) for x in finals.values())
    out: dict[str, Any] = {
        "n": n,
        "shape": [nx, ny, nz],
        "bonds": scene.bonds.n,
        "bonds_per_particle": scene.bonds.n / n,
        "neighbours_per_particle": len(engine.arrays["nl_j"]) / n,
        "steps": steps,
        "build_s": t1 - t0,
        "engine_s": t2 - t1,
        "load_avg": list(load),
        "threads": runs,
        "identical_across_threads": bool(identical),
        "threading_layer": numba.threading_layer(),
        "memory": {
            "arrays_bytes_per_particle": arrays_bytes / n,
            "arrays_bytes_per_particle_by_array": dict(by_array),
            "peak_rss_bytes_per_particle": (peak1 - peak0) / n,
            "rss_growth_bytes_per_particle": (
                (rss1 - rss0) / n if rss0 is not None and rss1 is not None else None
            ),
        },
    }
    if spec.get("breakdown"):
        _restore(engine, snap, step0, reb0)
        out["breakdown"] = breakdown(engine, usable, spec["breakdown_reps"])
    if spec.get("baseline") and BASELINE.exists():
        _restore(engine, snap, step0, reb0)
        out["numpy"] = measure_baseline(engine, spec["baseline_steps"], runs)
    return out


def breakdown(engine, threads, reps: int, rounds: int = 3) -> dict[str, Any]:
    """Seconds per call of each kernel pass called alone from Python, and of one
    ``advance`` step, per thread count: the best of ``rounds`` rounds of ``reps``
    calls each, the passes and ``advance`` interleaved so that a busy spell of
    the machine does not land on one of them, each timing from the same state
    (a pass called alone repeats on its own output: finish_pass would add the
    bond slots to the force again). ``rest`` is what an ``advance`` step spends
    outside the per-step passes (the rebuild check, rebuilds if any)."""
    n = engine.scene.particles.n
    out: dict[str, Any] = {"n": n, "reps": reps, "rounds": rounds}
    snap, step0, reb0 = _snapshot(engine), engine.step, engine.rebuilds
    for t in threads:
        _set_threads(t)
        row: dict[str, Any] = {}
        calls: dict[str, Callable[..., Any]] = {}
        for name, fn in _passes().items():
            try:
                fn(*_kernel_args(fn, engine))
                calls[name] = fn
            except Exception as exc:  # a changed kernel signature: say so, go on
                row[name] = None
                row[f"{name}_error"] = f"{type(exc).__name__}: {exc}"
        for _ in range(rounds):
            for name, fn in calls.items():
                _restore(engine, snap, step0, reb0)
                args = _kernel_args(fn, engine)  # restore may replace arrays
                start = time.perf_counter()
                for _ in range(reps):
                    fn(*args)
                per_call = (time.perf_counter() - start) / reps
                row[name] = min(row.get(name) or math.inf, per_call)
            _restore(engine, snap, step0, reb0)
            start = time.perf_counter()
            engine.advance(reps)  # the steps in compiled code, one call
            per_call = (time.perf_counter() - start) / reps
            name = "advance_per_step"
            row[name] = min(row.get(name) or math.inf, per_call)
        parts = [row.get(k) for k in STEP_PASSES]
        if all(p is not None for p in parts):
            row["rest"] = row["advance_per_step"] - sum(parts)
        row["advance_rebuilds"] = engine.rebuilds - reb0
        out[str(t)] = row
    _restore(engine, snap, step0, reb0)
    return out


def measure_baseline(engine, steps: int, runs) -> dict[str, Any]:
    """The numpy step on the engine's current state: speed and deviation."""
    import importlib.util

    import numpy as np

    spec = importlib.util.spec_from_file_location("numpy_baseline", BASELINE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    n = engine.scene.particles.n
    base = module.NumpyStep.from_engine(engine)
    start = time.perf_counter()
    status = base.advance(steps)
    seconds = time.perf_counter() - start
    engine.advance(steps)
    dev = float(np.abs(base.a["x"] - engine.arrays["x"]).max())
    ps = n * steps / seconds
    return {
        "steps": steps,
        "seconds": seconds,
        "status": int(status),
        "particle_steps_per_s": ps,
        "max_abs_deviation_m": dev,
        "ratio": {t: r["particle_steps_per_s"] / ps for t, r in runs.items()},
    }


def measure_startup() -> dict[str, Any]:
    """Import, tiny scene, engine and first ``advance(0)``, each timed [s]."""
    t0 = time.perf_counter()
    from snowslide.scene import build_scene
    from snowslide.simulate import Engine

    t1 = time.perf_counter()
    scene = build_scene(slab_scenario(3, 3, 2))
    t2 = time.perf_counter()
    engine = Engine.from_scene(scene, DT)  # compiles the neighbour search
    t3 = time.perf_counter()
    engine.advance(0)  # compiles the step
    t4 = time.perf_counter()
    return {
        "import_s": t1 - t0,
        "scene_s": t2 - t1,
        "engine_s": t3 - t2,
        "first_advance_s": t4 - t3,
        "jit_s": t4 - t2,
        "total_s": t4 - t0,
    }


def measure_default_scene(duration: float) -> dict[str, Any]:
    """The default scenario for ``duration`` s with ``snowslide.run``."""
    from snowslide.config import Scenario
    from snowslide.simulate import run

    sc = Scenario().with_overrides({"simulation.duration": duration})
    with tempfile.TemporaryDirectory(prefix="snowslide-bench-") as tmp:
        summary = run(sc, out=Path(tmp) / "run")
    return {
        "duration": duration,
        "particles": summary["particles"],
        "steps": summary["steps"],
        "dt": summary["dt"],
        "sim_time": summary["sim_time"],
        "stepping_time": summary["stepping_time"],
        "wall_time": summary["wall_time"],
        "realtime_factor": summary["sim_time"] / summary["stepping_time"],
        "particle_steps_per_s": summary.get("particle_steps_per_second"),
    }


_WORKERS: dict[str, Callable[[dict[str, Any]], dict[str, Any]]] = {
    "size": measure_size,
    "startup": lambda spec: measure_startup(),
    "default": lambda spec: measure_default_scene(spec["duration"]),
}


def _worker_main(argv: Sequence[str]) -> int:
    kind, spec = argv[0], json.loads(argv[1])
    try:
        result = _WORKERS[kind](spec)
    except BenchError as exc:
        print(json.dumps({"error": str(exc)}))
        return EXIT_FAILED
    print(json.dumps(result))
    return 0


# -- the driver ----------------------------------------------------------------


def _in_subprocess(kind: str, spec: dict[str, Any], env=None) -> dict[str, Any]:
    """Run one worker in a fresh interpreter; returns (result, process wall [s])."""
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "snowslide.bench", kind, json.dumps(spec)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        check=False,
    )
    wall = time.perf_counter() - start
    lines = proc.stdout.strip().splitlines()
    try:
        result = json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError):
        raise BenchError(
            f"the {kind} measurement failed (exit {proc.returncode}); "
            "see the messages above"
        ) from None
    if "error" in result:
        raise BenchError(result["error"])
    result["process_wall_s"] = wall
    return result


def _say(text: str) -> None:
    print(f"[bench] {text}", file=sys.stderr, flush=True)


def run_bench(args: argparse.Namespace) -> dict[str, Any]:
    """Measure everything; returns the JSON document."""
    sizes = args.sizes or (QUICK_SIZES if args.quick else NAMED_SIZES["small"])
    repeat = args.repeat or (1 if args.quick else 3)
    duration = args.default_duration or (0.1 if args.quick else 1.0)
    target_bd = BREAKDOWN_N if args.breakdown is None else args.breakdown
    bd_n = min(sizes, key=lambda n: abs(math.log(n / target_bd))) if target_bd else None
    started = time.time()
    load_before = os.getloadavg()
    results: dict[str, Any] = {"sizes": []}
    for n in sizes:
        steps = args.steps or (min(50, default_steps(n)) if args.quick else None)
        steps = steps or default_steps(n)
        spec = {
            "n": n,
            "steps": steps,
            "threads": list(args.threads),
            "repeat": repeat,
            "baseline": True,
            "baseline_steps": baseline_steps(n, steps),
            "breakdown": n == bd_n,
            "breakdown_reps": max(3, min(100, round(1.0e6 / n))),
        }
        _say(
            f"N = {n:,}: {steps} steps x {repeat} at threads {args.threads} "
            f"(load {_load()})"
        )
        results["sizes"].append(_in_subprocess("size", spec))
    if not args.sizes_only:
        _say("cold JIT compile (empty NUMBA_CACHE_DIR)")
        with tempfile.TemporaryDirectory(prefix="snowslide-numba-") as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            results["jit_cold"] = _in_subprocess("startup", {}, env=env)
        _say("cached start-up")
        results["startup_cached"] = _in_subprocess("startup", {})
        _say(f"default scene for {duration} s simulated")
        results["default_scene"] = _in_subprocess("default", {"duration": duration})
    for entry in results["sizes"]:
        if "breakdown" in entry:
            results["breakdown"] = entry.pop("breakdown")
    _add_speedups(results)
    results["meta"] = _meta(args, started, load_before)
    results["targets"] = evaluate_targets(results)
    return results


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


# settings that change how the kernels' threads behave, recorded with the results
_THREAD_ENV = (
    "NUMBA_NUM_THREADS",
    "NUMBA_THREADING_LAYER",
    "NUMBA_CACHE_DIR",
    "OMP_WAIT_POLICY",
    "OMP_NUM_THREADS",
    "OMP_PROC_BIND",
    "GOMP_SPINCOUNT",
)


def _meta(args, started: float, load_before) -> dict[str, Any]:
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
        "env": {k: os.environ[k] for k in _THREAD_ENV if k in os.environ},
        "repeat": args.repeat,
        "quick": bool(args.quick),
    }


# -- targets -------------------------------------------------------------------


def _target(name, target, measured, higher_is_better, note="") -> dict[str, Any]:
    if measured is None:
        verdict = "n/a"
    elif higher_is_better:
        ok = measured >= target
        verdict = "PASS" if ok else f"short by {target / measured:.2f}x"
    else:
        ok = measured <= target
        verdict = "PASS" if ok else f"over by {measured / target:.2f}x"
    return {
        "name": name,
        "target": target,
        "measured": measured,
        "verdict": verdict,
        "passed": verdict == "PASS",
        "note": note,
    }


def evaluate_targets(r: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue #5 targets, each PASS, short by / over by, or n/a."""
    sizes = r["sizes"]
    top = str(max(int(t) for s in sizes for t in s["threads"]))
    by_n = {s["n"]: s for s in sizes}
    ps48 = by_n.get(48_000, {}).get("threads", {}).get("2", {})
    speedups = [
        s["speedup"] for s in sizes if s["n"] >= 48_000 and s.get("speedup") is not None
    ]
    ps_top = [s["threads"][top]["particle_steps_per_s"] for s in sizes]
    spread = max(ps_top) / min(ps_top) if len(ps_top) > 1 else None
    big = max(sizes, key=lambda s: s["n"])
    mem = big["memory"]
    span = f"N = {min(by_n):,}..{max(by_n):,}, {top} thr"
    return [
        _target(
            "p-steps/s, 2 thr, N = 48k",
            1.0e7,
            ps48.get("particle_steps_per_s"),
            True,
        ),
        _target(
            "speed-up 2/1, N >= 48k",
            1.7,
            min(speedups) if speedups else None,
            True,
        ),
        _target("p-steps/s spread max/min", 2.0, spread, False, span),
        _target(
            "engine arrays B/particle",
            1024.0,
            mem["arrays_bytes_per_particle"],
            False,
            f"N = {big['n']:,}",
        ),
        _target(
            "peak RSS B/particle",
            1024.0,
            mem["peak_rss_bytes_per_particle"],
            False,
            f"N = {big['n']:,}, incl. scene build",
        ),
        _target(
            "cached start-up [s]",
            2.0,
            r.get("startup_cached", {}).get("process_wall_s"),
            False,
            "process: import, tiny scene, advance(0)",
        ),
        _target(
            "default scene, x real time",
            1.0,
            r.get("default_scene", {}).get("realtime_factor"),
            True,
            "sim_time / stepping_time"
            + (f", {ds['sim_time']:.2f} s" if (ds := r.get("default_scene")) else ""),
        ),
    ]


def _add_speedups(results: dict[str, Any]) -> None:
    for s in results["sizes"]:
        t = s["threads"]
        s["speedup"] = (
            t["2"]["particle_steps_per_s"] / t["1"]["particle_steps_per_s"]
            if "1" in t and "2" in t
            else None
        )


# -- the report ----------------------------------------------------------------


def _si(x: float | None) -> str:
    """Compact: 734980 -> 735k, 1.2e7 -> 12M."""
    if x is None:
        return "-"
    for scale, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(x) >= scale:
            return f"{x / scale:.3g}{prefix}"
    return f"{x:.3g}"


def _fmt(x: float | None) -> str:
    """Targets: large values compact, bytes and small values plain."""
    if x is None:
        return "-"
    return _si(x) if abs(x) >= 1e5 else f"{x:.3g}" if abs(x) < 100 else f"{x:.0f}"


def print_report(r: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    threads = sorted({int(t) for s in r["sizes"] for t in s["threads"]})
    table = Table(title="speed: bonded slab on the 40 deg roof, dt = 1e-4 s")
    for col in ("N", "nx*ny*nz", "bonds/p", "nbrs/p", "steps"):
        table.add_column(col, justify="right")
    for t in threads:
        table.add_column(f"p-steps/s {t}t", justify="right")
    table.add_column("2t/1t", justify="right")
    table.add_column("cores used", justify="right")
    table.add_column("load", justify="right")
    for s in r["sizes"]:
        row = [
            f"{s['n']:,}",
            "x".join(map(str, s["shape"])),
            f"{s['bonds_per_particle']:.2f}",
            f"{s['neighbours_per_particle']:.2f}",
            str(s["steps"]),
        ]
        row += [
            _si(s["threads"].get(str(t), {}).get("particle_steps_per_s"))
            for t in threads
        ]
        row.append(f"{s['speedup']:.2f}" if s.get("speedup") else "-")
        row.append(
            "/".join(
                f"{s['threads'].get(str(t), {}).get('cores_used', math.nan):.1f}"
                for t in threads
            )
        )
        row.append(f"{s['load_avg'][0]:.2f}")
        table.add_row(*row)
    console.print(table)
    table = Table(title="numpy baseline (same step, same slab) and memory")
    table.add_column("N", justify="right")
    table.add_column("numpy p-steps/s", justify="right")
    table.add_column("steps", justify="right")
    for t in threads:
        table.add_column(f"x numpy {t}t", justify="right")
    table.add_column("max dev [m]", justify="right")
    table.add_column("arrays B/p", justify="right")
    table.add_column("peak RSS B/p", justify="right")
    for s in r["sizes"]:
        nump, mem = s.get("numpy", {}), s["memory"]
        ratio = nump.get("ratio", {})
        dev = nump.get("max_abs_deviation_m")
        table.add_row(
            f"{s['n']:,}",
            _si(nump.get("particle_steps_per_s")),
            str(nump.get("steps", "-")),
            *[f"{ratio[str(t)]:.1f}x" if str(t) in ratio else "-" for t in threads],
            f"{dev:.1e}" if dev is not None else "-",
            f"{mem['arrays_bytes_per_particle']:.0f}",
            f"{mem['peak_rss_bytes_per_particle']:.0f}",
        )
    console.print(table)
    bd = r.get("breakdown")
    if bd:
        t2 = Table(
            title=(
                f"kernel passes alone, ms per call (best of {bd['rounds']} x "
                f"{bd['reps']}), "
                f"N = {bd['n']:,}"
            )
        )
        t2.add_column("pass")
        for t in threads:
            if str(t) in bd:
                t2.add_column(f"{t} thr", justify="right")
                t2.add_column("share", justify="right")
        names = (
            *STEP_PASSES,
            "rest",
            "advance_per_step",
            "build_neighbours",
        )
        for name in names:
            cells = [name]
            for t in threads:
                row = bd.get(str(t))
                if row is None:
                    continue
                v = row.get(name)
                total = row.get("advance_per_step")
                cells.append(f"{v * 1e3:.2f}" if v is not None else "-")
                cells.append(
                    f"{v / total:.0%}"
                    if v is not None and total and name != "build_neighbours"
                    else ""
                )
            t2.add_row(*cells)
        console.print(t2)
    if "jit_cold" in r:
        _print_startup(console, r)
    t3 = Table(title="targets (issue #5)")
    for col in ("target", "goal", "measured", "verdict", "note"):
        t3.add_column(col)
    for tg in r["targets"]:
        goal = tg["target"]
        t3.add_row(
            tg["name"],
            _fmt(goal),
            _fmt(tg["measured"]),
            tg["verdict"],
            tg["note"],
        )
    console.print(t3)
    meta = r["meta"]
    console.print(
        f"load average before {_fmt_load(meta['load_avg_before'])}, after "
        f"{_fmt_load(meta['load_avg_after'])} on {meta['cpu_count']} cores; "
        f"threading layer {r['sizes'][0]['threading_layer']}; commit {meta['commit']}"
        + "".join(f"; {k}={v}" for k, v in meta.get("env", {}).items())
    )


def _print_startup(console, r: dict[str, Any]) -> None:
    jc, sc, ds = r["jit_cold"], r["startup_cached"], r["default_scene"]
    console.print(
        f"JIT compile, cold: {jc['jit_s']:.1f} s (process {jc['process_wall_s']:.1f} s)"
        f"; start-up, cached: {sc['process_wall_s']:.2f} s (import "
        f"{sc['import_s']:.2f}, scene {sc['scene_s']:.2f}, kernels "
        f"{sc['jit_s']:.2f})"
    )
    console.print(
        f"default scene: {ds['sim_time']:.2f} s simulated in "
        f"{ds['stepping_time']:.2f} s stepping ({ds['steps']} steps of "
        f"{ds['dt']:.3g} s, {ds['particles']} particles): "
        f"{ds['realtime_factor']:.2f}x real time"
    )


def _fmt_load(load: Sequence[float]) -> str:
    return "/".join(f"{x:.2f}" for x in load)


if __name__ == "__main__":
    sys.exit(_worker_main(sys.argv[1:]))
