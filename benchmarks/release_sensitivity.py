"""The default scene at half and twice each estimated roof-interface key.

Issue 33 item 1: a parameter that is an estimate shows what the default
scene does at half and twice its value. The estimates of the default roof
(metal) are ``roof.wet_strength``, ``roof.glide_viscosity`` and
``roof.freeze_strength`` (config/materials.py); their values are read from
the default scenario as resolved, so the cases follow the tables. One key
moves at a time: the others keep their defaults (``glide_viscosity`` is its
own key, so halving ``wet_strength`` leaves it where it is).

    python benchmarks/release_sensitivity.py run DIR [--cases ...] [--jobs N]
    python benchmarks/release_sensitivity.py table DIR

``run`` runs each case with ``snowslide run --out DIR/CASE`` (shortened by
``--duration``, one thread each, under ``nice``; ``--jobs`` at a time), then
``snowslide hazard DIR/CASE --no-plot``. ``table`` prints a markdown table of
the finished cases: the first water at the base, the slide onset (1 % of
the mass off) and the releases (blocks of >= 10 particles) from
summary.json; the eave-speed ratio (analysis.eave_speed, the mass-weighted
median over a point mass's speed on mu_wet); the throw and the impact
energy per metre of eave from hazard.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from snowslide.analysis.eave_speed import eave_crossings
from snowslide.config.schema import Scenario

KEYS = ("wet_strength", "glide_viscosity", "freeze_strength")
BIN = Path(sys.executable).parent


def cases() -> dict[str, list[str]]:
    """Case name -> its ``--set`` overrides: the baseline, then half and
    twice each key of KEYS at the default scene's resolved value."""
    roof = Scenario.default().resolved().roof
    out: dict[str, list[str]] = {"baseline": []}
    for key in KEYS:
        value = float(getattr(roof, key))
        for tag, factor in (("half", 0.5), ("twice", 2.0)):
            out[f"{key}_{tag}"] = [f"roof.{key}={factor * value:g}"]
    return out


def run(root: Path, names: list[str], duration: float, jobs: int) -> None:
    table = cases()
    root.mkdir(parents=True, exist_ok=True)
    queue = list(names)
    running: list[tuple[str, subprocess.Popen]] = []
    while queue or running:
        while queue and len(running) < jobs:
            name = queue.pop(0)
            cmd = ["nice", "-n", "10", str(BIN / "snowslide"), "run",
                   "--out", str(root / name), "--quiet",
                   "--set", f"simulation.duration={duration:g}",
                   "--set", "simulation.threads=1"]  # fmt: skip
            for item in table[name]:
                cmd += ["--set", item]
            print(" ".join(cmd), flush=True)
            running.append((name, subprocess.Popen(cmd)))
        time.sleep(5)
        for name, proc in list(running):
            if proc.poll() is None:
                continue
            running.remove((name, proc))
            if proc.returncode != 0:
                print(f"{name}: snowslide run exited {proc.returncode}", flush=True)
                continue
            subprocess.run([str(BIN / "snowslide"), "hazard", str(root / name),
                            "--no-plot", "--quiet"], check=True)  # fmt: skip
            print(f"{name}: done", flush=True)


def row(folder: Path) -> dict:
    """The figures of one finished run folder."""
    summary = json.loads((folder / "summary.json").read_text())
    hazard = json.loads((folder / "hazard.json").read_text())
    roof = tomllib.loads((folder / "scenario.toml").read_text())["roof"]
    timeline = summary["timeline"]
    wet = next((e for e in timeline if e["interface_water_kg"] > 0), None)
    cross = eave_crossings(folder, mu=float(roof["mu_wet"]))
    return {
        "first_water": (wet["t"], wet["air_c"]) if wet else None,
        "onset": summary["slide_onset"],
        "releases": summary["releases"],
        "off_end": summary["fraction_off_roof"],
        "eave_ratio": cross.median_ratio(),
        "crossed_kg": float(cross.mass.sum()),
        "hazard": hazard,
        "sim_time": summary["sim_time"],
        "wall": summary["wall_time"],
    }


def fmt_releases(releases: list[dict]) -> str:
    if not releases:
        return "none"
    return "; ".join(
        f"{r['t']:,.0f} s ({r['air_c']:+.2f} C) {r['mass']:,.0f} kg" for r in releases
    )


def table(root: Path) -> None:
    head = ("| case | key = value | first base water | onset (1 % off) | "
            "releases: t (air) mass | off at end | eave ratio | "
            "throw p50 / p95 / max [m] | impact [kJ/m] | wall |")  # fmt: skip
    print(head)
    print("|" + "---|" * head.count(" | ") + "---|")
    for name, sets in cases().items():
        folder = root / name
        if not (folder / "hazard.json").exists():
            print(f"| {name} | {', '.join(sets) or 'defaults'} | not finished |")
            continue
        r = row(folder)
        h = r["hazard"]
        water, onset = r["first_water"], r["onset"]
        water_s = f"{water[0]:,.0f} s ({water[1]:+.2f} C)" if water else "none"
        onset_s = f"{onset['t']:,.0f} s ({onset['air_c']:+.2f} C)" if onset else "none"
        throw = (
            f"{h['throw_p50_m']:.2f} / {h['throw_p95_m']:.2f} / {h['throw_max_m']:.2f}"
            if h.get("landings") else "–"
        )  # fmt: skip
        print(
            f"| {name} | {', '.join(sets) or 'defaults'} | {water_s} | {onset_s} | "
            f"{len(r['releases'])}: {fmt_releases(r['releases'])} | "
            f"{100 * r['off_end']:.0f} % | {r['eave_ratio']:.2g} | {throw} | "
            f"{h['impact_energy_j_per_m'] / 1e3:.1f} | {r['wall']:.0f} s |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="run the cases into DIR/CASE")
    p_run.add_argument("dir", type=Path)
    p_run.add_argument("--cases", nargs="+", choices=list(cases()),
                       default=list(cases()))  # fmt: skip
    p_run.add_argument("--duration", type=float, default=10800.0,
                       help="[s] simulated time of each run (default 3 h)")  # fmt: skip
    p_run.add_argument("--jobs", type=int, default=1, help="runs at a time")
    p_table = sub.add_parser("table", help="markdown table of DIR's cases")
    p_table.add_argument("dir", type=Path)
    args = parser.parse_args()
    if args.command == "run":
        run(args.dir, args.cases, args.duration, args.jobs)
    else:
        table(args.dir)


if __name__ == "__main__":
    main()
