"""The slide onset at three particle sizes (issue 33 item 3).

The thaw-resolution pack (tests/verification/test_thaw_resolution.py) run
whole, to its release: 0.26 m of 350 kg/m^3 snow at -4 C, a square patch
0.5 m up a 3 x 3 m, 40-degree metal roof, U = 0.5 W/m^2K to 15 C, air held
at -4 C. Prints, per radius, the first interface water, the slide onset and
the releases.

    .venv/bin/python benchmarks/onset_resolution.py [--radii 0.075,0.05,0.0375]
                                                    [--hours 24] [--extent 1.2]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from snowslide.config import Scenario
from snowslide.simulate import run

DEPTH, RHO, T0, AIR = 0.26, 350.0, -4.0, -4.0  # [m], [kg/m^3], [degC], [degC]


def patch(r: float, extent: float, hours: float, slow_frame: float = 60.0) -> Scenario:
    """The pack at radius ``r`` [m] on a square ``extent`` [m] patch, run
    ``hours``, a slow frame every ``slow_frame`` [s] (also the onset test's
    pack: tests/e2e/test_onset_resolution.py)."""
    nz = 1 + round((DEPTH - 2.0 * r) / (2.0 * r * math.sqrt(2.0 / 3.0)))
    return Scenario().with_overrides({
        "snowpack.nx": round(extent / (2.0 * r)),
        "snowpack.ny": round(extent / (math.sqrt(3.0) * r)),
        "snowpack.nz": nz, "snowpack.radius": r, "snowpack.jitter": 0.0,
        "snowpack.eave_gap": 0.5, "snowpack.density_min": RHO,
        "snowpack.density_max": RHO, "roof.pitch_deg": 40.0,
        "roof.material": "metal", "roof.length": 3.0, "roof.width": 3.0,
        "thermal.snow_initial_c": T0, "weather.model": "constant",
        "weather.air_c": AIR, "simulation.duration": hours * 3600.0,
        "simulation.threads": 1, "output.slow_frame_interval": slow_frame,
    })  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radii", default="0.075,0.05,0.0375")
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--extent", type=float, default=1.2)
    args = ap.parse_args()
    print("| r | particles | first interface water | slide onset | wall |")
    print("|---|---|---|---|---|")
    for r in (float(v) for v in args.radii.split(",")):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            s = run(patch(r, args.extent, args.hours), out=Path(tmp) / "run",
                    progress=False)  # fmt: skip
            wall = time.perf_counter() - t0
        water = [e["t"] for e in s["timeline"] if e["interface_water_kg"] > 0.0]
        first = f"{water[0] / 3600:.2f} h" if water else "none"
        onset = s["slide_onset"]
        went = f"{onset['t'] / 3600:.2f} h" if onset else "none"
        print(f"| {100 * r:g} cm | {s['particles']} | {first} | {went} | "
              f"{wall:.0f} s |")  # fmt: skip


if __name__ == "__main__":
    main()
