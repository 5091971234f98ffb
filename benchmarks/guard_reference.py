"""Rail load at rest against design practice: ``python benchmarks/guard_reference.py``.

Runs ``scenarios/guard_rail.toml`` (a pack settled against a rail on a
40-degree shed roof) on three roofs: frictionless, metal (mu_s = tan 22 deg)
and EPDM (tan 20 deg), each into ``--out/NAME``, and prints a Markdown table:
the pack's weight W, the snow load s per plan area of the pack, the design
force of EN 1991-1-3 §6.4, F_s = s b sin(alpha) per metre of guard (b: plan
width from the guard to the pack's upper edge; EN takes the roof's friction
as zero) times the pack's width along the eave, which is W sin(alpha); the
rail's measured ``rest_force_n`` and the roof's share W sin(alpha) - F.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

import snowslide as ss
from snowslide.config import Scenario
from snowslide.config.lattice import pack_extent

HERE = Path(__file__).resolve().parents[1]
ROOFS = {  # name: overrides of the scenario's roof
    "frictionless": {"roof.mu_static": 0.0, "roof.mu_kinetic": 0.0},
    "metal": {"roof.material": "metal"},
    "epdm": {"roof.material": "epdm"},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/guard_reference"))
    args = ap.parse_args()
    base = Scenario.from_toml(HERE / "scenarios" / "guard_rail.toml")
    print(
        "| roof | mu_s | W [N] | s [N/m^2 plan] | EN F_s x width [N] | rail at rest"
        " [N] | rail / EN | roof's share [N] | mu_s W cos a [N] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")  # fmt: skip
    for name, overrides in ROOFS.items():
        sc = base.with_overrides(overrides).resolved()
        out = args.out / name
        summary = ss.run(sc, out=out, force=True)
        frame = ss.io.load_frame(out / "frames" / "frame_00000.npz")
        w = float(frame["mass"].sum()) * 9.81  # [N]
        a = math.radians(sc.roof.pitch_deg)
        along, across = pack_extent(
            sc.snowpack.lattice, sc.snowpack.radius, sc.snowpack.nx,
            sc.snowpack.ny, sc.snowpack.nz,
        )  # fmt: skip
        b = along * math.cos(a)  # [m] plan width of the snow above the rail
        s = w / (b * across)  # [N/m^2] per plan area
        design = s * b * math.sin(a) * across  # EN 1991-1-3 (6.4) x width
        (g,) = summary["guards"]
        rest = g["rest_force_n"]
        mu = float(sc.roof.mu_static)
        print(
            f"| {name} | {mu:.3f} | {w:.1f} | {s:.0f} | {design:.1f} | {rest:.1f} "
            f"| {rest / design:.3f} | {design - rest:.1f} "
            f"| {mu * w * math.cos(a):.1f} |"
        )
        assert np.isfinite(rest)
    print(json.dumps({"runs": str(args.out)}))


if __name__ == "__main__":
    main()
