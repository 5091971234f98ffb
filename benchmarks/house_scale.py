"""Benchmark: a whole house at the paper's resolution (issue 36 item 4).

A 10 x 8 m gable house (walls; the roof 0.5 m beyond them all round), its
40-degree metal roof under 0.4 m of snow on both faces, bonded across the
ridge, under the default scene's thaw (scenarios/default.toml's weather and
thermal keys), for 12 hours. At r = 3 cm (the paper's) that is about 250,000
particles; the issue's targets: wall time <= 30 min on 2 cores, peak memory
<= 1 KB a particle plus the frames' buffer, frames on disk <= 10 GB.

    .venv/bin/python benchmarks/house_scale.py [--radius 0.03] [--hours 12]
                                               [--out DIR] [--threads 0]
                                               [--sleep on|off]

Prints the particle count, the wall time and its split between the two
clocks, the share of particle-steps taken awake (sleeping snow,
``simulation.sleep``: on unless ``--sleep off``), the peak resident memory
per particle, the frames' bytes on disk and the releases. A coarser
``--radius`` gives the same house with fewer particles (0.075: about
20,000), to measure how the cost grows.

    .venv/bin/python benchmarks/house_scale.py --sweep DIR [--radius R]
        [--hours H] [--pitches 30,40,50] [--materials metal,pvc]

writes instead the same house as a sweep (docs/hazard.md): DIR/house.toml
(the house at 40 degrees), DIR/runs.csv (one row per pitch and material:
the pitch, the slope length that keeps the house 8 m deep in plan, the
lattice rows that cover it, the material) and DIR/sweep.toml, for
``snowslide sweep DIR/sweep.toml --out OUT`` on a local Dask cluster or an
existing scheduler (``--scheduler``).
"""

from __future__ import annotations

import argparse
import math
import resource
import tempfile
import time
from pathlib import Path

from snowslide.config import Scenario
from snowslide.config.lattice import lattice_steps
from snowslide.errors import Interrupted, RunError
from snowslide.simulate import run

ROOT = Path(__file__).resolve().parents[1]
HOUSE_ALONG, HOUSE_DEEP, OVERHANG = 10.0, 8.0, 0.5  # [m] the walls; the eave
PITCH, DEPTH, EAVE_HEIGHT = 40.0, 0.4, 5.0  # [deg], [m] of snow, [m]
EAVE_GAP = 0.1  # [m] the pack's lower edge up from the eave


def slope(radius: float, pitch: float) -> tuple[float, int]:
    """(eave-to-ridge length along the slope [m], lattice rows up it) of the
    house's roof at ``pitch`` [deg]: 8 m deep in plan at any pitch; each
    face's lattice reaches a few rows past the ridge, so the two faces'
    packs are cut there and bonded across it."""
    run_plan = HOUSE_DEEP / 2 + OVERHANG  # [m] eave to ridge in plan
    length = run_plan / math.cos(math.radians(pitch))
    dy, _, _ = lattice_steps("hcp", radius)
    return round(length, 6), math.ceil((length - EAVE_GAP) / dy) + 3


def house(
    radius: float, hours: float, threads: int, pitch: float = PITCH, sleep: bool = True
) -> Scenario:
    """The house scenario at particle radius ``radius`` [m]."""
    width = HOUSE_ALONG + 2 * OVERHANG  # [m] along the eave
    length, ny = slope(radius, pitch)
    _, dz, _ = lattice_steps("hcp", radius)
    nx = int((width - 0.2) / (2 * radius))
    nz = max(2, round((DEPTH - 2 * radius) / dz) + 1)
    base = Scenario.from_toml(ROOT / "scenarios" / "default.toml")
    return base.with_overrides({
        "roof.width": round(width, 6), "roof.length": length,
        "roof.pitch_deg": pitch, "roof.eave_height": EAVE_HEIGHT,
        "roof.overhang": OVERHANG,
        "snowpack.radius": radius, "snowpack.nx": nx, "snowpack.ny": ny,
        "snowpack.nz": nz, "snowpack.eave_gap": EAVE_GAP,
        "simulation.duration": hours * 3600.0, "simulation.threads": threads,
        "simulation.sleep": sleep,
    })  # fmt: skip


