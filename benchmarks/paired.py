"""Two versions of the kernels, timed call by call on one slab in one process.

``python benchmarks/paired.py OTHER_SRC [--n 48000] [--calls 60]
[--threads 1,2]``

A is the snowslide this interpreter imports; B is the package under OTHER_SRC
(the ``src`` folder of another checkout, e.g. a ``git worktree`` of the commit
to compare), copied to a temporary folder as ``snowslide_b`` with its imports
renamed. Both versions' pass 1 (``pair_pass``) and pass 2 (``finish_pass``) run
on A's slab of N particles (each side with the law constants its own
``law_constants`` makes and the scratch of its own ``work_arrays``),
alternating call by call, and so do their rebuilds' neighbour lists
(``build_neighbours``, row "lists"), at each thread count; the table gives each
side's fastest and median call and B / A: the ratio of the fastest calls and
the median of the call-by-call ratios. On a shared host whose speed drifts by a
third within minutes, the paired ratio is the steady figure: a pass that did
not change reads within a few per cent of 1. B's kernels compile on first use
(cached by their source).

``--advance START[,START...]`` times whole steps instead: each side builds the
Table II scene (``Scenario()``) with its own code, steps it to each START, and
its ``Engine.advance`` of ``--steps`` steps from that state is timed, calls
alternating (rebuilds, the rebuild test and the threads' waits included).
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from bench_measure import LATTICES, slab_engine
from snowslide.kernels.containers import kernel_state
from snowslide.kernels.step import rebuild_limit2

PASSES = (("pass 1", "snowslide.kernels.pairs", "pair_pass"),
          ("pass 2", "snowslide.kernels.step", "finish_pass"))  # fmt: skip


def renamed_copy(src: Path) -> Path:
    """Copy the package src/snowslide as snowslide_b, imports renamed, into a
    folder that depends on src only; returns the folder. The copies keep their
    originals' times, so numba's cache of B's kernels holds from run to run."""
    pkg = src / "snowslide"
    if not (pkg / "__init__.py").is_file():
        raise SystemExit(f"paired: {src} holds no snowslide package (give a src)")
    key = hashlib.sha256(str(src).encode()).hexdigest()[:12]
    into = Path(tempfile.gettempdir()) / "snowslide-paired" / key
    dest = into / "snowslide_b"
    shutil.rmtree(dest, ignore_errors=True)
    shutil.copytree(pkg, dest, ignore=shutil.ignore_patterns("__pycache__"))
    for f in dest.rglob("*.py"):
        text = f.read_text()
        text = re.sub(r"\bsnowslide\.", "snowslide_b.", text)
        text = re.sub(r"\bfrom snowslide import\b", "from snowslide_b import", text)
        text = re.sub(r"^import snowslide$", "import snowslide_b", text, flags=re.M)
        f.write_text(text)
        st = (pkg / f.relative_to(dest)).stat()
        os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))
    return into


def paired(fa, fb, calls: int) -> tuple[list[float], list[float]]:
    """Seconds of ``calls`` alternating calls of fa and fb (one warm call each)."""
    fa(), fb()
    ta, tb = [], []
    for _ in range(calls):
        t0 = time.perf_counter()
        fa()
        t1 = time.perf_counter()
        fb()
        ta.append(t1 - t0)
        tb.append(time.perf_counter() - t1)
    return ta, tb


def row(threads: int, name: str, ta: list[float], tb: list[float]) -> str:
    """One line of the table: fastest / median ms of A and B, and B / A."""
    med_a, med_b = statistics.median(ta) * 1e3, statistics.median(tb) * 1e3
    pair = statistics.median(np.divide(tb, ta))
    return (
        f"{threads:7d}  {name}  {min(ta) * 1e3:8.3f} / {med_a:8.3f}   "
        f"{min(tb) * 1e3:8.3f} / {med_b:8.3f}   {min(tb) / min(ta):7.3f}   {pair:7.3f}"
    )


def scene_engine(pkg: str):
    """The Table II scene (``Scenario()``) as package ``pkg`` builds and steps it."""
    scenario = importlib.import_module(pkg + ".config").Scenario()
    scene = importlib.import_module(pkg + ".scene").build_scene(scenario)
    auto_dt = importlib.import_module(pkg + ".simulate.timestep").auto_dt
    engine_cls = importlib.import_module(pkg + ".simulate.engine").Engine
    return engine_cls(
        scene.model, scene.state, auto_dt(scene, scenario.simulation.dt_safety)
    )


