"""Measurements of the benchmark, each run in a fresh interpreter.

``python benchmarks/bench_measure.py KIND SPEC_JSON`` prints one JSON line:
KIND ``size`` (a bonded slab of N particles: speed at each thread count,
memory, the numpy baseline, a pass breakdown), ``startup`` (import, tiny
scene, first ``advance``), ``default`` (the default scene with
``snowslide.run``) or ``contention`` (one size at 1 thread and at all cores
while a second process keeps one core busy). bench.py drives them.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

DT = 1.0e-4  # [s] fixed step of every benchmark slab
# the slab lattices (snowpack.lattice): hcp, snowslide's pack; cubic, the peers'
LATTICES = ("hcp", "cubic")
KB = 1024
# particles -> (nx along the eave, ny along the slope, nz layers)
SHAPES: dict[int, tuple[int, int, int]] = {
    1_500: (25, 15, 4),  # the default pack
    6_000: (50, 30, 4),
    48_000: (100, 60, 8),
    400_000: (250, 200, 8),
    1_000_000: (500, 250, 8),
}
STEP_PASSES = ("pair_pass", "finish_pass")  # the passes of one step, in order
BASELINE = Path(__file__).resolve().parent / "numpy_baseline.py"
SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


class BenchError(RuntimeError):
    """A measurement that could not be taken; the message is for the user."""


def slab_shape(n: int) -> tuple[int, int, int]:
    """(nx, ny, nz) of about ``n`` particles: a listed shape, else nx ~ 2 ny."""
    if n in SHAPES:
        return SHAPES[n]
    nz = min(4 if n < 20_000 else 8, n)
    ny = max(1, round(math.sqrt(n / nz / 2.0)))
    nx = max(1, round(n / nz / ny))
    return nx, ny, nz


def slab_scenario(nx: int, ny: int, nz: int, lattice: str = "hcp"):
    """The benchmark scenario: a slab (300 kg/m^3, k = 1e4 N/m) lying wholly
    on a default 40-degree roof 1 m larger than it, dt = 1e-4 s. ``lattice``:
    hcp (snowslide's default pack, ~5.5 bonds a particle) or cubic (the
    peers' decks' slab, ~2.9)."""
    from snowslide.config import Scenario
    from snowslide.config.lattice import pack_extent

    gap = 0.1  # [m] from the eave: the whole slab sits on the roof
    sc = Scenario().with_overrides(
        {
            "snowpack.nx": nx,
            "snowpack.ny": ny,
            "snowpack.nz": nz,
            "snowpack.lattice": lattice,
            "snowpack.eave_gap": gap,
            "snowpack.density_min": 300.0,
            "snowpack.density_max": 300.0,
            "bonds.stiffness": 1.0e4,
            "simulation.dt": DT,
        }
    )
    p = sc.snowpack
    along, across = pack_extent(p.lattice, p.radius, p.nx, p.ny, p.nz)
    return sc.with_overrides(
        {
            "roof.length": round(gap + along + 1.0, 6),
            "roof.width": round(across + 1.0, 6),
            "roof.walls": False,  # the roof alone, as the peer codes' scene
        }
    )


def slab_engine(n: int, lattice: str = "hcp"):
    """A fresh engine on the slab of about ``n`` particles."""
    from snowslide.scene import build_scene
    from snowslide.simulate import Engine

    scene = build_scene(slab_scenario(*slab_shape(n), lattice=lattice))
    return Engine.from_scene(scene, DT)


def _proc_status(key: str) -> int | None:
    """A size field of /proc/self/status [bytes] (Linux), else None."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * KB
    except OSError:
        return None
    return None