def write_sweep(folder: Path, radius: float, hours: float, pitches, materials):
    """DIR/house.toml, DIR/runs.csv and DIR/sweep.toml (module docstring)."""
    folder.mkdir(parents=True, exist_ok=True)
    # threads = 1: a sweep's worker gives each run its share of the cores
    (folder / "house.toml").write_text(house(radius, hours, 1).to_toml(), "utf-8")
    rows = ["roof.pitch_deg,roof.length,snowpack.ny,roof.material"]
    for pitch in pitches:
        length, ny = slope(radius, pitch)
        rows += [f"{pitch:g},{length},{ny},{m}" for m in materials]
    (folder / "runs.csv").write_text("\n".join(rows) + "\n", "utf-8")
    (folder / "sweep.toml").write_text(
        f"# the house of benchmarks/house_scale.py (r = {radius:g} m, {hours:g} h of\n"
        f"# thaw) over pitch and roof material: {len(rows) - 1} runs\n"
        'base = "house.toml"\ntable = "runs.csv"\n', "utf-8")  # fmt: skip
    print(f"{folder}/sweep.toml: {len(rows) - 1} runs; snowslide sweep "
          f"{folder}/sweep.toml --out OUT")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radius", type=float, default=0.03)
    ap.add_argument("--hours", type=float, default=12.0)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--sweep", type=Path, default=None, metavar="DIR")
    ap.add_argument("--pitches", default="30,40,50")
    ap.add_argument("--materials", default="metal,pvc")
    ap.add_argument("--sleep", choices=("on", "off"), default="on")
    args = ap.parse_args()
    if args.sweep is not None:
        pitches = [float(p) for p in args.pitches.split(",")]
        write_sweep(args.sweep, args.radius, args.hours, pitches,
                    args.materials.split(","))  # fmt: skip
        return
    scenario = house(args.radius, args.hours, args.threads, sleep=args.sleep == "on")
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "house"
        t0 = time.perf_counter()
        try:
            s = run(scenario, out=out, force=True, progress=False)
        except (Interrupted, RunError) as exc:  # a stop keeps its checkpoint
            raise SystemExit(f"house_scale: {exc}") from None
        wall = time.perf_counter() - t0
        frames = sum(p.stat().st_size for p in (out / "frames").glob("*.npz"))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # [B] Linux
    n, split = s["particles"], s["clock_wall"]
    print(f"house {HOUSE_ALONG:g} x {HOUSE_DEEP:g} m, r = {args.radius:g} m: "
          f"{n} particles, {args.hours:g} h of thaw in {wall:.1f} s wall "
          f"(target 1800 s: {'PASS' if wall <= 1800 else 'OVER'})")  # fmt: skip
    slow_h, fast_s = s["clock"]["slow_s"] / 3600, s["clock"]["dynamic_s"]
    print(f"clocks: slow {split['slow_s']:.1f} s for {slow_h:.2f} h, "
          f"dynamic {split['dynamic_s']:.1f} s for {fast_s:.1f} s")  # fmt: skip
    steps = s["particle_steps"]
    print(f"sleeping {args.sleep}: {steps['awake'] / steps['all']:.3f} of "
          f"{steps['all']:.3e} particle-steps taken awake")  # fmt: skip
    print(f"peak memory {peak / 2**20:.0f} MiB ({peak / n:.0f} B a particle; "
          f"target 1024 B plus the frames' buffer)")  # fmt: skip
    print(f"frames {s['frames']}, {frames / 2**20:.1f} MiB on disk "
          f"({frames / max(1, s['frames']) / n:.1f} B a particle a frame)")  # fmt: skip
    print(f"{len(s['releases'])} releases: "
          + ", ".join(f"{r['t'] / 3600:.2f} h ({r['air_c']:+.1f} C, {r['particles']})"
                      for r in s["releases"]))  # fmt: skip


if __name__ == "__main__":
    main()
