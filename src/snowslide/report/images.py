"""The report's pictures, PNG bytes inlined into the page as data URIs.

The timeline and the hazard picture are the project's own plots
(:func:`snowslide.plots.timeline_plot`, :func:`snowslide.plots.hazard.hazard_plot`);
the keep-out map and the guard forces are drawn here with matplotlib (Agg).
"""

from __future__ import annotations

import base64
import io
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def run_images(ctx: dict[str, Any]) -> dict[str, str]:
    """{name: data URI} of the pictures of one run's report."""
    import matplotlib

    matplotlib.use("Agg")
    from snowslide.plots import timeline_plot
    from snowslide.plots.hazard import hazard_plot

    run = ctx["run_data"]
    out: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        if run["summary"] and run["summary"].get("timeline"):
            out["timeline"] = data_uri(
                timeline_plot(run["dir"], Path(tmp) / "t.png").read_bytes()
            )
        if run["detail"] is not None:
            hazard_plot(Path(tmp) / "h.png", run["hazard"], run["detail"], run["info"])
            out["hazard"] = data_uri((Path(tmp) / "h.png").read_bytes())
    if run["detail"] is not None:
        out["keep_out"] = data_uri(keep_out_map(ctx))
    guards_png = guard_forces(run["dir"], ctx["guards"])
    if guards_png is not None:
        out["guards"] = data_uri(guards_png)
    return out


def keep_out_map(ctx: dict[str, Any]) -> bytes:
    """Plan of the roof, its eaves, the landings and, along every eave that
    shed snow, the keep-out line at the max throw plus the margin, with
    the p50/p95/max throw and the point-mass reach as lines beside it."""
    from matplotlib.figure import Figure

    from snowslide.plots.hazard import draw_walls
    from snowslide.roof.eaves import eaves as eave_lines

    run, lands = ctx["run_data"], ctx["lands"]
    roof, events = run["roof"], run["detail"]["events"]
    lines = eave_lines(roof)
    fig = Figure(figsize=(7.5, 6.2), dpi=110, layout="constrained")
    ax = fig.subplots()
    for k, outline in enumerate(roof.outlines()):
        ax.fill(*outline.T, color="0.85", lw=0, label="roof (plan)" if k == 0 else None)
    draw_walls(ax, roof.wall_lines())
    for k in range(len(lines)):
        ax.plot(
            *np.stack([lines.a[k], lines.b[k]]).T,
            color="0.2",
            lw=2.5,
            label="eave" if k == 0 else None,
        )
    last = run["last"]
    off = ~last["on_roof"].astype(bool)
    if off.any():
        ax.scatter(
            *last["x"][off, :2].T,
            s=3,
            color="0.55",
            lw=0,
            label="snow at the end, off the roof",
        )
    xy = np.column_stack([events["x_land"], events["y_land"]])
    shed = sorted(set(lines.nearest(xy).tolist())) if len(xy) else []
    if len(xy):
        size = 8 + 200 * np.sqrt(events["mass"] / events["mass"].max())
        ax.scatter(
            *xy.T,
            s=size,
            facecolors="none",
            edgecolors="tab:blue",
            lw=0.8,
            label="landings (area ~ mass)",
        )
    styles = [
        ("p50", lands["throw"]["p50"], "tab:green", ":"),
        ("p95", lands["throw"]["p95"], "tab:purple", "--"),
        ("max", lands["throw"]["max"], "tab:orange", "--"),
        ("point mass", lands["reach"], "k", "-."),
        ("keep out", lands["keep_out"], "tab:red", "-"),
    ]
    for name, figure, colour, ls in styles:
        if not figure.present:
            continue
        d = float(figure.value)
        for j, k in enumerate(shed):
            a, b, n = lines.a[k], lines.b[k], lines.outward[k]
            seg = np.stack([a + d * n, b + d * n])
            ax.plot(
                *seg.T,
                color=colour,
                ls=ls,
                lw=2.2 if name == "keep out" else 1.2,
                label=f"{name} {d:.2f} m" if j == 0 else None,
            )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.3)
    ax.set_title(
        f"keep-out line: max throw + {lands['margin'].value:.2f} m, along the "
        f"{len(shed)} eave(s) that shed",
        fontsize=10,
    )
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    return _png(fig)


def guard_forces(run_dir: Path, guards: list[dict[str, Any]]) -> bytes | None:
    """|F| on each guard against time, from ``guards.csv``."""
    path = Path(run_dir) / "guards.csv"
    if not guards or not path.is_file():
        return None
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        return None
    from matplotlib.figure import Figure

    t = data["t"]
    hours = t.max() - t.min() > 3600.0
    fig = Figure(figsize=(7.5, 3.4), dpi=110, layout="constrained")
    ax = fig.subplots()
    for g in np.unique(data["guard"]).astype(int):
        sel = data["guard"] == g
        line = ax.plot(
            t[sel] / (3600.0 if hours else 1.0),
            data["force_n"][sel] / 1000.0,
            lw=1.2,
            label=f"guard {g + 1} at each frame",
        )[0]
        row = guards[g] if g < len(guards) else None
        for name, ls in (("peak", "--"), ("capacity", ":")):
            if row is not None and row[name].present:
                kn = float(row[name].value) * row[name].scale
                ax.axhline(
                    kn,
                    color=line.get_color(),
                    ls=ls,
                    lw=1.0,
                    label=f"guard {g + 1} {name} {kn:.3f} kN",
                )
    ax.set_xlabel("time [h]" if hours else "time [s]")
    ax.set_ylabel("force on the guard [kN]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return _png(fig)