def _reset_peak_rss() -> int:
    """Start a new peak of this process's resident set here; its size now.

    On Linux the peak (VmHWM) is reset to the present resident set (writing 5
    to /proc/self/clear_refs), so a peak set earlier (the kernels' compile,
    hundreds of MB) cannot hide the slab's. Elsewhere the process's peak so
    far (ru_maxrss), which only a larger peak can pass."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        now = _proc_status("VmRSS")
        if now is not None:
            return now
    except OSError:
        pass
    return _max_rss()


def _peak_rss() -> int:
    """Peak resident set since :func:`_reset_peak_rss` [bytes]."""
    hwm = _proc_status("VmHWM")
    return hwm if hwm is not None else _max_rss()


def _max_rss() -> int:
    """Peak resident set of this process so far [bytes]."""
    import resource

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak if sys.platform == "darwin" else peak * KB)


def _set_threads(t: int) -> bool:
    import numba

    if t > numba.config.NUMBA_NUM_THREADS:
        return False
    numba.set_num_threads(t)
    return True


class Snapshot:
    """A copy of an engine's state, put back exactly with :meth:`restore`."""

    def __init__(self, engine) -> None:
        self.engine = engine
        self.arrays = {k: v.copy() for k, v in engine.state.arrays().items()}
        self.counters = (engine.state.step, engine.state.rebuilds)

    def restore(self) -> None:
        from snowslide.kernels import containers as kc
        from snowslide.kernels.step import verlet_reference

        e = self.engine
        st = e.state
        st.restore({k: v.copy() for k, v in self.arrays.items()})
        st.step, st.rebuilds = self.counters
        # pass 1's test of the Verlet rows for the lists put back, as advance
        # sets it: a pass called alone skips the rows a step would
        verlet_reference(e._kmodel, kc.kernel_state(st), e._kwork)


def _passes(engine) -> dict[str, Callable[[], Any]]:
    """Each kernel pass alone, as ``advance`` calls it, on the engine's state."""
    from snowslide.kernels import containers as kc
    from snowslide.kernels.grid import rebuild
    from snowslide.kernels.pairs import pair_pass
    from snowslide.kernels.step import finish_pass, rebuild_limit2

    e = engine
    limit2 = rebuild_limit2(e.model.skin)

    def args():
        return (e._kmodel, e._kparams, e._klaws, kc.kernel_state(e.state), e._kwork)

    def neighbours():
        ks = kc.kernel_state(e.state)
        rebuild(e._kmodel, e._kparams, ks)

    return {
        "pair_pass": lambda: pair_pass(*args()),
        "finish_pass": lambda: finish_pass(*args(), limit2),
        "build_neighbours": neighbours,
    }


