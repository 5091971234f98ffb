"""The benchmark's targets and its printed report (bench.py)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from bench_measure import STEP_PASSES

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
    """The performance targets, each PASS, short by / over by, or n/a."""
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
            "Table II scene, x real time",
            1.0,
            r.get("default_scene", {}).get("realtime_factor"),
            True,
            "sim_time / stepping_time, fastest run"
            + (f", {ds['sim_time']:.2f} s" if (ds := r.get("default_scene")) else ""),
        ),
        _target(
            "default thaw, dynamic clock x real time",
            1.0,
            r.get("thaw_scene", {}).get("dynamic_realtime_factor"),
            True,
            "releases: dynamic sim s / their wall s"
            + (f", {th['dynamic_sim_s']:.1f} s" if (th := r.get("thaw_scene")) else ""),
        ),
        _peer_target(r, "liggghts", 1.5, "LIGGGHTS plain contact, same sc slab"),
        _peer_target(r, "yade", 9.0, "YADE CohFrict bonds, same sc slab"),
        _target(
            "all cores / 1 thread, busy core",
            1.5,
            r.get("contention", {}).get("ratio_all_over_1"),
            False,
            "time ratio with a second process spinning on one core",
        ),
    ]


def _peer_target(r: dict[str, Any], code: str, goal: float, note: str):
    """snowslide's particle-steps/s over a peer's from the same run (n/a
    without the peers, or with the peer skipped)."""
    doc = r.get("peers") or {}
    why = doc.get("skipped", {}).get(code)
    ratio = doc.get("ratios", {}).get(code)
    hcp = doc.get("ratios_hcp", {}).get(code)
    n = doc.get("n")
    where = f"N = {n:,}, {doc.get('threads')} thr" if n else "no peers run"
    if hcp is not None:
        where += f"; {hcp:.2f} with snowslide's hcp pack"
    return _target(
        f"x {code} (p-steps/s ratio)", goal, ratio, True,
        f"{note}; {where}" + (f"; skipped: {why}" if why else ""),
    )  # fmt: skip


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


REPORT_WIDTH = 132  # columns of the tables written to a file or pipe


def print_report(r: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if not console.is_terminal:  # a log file: rich's 80 columns would cut the
        console = Console(width=REPORT_WIDTH)  # headers to "p-st…"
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
            _fmt(mem["peak_rss_bytes_per_particle"]),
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
    if "contention" in r:
        c = r["contention"]
        console.print(
            f"beside a busy core, N = {c['n']:,}: "
            f"1 thread {c['seconds_1_thread']:.2f} s, "
            f"all {c['cores']} cores {c['seconds_all_cores']:.2f} s "
            f"({c['ratio_all_over_1']:.2f}x)"
        )
    if "peers" in r:
        import peers

        console.print("peers (benchmarks/peers.py, in this run):")
        for code, why in r["peers"].get("skipped", {}).items():
            console.print(f"  {code}: skipped: {why}")
        if r["peers"].get("results"):
            console.print(peers.format_table(r["peers"]), highlight=False)
    t3 = Table(title="targets")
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
    if "thaw_scene" in r:
        th = r["thaw_scene"]
        console.print(
            f"default scene (thaw, {th['particles']} particles): "
            f"{th['sim_time']:.0f} s simulated, the releases' dynamic clock "
            f"{th['dynamic_sim_s']:.1f} s in {th['dynamic_wall_s']:.1f} s "
            f"({_fmt(th['dynamic_realtime_factor'])}x real time), the slow clock "
            f"{th['slow_wall_s']:.1f} s; {th['rebuilds']} rebuilds of "
            f"{th['rebuild_s'] * 1e3:.2f} ms, {th['rebuild_share_of_stepping']:.0%} "
            "of the stepping"
        )
    console.print(
        f"Table II scene: {ds['sim_time']:.2f} s simulated in "
        f"{ds['stepping_time']:.2f} s stepping ({ds['steps']} steps of "
        f"{ds['dt']:.3g} s, {ds['particles']} particles): "
        f"{ds['realtime_factor']:.2f}x real time" + _runs(ds)
    )


def _runs(ds: dict[str, Any]) -> str:
    """The Table II scene's runs, when it ran more than once."""
    times = ds.get("stepping_times", [])
    if len(times) < 2:
        return ""
    each = ", ".join(f"{t:.2f}" for t in times)
    return (
        f", the fastest of {len(times)} runs ({each} s; the median's "
        f"{ds['realtime_factor_median']:.2f}x)"
    )


def _fmt_load(load: Sequence[float]) -> str:
    return "/".join(f"{x:.2f}" for x in load)
