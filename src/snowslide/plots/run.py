"""Figures of a run: the timeline (from ``summary.json``) and the landing map
(from the frames and the run's geometry). matplotlib, Agg: no display."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.analysis import landing
from snowslide.io.frames import load_summary, write_atomic
from snowslide.io.geometry import load_geometry
from snowslide.plots.hazard import draw_walls

TIMELINE_PNG = "timeline.png"
LANDING_PNG = "landing_map.png"
COLOR_BY = ("mass", "speed")
# timeline keys of a thaw run: (key, axis label, colour), plotted where present
THAW_PANELS = (
    ("air_c", "air temperature [°C]", "tab:purple"),
    ("interface_water_kg", "interface water [kg]", "tab:cyan"),
    ("released_kg", "released mass [kg]", "tab:brown"),
)


def timeline_plot(run_dir: str | Path, path: str | Path | None = None) -> Path:
    """Fraction off the roof, intact bonds, fragments and kinetic energy vs time;
    for a thaw run also the air temperature [degC], the meltwater at the roof
    interface [kg] and the mass released [kg] (the timeline keys ``air_c``,
    ``interface_water_kg``, ``released_kg`` where present), each release
    (``summary['releases']``) a dashed vertical line, and the time in hours
    when the run spans more than an hour.

    run_dir : run folder with ``summary.json`` (its ``timeline``, DESIGN §8)
    path    : output PNG (default ``DIR/timeline.png``), written atomically
    Returns : the PNG's path
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    run_dir = Path(run_dir)
    path = Path(path) if path is not None else run_dir / TIMELINE_PNG
    summary = load_summary(run_dir)
    rows = summary.get("timeline") or []
    if not rows:
        raise ValueError(f"{run_dir / 'summary.json'} has no timeline to plot")

    def col(key: str) -> np.ndarray:
        return np.array([float(r.get(key, np.nan)) for r in rows])

    t = col("t")
    hours = t[-1] - t[0] > 3600.0
    unit = 3600.0 if hours else 1.0
    bonds0 = float(summary.get("bonds_initial") or col("bonds")[0] or 1.0)
    panels = [
        (100.0 * col("off_roof"), "off the roof [%]", "tab:blue"),
        (100.0 * col("bonds") / max(bonds0, 1.0), "intact bonds [%]", "tab:green"),
        (col("fragments"), "fragments", "tab:orange"),
        (col("kinetic_energy"), "kinetic energy [J]", "tab:red"),
    ]
    panels += [
        (col(key), label, colour)
        for key, label, colour in THAW_PANELS
        if any(key in r for r in rows)
    ]
    releases = [float(r["t"]) for r in summary.get("releases") or [] if "t" in r]
    fig = Figure(figsize=(7.0, 7.5 * len(panels) / 4), dpi=110, layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True)
    for ax, (y, label, colour) in zip(axes, panels, strict=True):
        ax.plot(t / unit, y, color=colour, lw=1.6)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        for k, t_release in enumerate(releases):
            ax.axvline(t_release / unit, color="0.35", lw=0.8, ls="--",
                       label="release" if k == 0 else None)  # fmt: skip
    if releases:
        axes[0].legend(loc="upper left", fontsize="small")
    axes[0].set_ylim(-2.0, 102.0)
    axes[1].set_ylim(bottom=0.0)
    axes[-1].set_xlabel("time [h]" if hours else "time [s]")
    n = summary.get("particles")
    fig.suptitle(
        f"{run_dir.name}: {n} particles" if n else run_dir.name, fontsize="medium"
    )
    _save_png(fig, path)
    return path


def _save_png(fig: Any, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    write_atomic(path, lambda fh: fh.write(buf.getvalue()))


def landing_map(
    run_dir: str | Path,
    path: str | Path | None = None,
    color: str = "mass",
    events: dict[str, np.ndarray] | None = None,
) -> Path:
    """Top-down map of first ground contacts: ``DIR/landing_map.png``.

    Points at the impact ``x, y``, area by mass, colour by ``mass`` [kg] (log
    scale) or ``speed`` [m/s]; roof faces outlined, the eave line (y = 0) bold.
    """
    if color not in COLOR_BY:
        raise ValueError(f"color {color!r}: allowed {', '.join(COLOR_BY)}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    run_dir = Path(run_dir)
    path = Path(path) if path else run_dir / LANDING_PNG
    if events is None:
        events = landing.first_contacts(run_dir)
    geometry = load_geometry(run_dir)
    outlines = geometry.outlines()  # a mesh: its roof triangles
    fig, ax = plt.subplots(figsize=(7, 6), dpi=120)
    for k, outline in enumerate(outlines):
        ax.fill(*outline.T, color="0.85", zorder=0, label="roof" if k == 0 else None)
        ax.plot(*outline.T, color="0.4", lw=1 if not geometry.is_mesh else 0.5,
                zorder=1)  # fmt: skip
    draw_walls(ax, geometry.wall_lines())
    # the first face's eave edge, y = 0; a mesh: all its eave lines
    eaves = geometry.eave_segments[:, :, :2] if geometry.is_mesh else [outlines[0][:2]]
    for k, eave in enumerate(eaves):
        ax.plot(*eave.T, color="tab:red", lw=2.5, zorder=2,
                label="eave" if k == 0 else None)  # fmt: skip
    n = len(events["t"])
    if n:
        value = events[color]
        norm = None
        if color == "mass" and value.min() > 0 and value.max() > 10 * value.min():
            norm = LogNorm(value.min(), value.max())
        size = 12 + 300 * np.sqrt(events["mass"] / events["mass"].max())
        sc = ax.scatter(
            events["x"],
            events["y"],
            c=value,
            s=size,
            cmap="viridis",
            norm=norm,
            edgecolors="k",
            linewidths=0.3,
            zorder=3,
        )
        label = "fragment mass [kg]" if color == "mass" else "impact speed [m/s]"
        fig.colorbar(sc, ax=ax, label=label)
        if geometry.is_mesh:  # beyond the nearest eave, outward (snowslide.roof.eaves)
            from snowslide.roof.eaves import eaves as eave_lines

            xy = np.column_stack([events["x"], events["y"]])
            far = float(eave_lines(geometry).throw(xy)[0].max())
        else:
            far = float(events["y"].max())
        ax.set_title(f"{n} first ground contacts; farthest {far:.2f} m from the eave")
    else:
        ax.set_title("no fragment reached the ground")
    if geometry.is_mesh:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.set_xlabel("x along the eave [m]")
        ax.set_ylabel("y from the eave [m]  (snow slides toward +y)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    _save_png(fig, path)
    plt.close(fig)
    return path