def measure_size(spec: dict[str, Any]) -> dict[str, Any]:
    """Everything measured on one slab size (in a fresh interpreter)."""
    import numba
    import numpy as np

    from snowslide import kernels  # noqa: F401  (sets the threading layer)

    n_req, steps, threads = spec["n"], spec["steps"], spec["threads"]
    tiny = slab_engine(12)  # load (or compile) every kernel first, the
    tiny.advance(2)  # rebuild's too: loading code costs a few MB once, not
    _passes(tiny)["build_neighbours"]()  # per particle
    peak0 = _reset_peak_rss()
    load = os.getloadavg()
    t0 = time.perf_counter()
    lattice = spec.get("lattice", "hcp")
    engine = slab_engine(n_req, lattice)
    t1 = time.perf_counter()
    engine.advance(0)
    n = engine.model.n
    arrays = _engine_arrays(engine)
    usable = [t for t in threads if _set_threads(t)]
    if not usable:
        raise BenchError(f"none of --threads {threads} <= NUMBA_NUM_THREADS")
    warm = min(steps, 3)
    engine.advance(warm)  # thread pool up, caches warm
    _passes(engine)["build_neighbours"]()  # the peak below includes one rebuild
    peak1 = _peak_rss()
    snap = Snapshot(engine)
    runs: dict[str, dict[str, Any]] = {}
    finals: dict[int, Any] = {}
    for t in usable:  # a first call at each thread count, untimed
        _set_threads(t)
        snap.restore()
        engine.advance(warm)
    for _ in range(spec["repeat"]):
        for t in usable:  # interleaved, so slow spells of the machine hit all
            _set_threads(t)
            snap.restore()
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
                    "rebuilds": engine.state.rebuilds - snap.counters[1],
                    "cpu_seconds": cpu,
                    "cores_used": cpu / seconds,  # < threads: the machine was busy
                }
            finals.setdefault(t, engine.state.x.copy())
    first = finals[usable[0]]
    peak = (peak1 - peak0) / n if peak1 > peak0 else None
    out: dict[str, Any] = {
        "n": n,
        "shape": list(slab_shape(n_req)),
        "lattice": lattice,
        "bonds": engine.model.bonds.n,
        "bonds_per_particle": engine.model.bonds.n / n,
        "neighbours_per_particle": len(engine.state.nl_j) / n,
        "steps": steps,
        "build_s": t1 - t0,
        "load_avg": list(load),
        "threads": runs,
        "identical_across_threads": all(
            bool(np.array_equal(first, x)) for x in finals.values()
        ),
        "threading_layer": numba.threading_layer(),
        "memory": {
            "arrays_bytes_per_particle": sum(a.nbytes for a in arrays.values()) / n,
            "arrays_bytes_per_particle_by_array": {
                k: a.nbytes / n
                for k, a in sorted(arrays.items(), key=lambda kv: -kv[1].nbytes)
            },
            # None: an earlier peak of the process covered the slab's (no /proc)
            "peak_rss_bytes_per_particle": peak,
        },
    }
    if spec.get("breakdown"):
        snap.restore()
        out["breakdown"] = breakdown(engine, usable, spec["breakdown_reps"])
    if spec.get("baseline"):
        snap.restore()
        out["numpy"] = measure_baseline(engine, spec["baseline_steps"], runs)
    return out


def _engine_arrays(engine) -> dict[str, Any]:
    """Every array a running engine holds: Model, State, law constants, scratch."""
    m = engine.model
    arrays = {f"state.{k}": v for k, v in engine.state.arrays().items()}
    arrays |= {f"model.{k}": getattr(m, k) for k in ("radius", "mass", "inertia")}
    arrays |= {
        f"bonds.{k}": getattr(m.bonds, k)
        for k in ("i", "j", "rest_length", "jitter", "ptr", "in_ptr", "in_bond")
    }
    arrays |= {f"laws.{k}": v for k, v in engine.constants._asdict().items()}
    arrays |= {f"work.{k}": v for k, v in engine.work.items()}
    return arrays


def breakdown(engine, threads, reps: int, rounds: int = 3) -> dict[str, Any]:
    """Seconds per call of each kernel pass called alone, and of one
    ``advance`` step, per thread count: the best of ``rounds`` rounds of
    ``reps`` calls, passes and ``advance`` interleaved, each from the same
    state. ``rest`` is what a step spends outside its passes (the rebuild
    check, rebuilds if any)."""
    out: dict[str, Any] = {"n": engine.model.n, "reps": reps, "rounds": rounds}
    snap = Snapshot(engine)
    passes = _passes(engine)
    for t in threads:
        _set_threads(t)
        row: dict[str, Any] = {}
        for _ in range(rounds):
            for name, call in passes.items():
                snap.restore()
                start = time.perf_counter()
                for _ in range(reps):
                    call()
                per_call = (time.perf_counter() - start) / reps
                row[name] = min(row.get(name, math.inf), per_call)
            snap.restore()
            start = time.perf_counter()
            engine.advance(reps)
            per_step = (time.perf_counter() - start) / reps
            row["advance_per_step"] = min(
                row.get("advance_per_step", math.inf), per_step
            )
        row["rest"] = row["advance_per_step"] - sum(row[k] for k in STEP_PASSES)
        out[str(t)] = row
    snap.restore()
    return out


