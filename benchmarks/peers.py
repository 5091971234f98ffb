"""snowslide against LIGGGHTS and YADE on the same slab, in one run.

``python benchmarks/peers.py [--n 48000] [--steps 1000] [--threads 2]
[--rounds 1] [--json peers.json]``

Each round runs, back to back: LIGGGHTS (``mpirun -np T liggghts`` on
``benchmarks/peers/slab.liggghts``; the stepping time is the ``Loop time of``
line of its second ``run``), YADE (``OMP_NUM_THREADS=T yade -n -x -jT`` on
``benchmarks/peers/slab_yade.py``; the ``wall`` of its ``RESULT`` line) and
snowslide's own benchmark at the same N and steps (``measure_snowslide``)
twice: on the peers' slab (simple cubic, NX x NY x NZ, ~2.9 bonds a particle,
as the decks' ~2.9 contacts) and on its own default pack of the same NX x NY
x NZ (hcp, ~5.5 bonds a particle: the same N, twice the pairs). The best
round of each is kept, and the table gives particle-steps per second (N x
steps / stepping seconds) and, for each peer, snowslide / peer on the same
slab (``ratios``, the comparison) and on snowslide's hcp pack (``ratios_hcp``).
Each round's own same-slab ratios (``round_ratios``) show how far a slow
spell of the host moved them. A peer whose executable is not on PATH is
skipped with one line; one that runs past ``--timeout`` is stopped and
reported. See ``benchmarks/peers/README.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_measure import slab_shape  # noqa: E402
from snowslide.io.frames import write_json  # noqa: E402

HERE = Path(__file__).resolve().parent
DECKS = HERE / "peers"
ROOT = HERE.parent
INSTALL = {  # executable -> what installs it (Debian)
    "liggghts": "apt-get install liggghts",
    "mpirun": "apt-get install openmpi-bin",
    "yade": "apt-get install yade",
}
LATTICE = {"snowslide": "sc", "snowslide_hcp": "hcp", "liggghts": "sc", "yade": "sc"}
SNOWSLIDE = {"snowslide": "cubic", "snowslide_hcp": "hcp"}  # code -> bench --lattice
CODE_OF_LATTICE = {lattice: code for code, lattice in SNOWSLIDE.items()}
LOOP_RE = re.compile(
    r"^Loop time of (?P<seconds>[-+.\deE]+) on (?P<procs>\d+) procs? "
    r"for (?P<steps>\d+) steps with (?P<atoms>\d+) atoms",
    re.MULTILINE,
)
LIGGGHTS_VERSION_RE = re.compile(r"^LIGGGHTS \(Version (?P<v>[^,)]+)", re.MULTILINE)
YADE_FIELDS = ("N", "steps", "wall", "bonds0", "bonds_end", "mean_dx")
YADE_VERSION_RE = re.compile(r"^Welcome to Yade (?P<v>\S+)", re.MULTILINE)


class PeerError(RuntimeError):
    """A code could not be measured; the message is one line for the user."""


@dataclass
class Result:
    """One timed run of one code.

    n [-] particles, steps [-] timed steps, seconds [s] stepping wall time,
    particle_steps_per_s [1/s] = n steps / seconds.
    """

    code: str
    n: int
    steps: int
    seconds: float
    particle_steps_per_s: float
    version: str = ""
    extra: dict | None = None


def peer_shape(n: int) -> tuple[int, int, int]:
    """(NX, NY, NZ) of about ``n`` particles: the shape of snowslide's slab."""
    return slab_shape(n)


def missing(executables: Sequence[str]) -> str | None:
    """The skip line for the first executable not on PATH, else None."""
    for exe in executables:
        if shutil.which(exe) is None:
            return f"{exe} not found: {INSTALL.get(exe, 'install ' + exe)}"
    return None


