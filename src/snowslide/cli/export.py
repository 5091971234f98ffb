"""``snowslide export`` and ``snowslide plot``, registered by snowslide.cli.

Heavy imports (numpy, matplotlib, pxr, pyarrow) stay inside the handlers so
``snowslide --help`` stays fast. Bad input (no run folder, unknown format,
missing optional package) exits with status 2 and one line.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from snowslide.constants import EXPORT_FORMATS as FORMATS

EXIT_USAGE = 2


def _error(message: str) -> int:
    print(f"snowslide: error: {message}", file=sys.stderr)
    return EXIT_USAGE


def cmd_export(args: argparse.Namespace) -> int:
    from snowslide.analysis.dents import ground_meshes
    from snowslide.io.export import ExportError, describe, export

    try:
        result = export(
            args.dir,
            args.format,
            stride=args.stride,
            frames=args.frames,
            clock=args.clock,
            mesher=None if args.no_surface else "default",
            voxel_size=args.voxel_size,
            smooth=args.smooth,
            progress=not args.quiet,
            ground_dents=ground_meshes,  # the USD's ground shows the dents
        )
    except ExportError as exc:
        return _error(str(exc))
    if not args.quiet:
        print(describe(result))
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    from snowslide import plots
    from snowslide.analysis import landing
    from snowslide.io.runfolder import RunFolderError, check_run_dir

    run_dir = Path(args.dir)
    try:
        check_run_dir(run_dir)
        written = []
        if (run_dir / "summary.json").exists():
            written.append(plots.timeline_plot(run_dir, run_dir / plots.TIMELINE_PNG))
        elif not args.quiet:
            print(
                "snowslide: warning: no summary.json (run unfinished?): no timeline",
                file=sys.stderr,
            )
        events = landing.first_contacts(run_dir)
        written.append(landing.write_events_csv(events, run_dir / "landing.csv"))
        written.append(plots.landing_map(run_dir, color=args.color, events=events))
    except RunFolderError as exc:
        return _error(str(exc))
    if not args.quiet:
        n = len(events["t"])
        far = (
            f", farthest {_farthest(run_dir, events):.2f} m from the eave" if n else ""
        )
        print(f"{n} fragments reached the ground{far}")
        for path in written:
            print(f"  -> {path}")
    return 0


def _farthest(run_dir, events) -> float:
    """Largest throw of the landings [m]: ``y`` (DESIGN §1); a mesh roof:
    beyond its nearest eave, outward (snowslide.roof.eaves)."""
    import numpy as np

    from snowslide.io.geometry import load_geometry

    geometry = load_geometry(run_dir)
    if not geometry.is_mesh:
        return float(events["y"].max())
    from snowslide.roof.eaves import eaves

    xy = np.column_stack([events["x"], events["y"]])
    return float(eaves(geometry).throw(xy)[0].max())


def register(
    sub: argparse._SubParsersAction,
) -> dict[str, Callable[[argparse.Namespace], int]]:
    p = sub.add_parser(
        "export",
        help="write a run as VTK (ParaView), USD, PLY/OBJ sequences, CSV/Parquet",
        description=(
            "Export a run folder. vtk: DIR/snow.pvd + DIR/vtk/*.vtu; usd: "
            "DIR/snow.usdc; ply/obj: DIR/ply/snow_0001.ply ... (1-based, $F4); "
            "csv/parquet: DIR/fragments.csv|parquet (one row per fragment and frame). "
            "vtk, usd, ply and obj also write the roof (a mesh roof: the whole "
            "house) in the snow's frame: DIR/roof/roof.vtu|ply|obj, /Run/House."
        ),
    )
    p.add_argument("dir", help="run folder (from snowslide run --out DIR)")
    p.add_argument(
        "--format",
        action="append",
        default=[],
        metavar="FMT",
        help=f"{', '.join(FORMATS)} or all; repeat or comma-separate",
    )
    p.add_argument(
        "--stride", type=int, default=1, metavar="K", help="every K-th frame"
    )
    p.add_argument(
        "--frames",
        default=None,
        metavar="A:B",
        help="the run's frames A to B - 1 only (either end may be left out: 120:)",
    )
    p.add_argument(
        "--clock",
        choices=("all", "dynamic"),
        default="all",
        help="dynamic: only the dynamic clock's frames (the releases), the "
        "USD's time codes at a uniform rate in real time (default all: a "
        "frame's code is its number)",
    )
    p.add_argument(
        "--voxel-size",
        type=float,
        default=None,
        metavar="M",
        help="surface mesh voxel size [m] (default: snowslide.surface's)",
    )
    p.add_argument(
        "--smooth", type=int, default=0, metavar="N", help="surface smoothing passes"
    )
    p.add_argument(
        "--no-surface",
        action="store_true",
        help="skip surface meshes (vtk/usd hold the particles only)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar or report")
    p = sub.add_parser(
        "plot",
        help="timeline plot and top-down landing map of a run",
        description=(
            "Write DIR/timeline.png, DIR/landing_map.png (first ground contact of "
            "each fragment, over the roof outline and eave) and DIR/landing.csv."
        ),
    )
    p.add_argument("dir", help="run folder")
    p.add_argument(
        "--color",
        choices=("mass", "speed"),
        default="mass",
        help="colour landing points by fragment mass or impact speed",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing")
    return {"export": cmd_export, "plot": cmd_plot}