def measure_baseline(engine, steps: int, runs) -> dict[str, Any]:
    """The numpy step of numpy_baseline.py on the engine's state: its speed and
    its largest deviation from the kernels' trajectory."""
    import importlib.util

    import numpy as np

    if not BASELINE.is_file():
        raise BenchError(f"the numpy baseline {BASELINE} is missing")
    spec = importlib.util.spec_from_file_location("numpy_baseline", BASELINE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    n = engine.model.n
    base = module.NumpyStep.from_engine(engine)
    start = time.perf_counter()
    status = base.advance(steps)
    seconds = time.perf_counter() - start
    engine.advance(steps)
    dev = float(np.abs(base.a["x"] - engine.state.x).max())
    ps = n * steps / seconds
    return {
        "steps": steps,
        "seconds": seconds,
        "status": int(status),
        "particle_steps_per_s": ps,
        "max_abs_deviation_m": dev,
        "ratio": {t: r["particle_steps_per_s"] / ps for t, r in runs.items()},
    }


def measure_startup(spec: dict[str, Any]) -> dict[str, Any]:
    """Import, tiny scene, engine and first ``advance(0)``, each timed [s]."""
    t0 = time.perf_counter()
    from snowslide.scene import build_scene
    from snowslide.simulate import Engine

    t1 = time.perf_counter()
    scene = build_scene(slab_scenario(3, 3, 2))
    t2 = time.perf_counter()
    engine = Engine.from_scene(scene, DT)  # loads or compiles the neighbour search
    t3 = time.perf_counter()
    engine.advance(0)  # loads or compiles the step
    t4 = time.perf_counter()
    return {
        "import_s": t1 - t0,
        "scene_s": t2 - t1,
        "engine_s": t3 - t2,
        "first_advance_s": t4 - t3,
        "jit_s": t4 - t2,
        "total_s": t4 - t0,
    }


def measure_thaw_scene(spec: dict[str, Any]) -> dict[str, Any]:
    """The default scene (scenarios/default.toml, the 8 h thaw of ``snowslide
    run``) with ``snowslide.run``: its dynamic clock (the releases) against
    real time, and its Verlet rebuilds' share of that clock's wall time (the
    rebuild count times one build of its lists, timed on its start)."""
    import numpy as np

    from snowslide.config import Scenario
    from snowslide.kernels.grid import build_neighbours
    from snowslide.scene import build_scene
    from snowslide.simulate import run

    sc = Scenario.from_toml(SCENARIOS / "default.toml")
    if spec.get("duration"):
        sc = sc.with_overrides({"simulation.duration": spec["duration"]})
    with tempfile.TemporaryDirectory(prefix="snowslide-bench-") as tmp:
        summary = run(sc, out=Path(tmp) / "run")
    start = build_scene(sc)
    m, x = start.model, start.state.x
    empty = (np.zeros(m.n + 1, np.int64), np.zeros(0, np.int32), np.zeros((0, 3)))
    build_neighbours(x, m.radius, m.skin, m.bonds.ptr, m.bonds.j, *empty)
    reps = 50
    start = time.perf_counter()
    for _ in range(reps):
        build_neighbours(x, m.radius, m.skin, m.bonds.ptr, m.bonds.j, *empty)
    rebuild_s = (time.perf_counter() - start) / reps
    clock, wall = summary["clock"], summary["clock_wall"]
    rebuilds = summary["neighbour_rebuilds"]
    return {
        "particles": summary["particles"],
        "steps": summary["steps"],
        "dt": summary["dt"],
        "sim_time": summary["sim_time"],
        "dynamic_sim_s": clock["dynamic_s"],
        "dynamic_wall_s": wall["dynamic_s"],
        "slow_wall_s": wall["slow_s"],
        "stepping_time": summary["stepping_time"],
        "dynamic_realtime_factor": (
            clock["dynamic_s"] / wall["dynamic_s"] if wall["dynamic_s"] > 0 else None
        ),
        "rebuilds": rebuilds,
        "rebuild_s": rebuild_s,
        "rebuild_share_of_stepping": rebuilds * rebuild_s / summary["stepping_time"],
    }


def measure_default_scene(spec: dict[str, Any]) -> dict[str, Any]:
    """The paper's Table II scene (``Scenario()``, the library's default, and
    scenarios/paper_table2.toml) for ``spec["duration"]`` s with
    ``snowslide.run``, ``spec["repeat"]`` times (default 1). The real-time
    factor is the fastest run's, as the slabs keep their fastest: on a shared
    host one run of a second can take half as long again as the next
    (benchmarks/LOG.md); every run's stepping time is kept, and the
    median's factor beside it."""
    from snowslide.config import Scenario
    from snowslide.simulate import run

    sc = Scenario().with_overrides({"simulation.duration": spec["duration"]})
    times, fastest = [], None
    for _ in range(spec.get("repeat", 1)):
        with tempfile.TemporaryDirectory(prefix="snowslide-bench-") as tmp:
            summary = run(sc, out=Path(tmp) / "run")
        times.append(summary["stepping_time"])
        if fastest is None or summary["stepping_time"] < fastest["stepping_time"]:
            fastest = summary
    sim_time = fastest["sim_time"]  # the same in every run: the same steps
    return {
        "duration": spec["duration"],
        "particles": fastest["particles"],
        "steps": fastest["steps"],
        "dt": fastest["dt"],
        "sim_time": sim_time,
        "stepping_time": fastest["stepping_time"],
        "stepping_times": times,
        "wall_time": fastest["wall_time"],  # the fastest run's, as its stepping
        "realtime_factor": sim_time / fastest["stepping_time"],
        "realtime_factor_median": sim_time / statistics.median(times),
        "rebuilds": fastest.get("neighbour_rebuilds"),
    }


def measure_contention(spec: dict[str, Any]) -> dict[str, Any]:
    """One slab at 1 thread and at every core (``simulation.threads = 0``, as a
    run chooses them: in calls of about 0.25 s through ThreadChoice) while a
    second process spins on one core: the all-cores time over the
    single-thread time."""
    from snowslide.simulate.threads import ThreadChoice

    engine = slab_engine(spec["n"])
    engine.advance(3)
    snap = Snapshot(engine)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)  # let the spinner take its core
        seconds: dict[str, float] = {}
        for _ in range(spec["repeat"]):
            for label, threads in (("1", 1), ("all", 0)):
                choice = ThreadChoice(threads, engine.model.n)
                snap.restore()
                engine.advance(2)  # wake the pool at this count
                snap.restore()
                start = time.perf_counter()
                done = 0
                while done < spec["steps"]:  # calls of ~0.25 s, as a run makes
                    n = min(spec["call_steps"], spec["steps"] - done)
                    choice.advance(engine.advance, n)
                    done += n
                took = time.perf_counter() - start
                seconds[label] = min(seconds.get(label, math.inf), took)
    finally:
        busy.kill()
        busy.wait()
    return {
        "n": engine.model.n,
        "steps": spec["steps"],
        "seconds_1_thread": seconds["1"],
        "seconds_all_cores": seconds["all"],
        "ratio_all_over_1": seconds["all"] / seconds["1"],
        "cores": os.cpu_count(),
    }


WORKERS: dict[str, Callable[[dict[str, Any]], dict[str, Any]]] = {
    "size": measure_size,
    "startup": measure_startup,
    "default": measure_default_scene,
    "thaw": measure_thaw_scene,
    "contention": measure_contention,
}


def worker_main(argv: Sequence[str]) -> int:
    from snowslide._malloc import map_large_arrays

    map_large_arrays()  # as the command line does (snowslide.cli.main)
    kind, spec = argv[0], json.loads(argv[1])
    try:
        result = WORKERS[kind](spec)
    except BenchError as exc:
        print(json.dumps({"error": str(exc)}))
        return 1
    print(json.dumps(result))
    return 0


def in_subprocess(kind: str, spec: dict[str, Any], env=None) -> dict[str, Any]:
    """One measurement in a fresh interpreter; adds its process wall time [s]."""
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), kind, json.dumps(spec)],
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


if __name__ == "__main__":
    sys.exit(worker_main(sys.argv[1:]))
