"""``snowslide render``, registered by snowslide.cli."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

EXIT_FAILED, EXIT_USAGE = 1, 2
MAX_FRAMES = 150  # as render.select.MAX_FRAMES (kept here: no numpy on --help)
WIDTH, HEIGHT = 1280, 720  # as render.pipeline.WIDTH, HEIGHT [px]
COLORS = ("snow", "moisture", "temperature")  # as render.colour.COLORS


def register(
    sub: argparse._SubParsersAction,
) -> dict[str, Callable[[argparse.Namespace], int]]:
    p = sub.add_parser(
        "render",
        help="meshes, POV-Ray frames, video, contact sheet and timeline of a run",
        description=(
            "Turn a finished run folder into DIR/meshes/*.ply (marching cubes), "
            "DIR/render/*.png (POV-Ray), DIR/snow.mp4, DIR/contact_sheet.png and "
            "DIR/timeline.png. A long run (a thaw run: hours of slow frames and "
            "bursts of dynamic frames around each release) renders at most "
            "--max-frames frames: the first, the last, those around each "
            "release and the rest evenly in frame index. The video runs at 30 "
            "frames/s, each frame shown for its real duration (a thaw run's "
            "slow frames at most 0.1 s: a time-lapse), captioned with its time "
            "(h:mm:ss) and air temperature; so are the 8-12 panels of a thaw "
            "run's contact sheet, chosen around the releases. "
            "Colour scales (--color, fixed for all frames and runs): moisture "
            "0 (white, dry) .. 0.15 (deep blue) liquid water fraction [-]; "
            "temperature -10 (deep blue) .. -5 (white) .. 0 degC (red); the "
            "contact sheet carries the scale."
        ),
    )
    p.add_argument("dir", help="run folder made by `snowslide run`")
    p.add_argument(
        "--width", type=_size, default=WIDTH, help=f"image width [px] (default {WIDTH})"
    )
    p.add_argument(
        "--height",
        type=_size,
        default=HEIGHT,
        help=f"image height [px] (default {HEIGHT})",
    )
    p.add_argument(
        "--stride", type=_positive, default=1, help="render every K-th frame"
    )
    p.add_argument(
        "--max-frames",
        type=_count,
        default=MAX_FRAMES,
        help=f"render at most N frames, chosen around the releases (after "
        f"--stride; 0: all; default {MAX_FRAMES})",
    )
    p.add_argument(
        "--color",
        choices=COLORS,
        default="snow",
        help="snow: white snow; moisture (0..0.15 [-]) or temperature "
        "(-10..0 degC): the snow coloured by that particle field",
    )
    p.add_argument(
        "--preview",
        action="store_true",
        help="quick matplotlib render instead of POV-Ray (no POV-Ray needed)",
    )
    p.add_argument(
        "--smooth", type=int, default=None, help="Taubin smoothing iterations"
    )
    p.add_argument(
        "--workers", type=_positive, default=None, help="processes (default: cores)"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    return {"render": cmd_render}


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 0")
    return value


def _size(text: str) -> int:
    value = _positive(text)
    if not 16 <= value <= 16384:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed 16 to 16384 pixels")
    return value


def cmd_render(args: argparse.Namespace) -> int:
    from snowslide.progress import ProgressBar
    from snowslide.render.pipeline import SMOOTH, RenderError, render_run
    from snowslide.render.povray import PovrayFailed, PovrayMissing

    try:
        with ProgressBar("rendering", "frames", enabled=not args.quiet) as bar:
            t0 = time.perf_counter()
            result = render_run(
                args.dir,
                width=args.width,
                height=args.height,
                stride=args.stride,
                preview=args.preview,
                smooth=SMOOTH if args.smooth is None else max(0, args.smooth),
                workers=args.workers,
                progress=bar.update,
                color=args.color,
                max_frames=args.max_frames,
            )
    except (RenderError, PovrayMissing) as exc:
        print(f"snowslide render: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except PovrayFailed as exc:
        print(f"snowslide render: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    if not args.quiet:
        n = len(result.frames)
        print(
            f"{n} frames in {time.perf_counter() - t0:.1f} s "
            f"(mesh {sum(result.mesh_s) / n:.2f} s, render "
            f"{sum(result.render_s) / n:.2f} s per frame per core); "
            f"contact sheet {result.contact_sheet}, timeline {result.timeline}"
        )
    print(f"video: {result.video}")
    return 0