def paired_advance(
    starts: list[int], steps: int, calls: int, threads: list[int]
) -> None:
    """Both sides' ``advance`` of ``steps`` steps from the scene's state at each
    start, alternating call by call; a row per thread count and start. Each
    side builds the scene once and steps it through the starts in turn (the
    states are the same at any thread count)."""
    starts = sorted(set(starts))
    sides = []
    for pkg in ("snowslide", "snowslide_b"):
        engine = scene_engine(pkg)
        st = engine.state
        saved = []
        for start in starts:
            engine.advance(start - st.step)
            saved.append(({k: v.copy() for k, v in st.arrays().items()}, st.step,
                          st.rebuilds))  # fmt: skip
        sides.append((engine, saved))

    def call(side, k):
        engine, saved = side
        arrays, step, rebuilds = saved[k]
        st = engine.state
        st.restore({name: v.copy() for name, v in arrays.items()})
        st.step, st.rebuilds = step, rebuilds
        engine.advance(steps)

    print("threads  from step  A fastest / median ms   B fastest / median ms   "
          "B/A fastest  median pair   rebuilds")  # fmt: skip
    for t in threads:
        numba.set_num_threads(t)
        for k, start in enumerate(starts):
            ta, tb = paired(
                lambda k=k: call(sides[0], k), lambda k=k: call(sides[1], k), calls
            )
            engine, saved = sides[0]
            rebuilt = engine.state.rebuilds - saved[k][2]
            print(f"{row(t, f'{start:9d}', ta, tb)}   {rebuilt:8d}", flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="paired", description=__doc__.split("\n\n")[0])
    p.add_argument("other_src", type=Path, help="the src folder of the version B")
    p.add_argument("--n", type=int, default=48_000, help="slab particles")
    p.add_argument("--calls", type=int, default=60, help="paired calls per pass")
    p.add_argument("--threads", default="1,2", help="thread counts, e.g. 1,2")
    p.add_argument(
        "--lattice", choices=LATTICES, default="hcp", help="the slab's lattice"
    )
    p.add_argument(
        "--advance",
        metavar="START[,START...]",
        help="time whole steps of the Table II scene from these steps instead",
    )
    p.add_argument("--steps", type=int, default=300, help="steps a call (--advance)")
    a = p.parse_args(argv)
    try:
        threads = [int(t) for t in a.threads.split(",")]
    except ValueError:
        p.error(f"--threads {a.threads!r}: give thread counts such as 1,2")
    if a.n < 1 or a.calls < 1 or min(threads) < 1:
        p.error("--n, --calls and --threads must be positive")
    starts = None
    if a.advance is not None:
        try:
            starts = [int(v) for v in a.advance.split(",")]
        except ValueError:
            p.error(f"--advance {a.advance!r}: give step counts such as 0,3000")
        if min(starts) < 0 or a.steps < 1:
            p.error("--advance takes steps >= 0 and --steps must be positive")
    sys.path.insert(0, str(renamed_copy(a.other_src.resolve())))
    if starts is not None:
        paired_advance(starts, a.steps, a.calls, threads)
        return 0
    engine = slab_engine(a.n, a.lattice)
    engine.advance(10)
    state = kernel_state(engine.state)
    args = (engine._kmodel, engine._kparams, engine._klaws, state, engine._kwork)
    # B's law constants by B's own laws and container: their dtype is B's
    st = engine.state
    b_con = importlib.import_module("snowslide_b.physics.constants")
    b_box = importlib.import_module("snowslide_b.kernels.containers")
    b_laws = b_box.kernel_laws(
        b_con.law_constants(engine.model, st.density, st.moisture, st.refrozen)
    )
    # and B's scratch by B's own layout (its pass 2 reads its pass 1's slots)
    m = engine.model
    b_work = b_box.kernel_work(b_box.work_arrays(m.n, m.bonds.n, m.guards.n))
    args_b = args[:2] + (b_laws, state, b_work)
    # and each side's pass 1 test of the Verlet rows (where B has one), as
    # its advance would set it for the state pass 1 then sees
    sides = (("snowslide", engine._kwork), ("snowslide_b", b_work))
    refs = [
        (getattr(importlib.import_module(f"{pkg}.kernels.step"),
                 "verlet_reference", None), w)
        for pkg, w in sides
    ]  # fmt: skip
    limit2 = rebuild_limit2(engine.model.skin)
    # and a rebuild's neighbour lists, from the same state
    lists = (st.x, m.radius, m.skin, m.bonds.ptr, m.bonds.j, st.nl_ptr, st.nl_j,
             st.nl_hist)  # fmt: skip
    ga = importlib.import_module("snowslide.kernels.grid").build_neighbours
    gb = importlib.import_module("snowslide_b.kernels.grid").build_neighbours
    here = importlib.import_module("snowslide").__file__
    print(f"N = {a.n:,}, {int(engine.model.bonds.ptr[-1]):,} bonds; A = {here}")
    print("threads  pass    A fastest / median ms   B fastest / median ms   "
          "B/A fastest  median pair")  # fmt: skip
    for t in threads:
        numba.set_num_threads(t)
        for name, mod, fn in PASSES:
            fa = getattr(importlib.import_module(mod), fn)
            fb = getattr(importlib.import_module(mod.replace(".", "_b.", 1)), fn)
            extra = (limit2,) if fn == "finish_pass" else ()
            for ref, w in refs:  # pass 2 moved the particles since
                if ref is not None:
                    ref(args[0], state, w)
            ta, tb = paired(
                lambda f=fa, x=extra: f(*args, *x),
                lambda f=fb, x=extra: f(*args_b, *x),
                a.calls,
            )
            print(row(t, name, ta, tb), flush=True)
        ta, tb = paired(lambda: ga(*lists), lambda: gb(*lists), a.calls)
        print(row(t, "lists ", ta, tb), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