def parse_liggghts(text: str) -> tuple[float, int, int]:
    """(seconds, steps, atoms) of the second ``Loop time of`` line (the timed run)."""
    loops = list(LOOP_RE.finditer(text))
    if len(loops) < 2:
        raise PeerError(
            f"liggghts printed {len(loops)} 'Loop time of' line(s), expected 2"
        )
    m = loops[1]
    return float(m["seconds"]), int(m["steps"]), int(m["atoms"])


def parse_yade(text: str) -> dict[str, str]:
    """The ``key=value`` fields of the ``RESULT code=yade`` line."""
    for line in text.splitlines():
        if line.startswith("RESULT code=yade"):
            fields = dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)
            lost = [k for k in YADE_FIELDS if k not in fields]
            if lost:
                raise PeerError(f"yade's RESULT line lacks {', '.join(lost)}")
            return fields
    raise PeerError("yade printed no 'RESULT code=yade' line")


def _version(regex: re.Pattern, text: str) -> str:
    m = regex.search(text)
    return m["v"] if m else "unknown"


def ratios(results: dict[str, Result], ours: str = "snowslide") -> dict[str, float]:
    """The particle-steps/s of snowslide's run ``ours`` (``snowslide``: the
    peers' slab; ``snowslide_hcp``: its own pack) over each peer's; peers
    without a result left out."""
    if ours not in results:
        return {}
    rate = results[ours].particle_steps_per_s
    return {
        code: rate / r.particle_steps_per_s
        for code, r in results.items()
        if code not in SNOWSLIDE and r.particle_steps_per_s > 0
    }


def round_ratios(rounds: list[dict[str, Result]]) -> dict[str, list[float]]:
    """snowslide (on the peers' slab) over each peer, round by round: the two
    ran minutes apart, so a slow spell of the host shows as a round's spread
    rather than in a best-of pairing of different moments. A round in which
    either code has no result is left out of that peer's list."""
    out: dict[str, list[float]] = {}
    for results in rounds:
        for code, r in ratios(results).items():
            out.setdefault(code, []).append(r)
    return out


