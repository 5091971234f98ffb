"""Figures of a run from its ``summary.json`` (matplotlib, Agg: no display)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from snowslide.io.frames import load_summary, write_atomic

TIMELINE_PNG = "timeline.png"


def timeline_plot(run_dir: str | Path, path: str | Path | None = None) -> Path:
    """Fraction off the roof, intact bonds, fragments and kinetic energy vs time.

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
        return np.array([float(r[key]) for r in rows])

    t = col("t")
    bonds0 = float(summary.get("bonds_initial") or col("bonds")[0] or 1.0)
    panels = [
        (100.0 * col("off_roof"), "off the roof [%]", "tab:blue"),
        (100.0 * col("bonds") / max(bonds0, 1.0), "intact bonds [%]", "tab:green"),
        (col("fragments"), "fragments", "tab:orange"),
        (col("kinetic_energy"), "kinetic energy [J]", "tab:red"),
    ]
    fig = Figure(figsize=(7.0, 7.5), dpi=110, layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True)
    for ax, (y, label, colour) in zip(axes, panels, strict=True):
        ax.plot(t, y, color=colour, lw=1.6)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylim(-2.0, 102.0)
    axes[1].set_ylim(bottom=0.0)
    axes[-1].set_xlabel("time [s]")
    n = summary.get("particles")
    fig.suptitle(
        f"{run_dir.name}: {n} particles" if n else run_dir.name, fontsize="medium"
    )
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    write_atomic(path, lambda fh: fh.write(buf.getvalue()))
    return path