def _run(name: str, cmd: list[str], env: dict, timeout: float, cwd: Path) -> str:
    """stdout + stderr of ``cmd``; PeerError on a time-out or a failed exit."""
    try:
        proc = subprocess.run(
            cmd,
            cwd=cwd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise PeerError(f"{name} ran past {timeout:g} s and was stopped") from None
    if proc.returncode != 0:
        tail = " | ".join(proc.stdout.strip().splitlines()[-3:])
        raise PeerError(f"{name} failed (exit {proc.returncode}): {tail}")
    return proc.stdout


def measure_liggghts(n: int, threads: int, steps: int, warm: int, timeout: float):
    """LIGGGHTS on ``threads`` MPI ranks (one OpenMP thread each)."""
    nx, ny, nz = peer_shape(n)
    root = ["--allow-run-as-root"] if os.geteuid() == 0 else []
    cmd = ["mpirun", *root, "-np", str(threads), "liggghts"]
    cmd += ["-in", str(DECKS / "slab.liggghts"), "-log", "none"]
    for k, v in {"NX": nx, "NY": ny, "NZ": nz, "NWARM": warm, "NSTEPS": steps}.items():
        cmd += ["-var", k, str(v)]
    cmd += ["-var", "COH", "1"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with tempfile.TemporaryDirectory(prefix="peers-liggghts-") as tmp:
        out = _run("liggghts", cmd, env, timeout, Path(tmp))
    seconds, nsteps, atoms = parse_liggghts(out)
    m = re.search(r"mean_dx=(\S+)", out)
    return Result(
        "liggghts",
        atoms,
        nsteps,
        seconds,
        atoms * nsteps / seconds,
        _version(LIGGGHTS_VERSION_RE, out),
        {"ranks": threads, "mean_dx_m": float(m[1]) if m else None},
    )


def measure_yade(n: int, threads: int, steps: int, warm: int, timeout: float):
    """YADE with ``threads`` OpenMP threads."""
    nx, ny, nz = peer_shape(n)
    cmd = ["yade", "-n", "-x", f"-j{threads}", str(DECKS / "slab_yade.py")]
    cmd += [str(v) for v in (nx, ny, nz, warm, steps)]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory(prefix="peers-yade-") as tmp:
        out = _run("yade", cmd, env, timeout, Path(tmp))
    f = parse_yade(out)
    atoms, nsteps, seconds = int(f["N"]), int(f["steps"]), float(f["wall"])
    return Result(
        "yade",
        atoms,
        nsteps,
        seconds,
        atoms * nsteps / seconds,
        _version(YADE_VERSION_RE, out),
        {
            "threads": threads,
            "bonds_start": int(f["bonds0"]),
            "bonds_end": int(f["bonds_end"]),
            "mean_dx_m": float(f["mean_dx"]),
            "cores_used": float(f["cpu"]) / seconds if "cpu" in f else None,
        },
    )


def measure_snowslide(
    n: int, threads: int, steps: int, timeout: float = 600.0, lattice: str = "cubic"
):
    """snowslide's own benchmark (``benchmarks/bench.py``) at N, threads, steps
    on the slab of ``lattice`` (cubic: the peers'; hcp: snowslide's pack).

    The only place that knows the bench's command line and JSON layout.
    """
    with tempfile.TemporaryDirectory(prefix="peers-snowslide-") as tmp:
        path = Path(tmp) / "bench.json"
        cmd = [sys.executable, str(HERE / "bench.py"), "--sizes", str(n)]
        cmd += ["--threads", str(threads), "--sizes-only", "--repeat", "1"]
        cmd += ["--lattice", lattice]
        cmd += ["--steps", str(steps), "--breakdown", "0", "--json", str(path)]
        _run("snowslide bench", cmd, dict(os.environ), timeout, ROOT)
        size = json.loads(path.read_text(encoding="utf-8"))["sizes"][0]
    run = size["threads"][str(threads)]
    return Result(
        CODE_OF_LATTICE[lattice],
        size["n"],
        size["steps"],
        run["seconds"],
        run["particle_steps_per_s"],
        "",
        {
            "threads": threads,
            "cores_used": run.get("cores_used"),
            "bonds_per_particle": size.get("bonds_per_particle"),
        },
    )


def _say(text: str) -> None:
    print(f"[peers] {text}", file=sys.stderr, flush=True)


def _load() -> str:
    return "/".join(f"{x:.2f}" for x in os.getloadavg())


def run_all(args: argparse.Namespace) -> dict:
    """Interleaved rounds of every available code; the best of each."""
    codes: dict[str, Callable[[], Result]] = {
        "liggghts": lambda: measure_liggghts(
            args.n, args.threads, args.steps, args.warm, args.timeout
        ),
        "yade": lambda: measure_yade(
            args.n, args.threads, args.steps, args.warm, args.timeout
        ),
        **{
            code: partial(
                measure_snowslide,
                args.n,
                args.threads,
                args.steps,
                args.timeout,
                lattice=lattice,
            )
            for code, lattice in SNOWSLIDE.items()
        },
    }
    needs = {"liggghts": ("liggghts", "mpirun"), "yade": ("yade",)}
    skipped: dict[str, str] = {}
    for code, exes in needs.items():  # snowslide needs nothing else
        why = missing(exes)
        if why:
            print(why, flush=True)
            skipped[code] = why
    best: dict[str, Result] = {}
    rounds: list[dict[str, Result]] = []
    load_before = os.getloadavg()
    for k in range(args.rounds):
        rounds.append({})
        for code, measure in codes.items():
            if code in skipped:
                continue
            _say(f"round {k + 1}/{args.rounds}: {code} (load {_load()})")
            try:
                r = measure()
            except PeerError as exc:
                print(exc, flush=True)
                skipped[code] = str(exc)
                continue
            _say(f"  {r.particle_steps_per_s:.3g} particle-steps/s")
            rounds[-1][code] = r
            if (
                code not in best
                or r.particle_steps_per_s > best[code].particle_steps_per_s
            ):
                best[code] = r
    return {
        "n": args.n,
        "steps": args.steps,
        "threads": args.threads,
        "rounds": args.rounds,
        "load_avg_before": list(load_before),
        "load_avg_after": list(os.getloadavg()),
        "cpu_count": os.cpu_count(),
        "results": {c: asdict(r) for c, r in best.items()},
        "ratios": ratios(best),
        "ratios_hcp": ratios(best, "snowslide_hcp"),
        "round_ratios": round_ratios(rounds),
        "skipped": skipped,
        "lattice": {c: LATTICE[c] for c in best},
    }


def format_table(doc: dict) -> str:
    """The results as a plain-text table: each peer's ratio on the same slab
    (snowslide on the peers' simple-cubic slab) and with snowslide on its hcp
    pack."""
    head = ("code", "lattice", "N", "steps", "seconds", "p-steps/s", "x same slab",
            "x hcp")  # fmt: skip
    rows = [head]
    same, hcp = doc["ratios"], doc.get("ratios_hcp", {})
    for code, r in doc["results"].items():
        rows.append(
            (
                f"{code} {r['version']}".strip(),
                LATTICE[code],
                f"{r['n']:,}",
                str(r["steps"]),
                f"{r['seconds']:.3f}",
                f"{r['particle_steps_per_s']:.3g}",
                f"{same[code]:.2f}" if code in same else "-",
                f"{hcp[code]:.2f}" if code in hcp else "-",
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = [
        "  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in rows
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    t = doc["threads"]
    lines.append(
        f"{t} threads (LIGGGHTS: {t} MPI ranks), best of {doc['rounds']} round(s); "
        f"load {'/'.join(f'{x:.2f}' for x in doc['load_avg_before'])} before, "
        f"{'/'.join(f'{x:.2f}' for x in doc['load_avg_after'])} after, "
        f"{doc['cpu_count']} CPUs"
    )
    lines.append(
        "x same slab: snowslide on the peers' simple cubic slab (~2.9 bonds/particle, "
        "their ~2.9 contacts); x hcp: snowslide on its own hcp pack of the same N "
        "(~5.5 bonds/particle)"
    )
    for code, each in doc.get("round_ratios", {}).items():
        if len(each) > 1:
            lines.append(
                f"x same slab round by round, {code}: "
                + ", ".join(f"{x:.2f}" for x in each)
                + f" (median {statistics.median(each):.2f})"
            )
    if len({r["n"] for r in doc["results"].values()}) > 1:
        lines.append("the codes' N differ: compare particle-steps/s with care")
    return "\n".join(lines)


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: a positive integer")
    return value


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="peers", description="snowslide vs LIGGGHTS and YADE on the same slab."
    )
    p.add_argument("--n", type=_positive, default=48_000, help="particles (48,000)")
    p.add_argument("--steps", type=_positive, default=1000, help="timed steps (1000)")
    p.add_argument("--warm", type=_positive, default=200, help="peer warm-up steps")
    p.add_argument("--threads", type=_positive, default=2, help="threads / ranks (2)")
    p.add_argument("--rounds", type=_positive, default=1, help="rounds, best kept")
    p.add_argument("--timeout", type=_positive, default=600, help="per run [s]")
    p.add_argument("--json", default="peers.json", help="results file (peers.json)")
    args = p.parse_args(argv)
    doc = run_all(args)
    doc["command"] = " ".join(["benchmarks/peers.py", *(argv or sys.argv[1:])])
    print(format_table(doc))
    write_json(args.json, doc)
    print(f"results: {args.json}")
    return 0 if "snowslide" in doc["results"] else 1


if __name__ == "__main__":
    sys.exit(main())
